"""Ranked spot proposals: the Python mirror of perception/spot_proposals.cpp.

Every local maximum of three half-resolution top-hat maps is a candidate; a small MLP scores
each one from 15 cheap measurements around it, and the best-scored candidates, kept apart by
a suppression radius, are the places the crop network looks at (perception/models/README.md).
All maps are uint8 with OpenCV's saturation and the same OpenCV calls as the C++ code, so both
give the same features; the MLP runs in float32 here and in C++.

Used by tools/train_proposal_ranker.py (which fits the MLP) and tools/train_learned_detector.py
(which crops at the proposals to train the crop network).
"""

import json

import cv2
import numpy as np

# Feature order: keep identical to kFeatureNames in perception/spot_proposals.cpp.
FEATURE_NAMES = [
    "tophat_chroma",      # top-hat (5x5 opening, half res) of the red excess R - max(G, B)
    "tophat_bright",      # top-hat of v = (2 R + min(G, B)) / 3
    "tophat_any",         # largest of the three channels' own top-hats
    "tophat_chroma_5x5",  # the same three, largest within 5x5 half-res pixels
    "tophat_bright_5x5",
    "tophat_any_5x5",
    "red", "green", "blue",  # half-res pixel
    "background_bright",  # opening of v (v minus its top-hat): the surroundings' brightness
    "background_chroma",  # opening of the red excess
    "red_clipped_5x5",    # 2x2 blocks with a red-clipped pixel (R >= 248, min(G, B) <= R - 6)
    "saturated_5x5",      # full-res pixels with R, G, B >= 245, in 5x5 half-res pixels
    "saturated_9x9",      # the same in 9x9 (large saturated areas are paper, not a spot)
    "chroma_max",         # largest full-resolution red excess in the 2x2 block
]


class ProposalParams:
    """Mirror of SpotProposalParams (perception/spot_proposals.h), same defaults."""

    def __init__(self):
        self.background_window = 5  # opening square side at half resolution [px], odd
        self.min_peak = 6  # a candidate's own top-hat value at least this [0..255]
        self.suppress_radius = 3  # half-res Chebyshev distance between proposals [px]


def _pool2(m, reduce):
    h, w = m.shape[0] // 2, m.shape[1] // 2
    a, b = m[0:2 * h:2, 0:2 * w:2], m[0:2 * h:2, 1:2 * w:2]
    c, d = m[1:2 * h:2, 0:2 * w:2], m[1:2 * h:2, 1:2 * w:2]
    return reduce(reduce(a, b), reduce(c, d))


def _peaks(s, min_peak):
    """Pixels whose value is >= min_peak, > the 4 neighbours before them in row-major order
    and >= the 4 after them (one pixel per plateau of equal values)."""
    p = np.pad(s.astype(np.int16), 1, constant_values=-1)
    c = p[1:-1, 1:-1]
    ok = c >= min_peak
    h, w = s.shape
    for dy, dx in ((-1, -1), (-1, 0), (-1, 1), (0, -1)):
        ok &= c > p[1 + dy:1 + dy + h, 1 + dx:1 + dx + w]
    for dy, dx in ((1, 1), (1, 0), (1, -1), (0, 1)):
        ok &= c >= p[1 + dy:1 + dy + h, 1 + dx:1 + dx + w]
    return ok


