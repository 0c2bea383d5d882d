#!/usr/bin/python3
"""Fits the proposal ranker of laserbt's learned spot detector and writes it twice: as JSON
for the Python tools (perception/models/proposal_ranker.json) and as C++ source for the
runtime (perception/proposal_ranker_model.cpp).

Each local maximum of the half-resolution top-hat maps (tools/spot_proposals.py) is one
sample: positive within 4 px of a visible label, ignored from 4 to 8 px, negative beyond.
The model is a 15-16-16-1 MLP on log1p of the features, fitted with a weighted logistic
loss on every candidate on its own. --loss listwise fits it to rank within a frame instead (the
softmax share of a frame's positives among its candidates, --listwise-logistic adding the
logistic loss); that was tried and not kept (perception/models/README.md, "A ranker fitted
to rank within each frame"). On --val folders the tool prints the share of visible spots
with a proposal within 6 px (the crop network's reach) among the best K proposals.

  /usr/bin/python3 tools/train_proposal_ranker.py \
      --train /tmp/l_data/train_hard_1201 --train /tmp/l_data/train_nsm_1203 \
      --train /tmp/l_data/train_hard_7001 --train /tmp/l_data/train_hard_7003 \
      --train /tmp/l_data/train_nsm_7005 \
      --val /tmp/l_data/val_hard_5002 --val /tmp/l_data/val_hard_5004 \
      --json perception/models/proposal_ranker.json --cpp perception/proposal_ranker_model.cpp

Needs python3-torch, python3-opencv, python3-numpy (tools/install-training-deps.sh).
"""

import argparse
import json
import os
import sys
import time

import cv2
import numpy as np
import torch
from torch import nn

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import spot_proposals as sp  # noqa: E402
from train_learned_detector import read_labels  # noqa: E402

POS_RADIUS, IGNORE_RADIUS, REACH = 4.0, 8.0, 6.0


def samples(folders, p):
    """Features and labels (1 positive, 0 negative, -1 ignored) of every candidate, plus per
    frame the candidate rows, their full-res centres and the label."""
    feats, labels, frames = [], [], []
    start = 0
    for folder in folders:
        for image, visible, lx, ly in read_labels(folder):
            bgr = cv2.imread(os.path.join(folder, image), cv2.IMREAD_COLOR)
            if bgr is None:
                sys.exit(f"{folder}/{image}: cannot read the image")
            xs, ys, f = sp.candidates(bgr, p)
            d = np.hypot(2 * xs + 1 - lx, 2 * ys + 1 - ly) if visible else np.full(len(xs), 1e9)
            labels.append(np.where(d <= POS_RADIUS, 1, np.where(d <= IGNORE_RADIUS, -1, 0)))
            feats.append(f)
            frames.append((start, start + len(xs), xs, ys, visible, lx, ly))
            start += len(xs)
    return np.concatenate(feats), np.concatenate(labels).astype(np.int8), frames


def fit(x, y, hidden, epochs, seed, pos_weight):
    torch.manual_seed(seed)
    keep = y >= 0
    z = np.log1p(np.maximum(x[keep], 0.0))
    mean, scale = z.mean(0), z.std(0) + 1e-3
    xt = torch.tensor((z - mean) / scale, dtype=torch.float32)
    yt = torch.tensor(y[keep] == 1, dtype=torch.float32)
    net = nn.Sequential(nn.Linear(x.shape[1], hidden), nn.ReLU(), nn.Linear(hidden, hidden),
                        nn.ReLU(), nn.Linear(hidden, 1))
    opt = torch.optim.Adam(net.parameters(), lr=1e-2)
    gen = torch.Generator().manual_seed(seed)
    for epoch in range(epochs):
        perm = torch.randperm(len(xt), generator=gen)
        total = 0.0
        for i in range(0, len(xt), 8192):
            idx = perm[i:i + 8192]
            loss = nn.functional.binary_cross_entropy_with_logits(
                net(xt[idx]).squeeze(1), yt[idx], pos_weight=torch.tensor(pos_weight))
            opt.zero_grad()
            loss.backward()
            opt.step()
            total += float(loss) * len(idx)
        for g in opt.param_groups:
            g["lr"] *= 0.6
        print(f"epoch {epoch + 1}/{epochs}: loss {total / len(xt):.5f}", flush=True)
    layers = [(m.weight.detach().numpy(), m.bias.detach().numpy()) for m in net
              if isinstance(m, nn.Linear)]
    return sp.Ranker(mean, scale, layers), int(yt.sum()), len(xt)


def fit_listwise(x, y, frames, hidden, epochs, seed, frames_per_batch=16, lr=1e-2,
                 logistic_weight=0.0, pos_weight=20.0):
    """The same MLP fitted to rank within each frame: for every frame with a positive
    candidate, the loss is -log of the softmax share of its positives among all its candidates
    (ignored ones left out), so the scores only have to order a frame's candidates, which is
    all the detector asks of them (it crops the best k of each frame). Frames without a
    positive carry no loss. Returns what fit() returns."""
    torch.manual_seed(seed)
    keep = y >= 0
    frame_of = np.empty(len(y), np.int64)
    for i, (a, b, *_rest) in enumerate(frames):
        frame_of[a:b] = i
    z = np.log1p(np.maximum(x[keep], 0.0))
    mean, scale = z.mean(0), z.std(0) + 1e-3
    xt = torch.tensor((z - mean) / scale, dtype=torch.float32)
    yt = torch.tensor(y[keep] == 1)
    seg = frame_of[keep]
    starts = np.searchsorted(seg, np.arange(len(frames)), side="left")
    ends = np.searchsorted(seg, np.arange(len(frames)), side="right")
    ranked = [f for f in range(len(frames)) if yt[starts[f]:ends[f]].any()]
    net = nn.Sequential(nn.Linear(x.shape[1], hidden), nn.ReLU(), nn.Linear(hidden, hidden),
                        nn.ReLU(), nn.Linear(hidden, 1))
    opt = torch.optim.Adam(net.parameters(), lr=lr)
    decay = 0.02 ** (1.0 / max(epochs - 1, 1))  # the last epoch at a fiftieth of lr
    rng = np.random.default_rng(seed)
    for epoch in range(epochs):
        order = rng.permutation(ranked)
        total, count = 0.0, 0
        for i in range(0, len(order), frames_per_batch):
            batch = order[i:i + frames_per_batch]
            idx = np.concatenate([np.arange(starts[f], ends[f]) for f in batch])
            local = torch.tensor(np.repeat(np.arange(len(batch)), ends[batch] - starts[batch]))
            s = net(xt[idx]).squeeze(1)
            pos = yt[idx]

            def logsumexp(values, members):
                top = torch.full((len(batch),), -1e30).scatter_reduce(
                    0, local[members], values[members].detach(), reduce="amax")
                e = torch.zeros(len(batch)).index_add(
                    0, local[members], torch.exp(values[members] - top[local[members]]))
                return torch.log(e) + top

            every = torch.ones_like(pos)
            loss = (logsumexp(s, every) - logsumexp(s, pos)).mean()
            if logistic_weight > 0.0:
                loss = loss + logistic_weight * nn.functional.binary_cross_entropy_with_logits(
                    s, pos.float(), pos_weight=torch.tensor(pos_weight))
            opt.zero_grad()
            loss.backward()
            opt.step()
            total += float(loss) * len(batch)
            count += len(batch)
        for g in opt.param_groups:
            g["lr"] *= decay
        print(f"epoch {epoch + 1}/{epochs}: loss {total / max(count, 1):.5f}", flush=True)
    layers = [(m.weight.detach().numpy(), m.bias.detach().numpy()) for m in net
              if isinstance(m, nn.Linear)]
    return sp.Ranker(mean, scale, layers), int(yt.sum()), len(xt)