def candidates(bgr, p):
    """Returns (xs, ys, features): half-resolution candidate pixels in row-major order and
    their float32 feature rows (FEATURE_NAMES)."""
    h, w = bgr.shape[:2]
    half = cv2.resize(bgr, (w // 2, h // 2), interpolation=cv2.INTER_AREA)
    b, g, r = cv2.split(half)
    v = cv2.addWeighted(r, 2.0 / 3.0, cv2.min(g, b), 1.0 / 3.0, 0.0)
    c = cv2.subtract(r, cv2.max(g, b))
    k = cv2.getStructuringElement(cv2.MORPH_RECT, (p.background_window, p.background_window))
    tc = cv2.morphologyEx(c, cv2.MORPH_TOPHAT, k)
    tv = cv2.morphologyEx(v, cv2.MORPH_TOPHAT, k)
    ta = cv2.max(cv2.max(cv2.morphologyEx(b, cv2.MORPH_TOPHAT, k),
                         cv2.morphologyEx(g, cv2.MORPH_TOPHAT, k)),
                 cv2.morphologyEx(r, cv2.MORPH_TOPHAT, k))
    big_b, big_g, big_r = (x.astype(np.int16) for x in cv2.split(bgr))
    clipped = ((big_r >= 248) & (np.minimum(big_g, big_b) <= big_r - 6)).astype(np.uint8)
    saturated = ((big_r >= 245) & (big_g >= 245) & (big_b >= 245)).astype(np.uint8)
    chroma = np.clip(big_r - np.maximum(big_g, big_b), 0, 255).astype(np.uint8)
    clip2 = _pool2(clipped, np.maximum).astype(np.float32)
    sat2 = _pool2(saturated, np.add).astype(np.float32)
    k5 = cv2.getStructuringElement(cv2.MORPH_RECT, (5, 5))
    maps = [tc, tv, ta, cv2.dilate(tc, k5), cv2.dilate(tv, k5), cv2.dilate(ta, k5), r, g, b,
            cv2.subtract(v, tv), cv2.subtract(c, tc),
            cv2.boxFilter(clip2, -1, (5, 5), normalize=False),
            cv2.boxFilter(sat2, -1, (5, 5), normalize=False),
            cv2.boxFilter(sat2, -1, (9, 9), normalize=False),
            _pool2(chroma, np.maximum)]
    mask = _peaks(tc, p.min_peak) | _peaks(tv, p.min_peak) | _peaks(ta, p.min_peak)
    ys, xs = np.nonzero(mask)
    feats = np.stack([m[ys, xs].astype(np.float32) for m in maps], axis=1) if len(xs) else \
        np.zeros((0, len(maps)), np.float32)
    return xs, ys, feats


class Ranker:
    """The candidate-scoring MLP: z = (log1p(f) - mean) / scale, ReLU hidden layers, one
    output (a logit). Stored as JSON (perception/models/proposal_ranker.json)."""

    def __init__(self, mean, scale, layers):
        self.mean = np.asarray(mean, np.float32)
        self.scale = np.asarray(scale, np.float32)
        self.layers = [(np.asarray(w, np.float32), np.asarray(b, np.float32)) for w, b in layers]

    @staticmethod
    def load(path):
        with open(path) as f:
            d = json.load(f)
        if d.get("features") != FEATURE_NAMES:
            raise ValueError(f"{path}: feature list differs from tools/spot_proposals.py")
        return Ranker(d["mean"], d["scale"], [(l["weights"], l["bias"]) for l in d["layers"]])

    def to_json(self):
        return {"features": FEATURE_NAMES, "mean": self.mean.tolist(),
                "scale": self.scale.tolist(),
                "layers": [{"weights": w.tolist(), "bias": b.tolist()} for w, b in self.layers]}

    def score(self, feats):
        z = (np.log1p(np.maximum(feats, 0.0)).astype(np.float32) - self.mean) / self.scale
        for i, (w, b) in enumerate(self.layers):
            z = z @ w.T + b
            if i + 1 < len(self.layers):
                z = np.maximum(z, 0.0)
        return z[:, 0]


def select(xs, ys, scores, count, p):
    """Half-resolution pixels of up to `count` candidates, best score first (ties in row-major
    order), each more than p.suppress_radius (Chebyshev) from those taken before."""
    taken = []
    for i in np.argsort(-scores, kind="stable"):
        x, y = int(xs[i]), int(ys[i])
        if any(abs(x - a) <= p.suppress_radius and abs(y - b) <= p.suppress_radius
               for a, b in taken):
            continue
        taken.append((x, y))
        if len(taken) >= count:
            break
    return taken


def propose(bgr, ranker, count, p=None):
    """Up to `count` full-resolution crop centres (2x + 1, 2y + 1) of select()."""
    p = p or ProposalParams()
    xs, ys, feats = candidates(bgr, p)
    if len(xs) == 0 or count <= 0:
        return []
    return [(2 * x + 1, 2 * y + 1) for x, y in select(xs, ys, ranker.score(feats), count, p)]