def coverage(ranker, feats, frames, p, ks=(2, 4, 8, 16)):
    """Share of visible spots with a proposal within REACH px among the best k."""
    s = ranker.score(feats)
    hits = {k: 0 for k in ks}
    visible = 0
    for a, b, xs, ys, vis, lx, ly in frames:
        if not vis:
            continue
        visible += 1
        taken = sp.select(xs, ys, s[a:b], max(ks), p)
        rank = next((i + 1 for i, (x, y) in enumerate(taken)
                     if np.hypot(2 * x + 1 - lx, 2 * y + 1 - ly) <= REACH), None)
        for k in ks:
            hits[k] += rank is not None and rank <= k
    return {k: round(v / max(visible, 1), 4) for k, v in hits.items()}


def floats(values):
    return ", ".join(f"{float(v):.9g}f" for v in values)


def write_cpp(ranker, path, command):
    lines = [
        "// Generated by tools/train_proposal_ranker.py; do not edit by hand. Command:",
        *[f"//   {c}" for c in command],
        '#include "perception/spot_proposals.h"',
        "",
        "namespace laserbt::perception {",
        "",
        "ProposalRankerModel defaultProposalRankerModel() {",
        "  ProposalRankerModel m;",
        f"  m.mean = {{{floats(ranker.mean)}}};",
        f"  m.scale = {{{floats(ranker.scale)}}};",
    ]
    for w, b in ranker.layers:
        lines.append(f"  m.layers.push_back({{{w.shape[1]}, {w.shape[0]},")
        lines.append(f"                      {{{floats(w.reshape(-1))}}},")
        lines.append(f"                      {{{floats(b)}}}}});")
    lines += ["  return m;", "}", "", "}  // namespace laserbt::perception", ""]
    with open(path, "w") as f:
        f.write("\n".join(lines))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--train", action="append", default=[], required=True,
                    help="a `laserbt render` folder (training seeds only); repeatable")
    ap.add_argument("--val", action="append", default=[],
                    help="validation folder for the coverage figures; repeatable")
    ap.add_argument("--json", required=True, help="output: the model for the Python tools")
    ap.add_argument("--cpp", required=True, help="output: the model as C++ source")
    ap.add_argument("--hidden", type=int, default=16)
    ap.add_argument("--epochs", type=int, default=6)
    ap.add_argument("--pos-weight", type=float, default=20.0)
    ap.add_argument("--loss", choices=["logistic", "listwise"], default="logistic",
                    help="logistic: every candidate on its own, positives weighted "
                    "--pos-weight; listwise: rank each frame's candidates (softmax over the "
                    "frame; tried, not kept)")
    ap.add_argument("--listwise-logistic", type=float, default=0.0,
                    help="with --loss listwise: weight of the logistic loss added to it")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--threads", type=int, default=1)
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    p = sp.ProposalParams()
    t0 = time.time()
    x, y, train_frames = samples(args.train, p)
    print(f"{len(x)} candidates, {int((y == 1).sum())} positive ({time.time() - t0:.0f} s)",
          flush=True)
    if args.loss == "listwise":
        ranker, pos, n = fit_listwise(x, y, train_frames, args.hidden, args.epochs, args.seed,
                                      logistic_weight=args.listwise_logistic,
                                      pos_weight=args.pos_weight)
    else:
        ranker, pos, n = fit(x, y, args.hidden, args.epochs, args.seed, args.pos_weight)
    figures = {}
    if args.val:
        vx, _, frames = samples(args.val, p)
        figures = coverage(ranker, vx, frames, p)
        print(f"validation: share of visible spots with a proposal within {REACH:g} px among "
              f"the best k: {figures}", flush=True)
    d = ranker.to_json()
    d["min_peak"] = p.min_peak
    d["training"] = {"folders": args.train, "samples": n, "positive": pos,
                     "hidden": args.hidden, "epochs": args.epochs, "seed": args.seed,
                     "loss": args.loss, "listwise_logistic": args.listwise_logistic,
                     "pos_weight": args.pos_weight,
                     "validation_coverage": figures}
    with open(args.json, "w") as f:
        json.dump(d, f, indent=1)
        f.write("\n")
    write_cpp(ranker, args.cpp, ["/usr/bin/python3 tools/train_proposal_ranker.py " +
                                 " ".join(sys.argv[1:])])
    print(f"wrote {args.json} and {args.cpp}")


if __name__ == "__main__":
    main()
