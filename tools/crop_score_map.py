#!/usr/bin/python3
"""How a crop network's score depends on where the spot sits in the crop.

Two measures, for one ONNX crop network (perception/models/README.md, "Negatives off the crop
centre"):

  misses    for every labelled spot that an `eval-detector --per-frame` file does not count
            as a hit, the network's confidence on crops centred at every whole-pixel offset up
            to --radius px from the label (a map per spot with --maps), and how many of them
            some crop within 1 px of the label scores at or above --gate;
  rings     on folders of frames without a spot, for the --proposals best ranked proposals of
            each frame: how many the network accepts centred, and how many it accepts on some
            crop of the ring --radius px out.

A network that has learned a place in the crop scores the ring far higher than the centre, for
spots and distractors alike.

  /usr/bin/python3 tools/crop_score_map.py --model perception/models/spot_crop_cnn.onnx \\
      misses --per-frame /tmp/pf_val.csv --maps 4
  /usr/bin/python3 tools/crop_score_map.py --model perception/models/spot_crop_cnn.onnx \\
      rings --folder /tmp/val_nospot_5006 --frames 80

Needs python3-opencv and python3-numpy (tools/install-training-deps.sh).
"""

import argparse
import csv
import os
import sys

import cv2
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import crop_network  # noqa: E402
import spot_proposals  # noqa: E402


def sigmoid(z):
    return 1.0 / (1.0 + np.exp(-z))


class CropNet:
    """An ONNX crop network (output [N, 3]: spot logit, dx, dy) and its crop side."""

    def __init__(self, path):
        if not os.path.exists(path):
            sys.exit(f"{path}: no such model file")
        try:
            self.net = cv2.dnn.readNetFromONNX(path)
        except cv2.error:
            sys.exit(f"{path}: OpenCV DNN cannot read it as an ONNX model")
        self.side = crop_network.crop_side(self.net)
        if self.side is None:
            sys.exit(f"{path}: not a crop network (no crop side from 8 to 64 gives [N, 3])")

    def score_map(self, bgr, x, y, radius):
        """Confidences of crops centred at (x + dx, y + dy), |dx|, |dy| <= radius, as the
        detector crops them (covering [c - side/2, c + side/2 - 1], edges replicated)."""
        s, pad = self.side, self.side + radius + 1
        padded = cv2.copyMakeBorder(bgr, pad, pad, pad, pad, cv2.BORDER_REPLICATE)
        crops = []
        for dy in range(-radius, radius + 1):
            for dx in range(-radius, radius + 1):
                cx, cy = x + dx + pad, y + dy + pad
                crops.append(padded[cy - s // 2:cy + s // 2, cx - s // 2:cx + s // 2])
        self.net.setInput(cv2.dnn.blobFromImages(crops, 1.0 / 255.0))
        n = 2 * radius + 1
        return sigmoid(self.net.forward()[:, 0]).reshape(n, n)


def misses(net, args):
    with open(args.per_frame, newline="") as f:
        rows = [r for r in csv.DictReader(f)
                if r["visible"] == "1" and r["outcome"] != "hit"
                and (not args.detector or r["detector"] == args.detector)]
    if not rows:
        sys.exit(f"{args.per_frame}: no missed spot (of detector '{args.detector}')"
                 if args.detector else f"{args.per_frame}: no missed spot")
    r0 = args.radius
    near = 0
    for i, r in enumerate(rows):
        path = os.path.join(r["dataset"], r["image"])
        bgr = cv2.imread(path, cv2.IMREAD_COLOR)
        if bgr is None:
            sys.exit(f"{path}: cannot read the image")
        lx, ly = float(r["label_x"]), float(r["label_y"])
        m = net.score_map(bgr, int(round(lx)), int(round(ly)), r0)
        best_near = float(m[r0 - 1:r0 + 2, r0 - 1:r0 + 2].max())
        near += int(best_near >= args.gate)
        print(f"{r['dataset']},{r['image']}: centred {m[r0, r0]:.3f}, best within 1 px "
              f"{best_near:.3f}, best within {r0} px {float(m.max()):.3f}")
        if i < args.maps:
            for row in m:
                print("    " + " ".join(f"{v:.2f}" for v in row))
    print(f"{len(rows)} missed spots; some crop within 1 px of the label at or above "
          f"{args.gate}: {near}")


def rings(net, args):
    ranker = spot_proposals.Ranker.load(args.ranker)
    r0 = args.radius
    with open(os.path.join(args.folder, "labels.csv"), newline="") as f:
        images = [r["image"] for r in csv.DictReader(f) if r["visible"] != "1"]
    images = images[:args.frames]
    if not images:
        sys.exit(f"{args.folder}: no frame without a spot")
    centre = ring = total = 0
    for image in images:
        bgr = cv2.imread(os.path.join(args.folder, image), cv2.IMREAD_COLOR)
        for x, y in spot_proposals.propose(bgr, ranker, args.proposals):
            m = net.score_map(bgr, x, y, r0)
            edge = np.concatenate([m[0], m[-1], m[1:-1, 0], m[1:-1, -1]])
            total += 1
            centre += int(m[r0, r0] >= args.gate)
            ring += int(edge.max() >= args.gate)
    print(f"{total} proposals on {len(images)} frames without a spot: at or above {args.gate} "
          f"centred {centre}, somewhere on the ring {r0} px out {ring}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--model", required=True, help="ONNX crop network")
    ap.add_argument("--radius", type=int, default=3, help="largest offset [px] (1 to 8)")
    ap.add_argument("--gate", type=float, default=0.55, help="confidence that counts as a spot")
    sub = ap.add_subparsers(dest="what", required=True)
    m = sub.add_parser("misses", help="score maps around the missed spots of a --per-frame file")
    m.add_argument("--per-frame", required=True, help="CSV of eval-detector --per-frame")
    m.add_argument("--detector", help="only the rows of this detector name")
    m.add_argument("--maps", type=int, default=0, help="print the maps of the first N")
    g = sub.add_parser("rings", help="centre against ring on proposals without a spot")
    g.add_argument("--folder", required=True, help="labelled folder (laserbt render)")
    g.add_argument("--frames", type=int, default=80, help="at most this many frames")
    g.add_argument("--proposals", type=int, default=4, help="ranked proposals per frame")
    g.add_argument("--ranker", default=os.path.join(
        os.path.dirname(os.path.abspath(__file__)), "..", "perception", "models",
        "proposal_ranker.json"))
    args = ap.parse_args()
    if not 1 <= args.radius <= 8:
        ap.error(f"--radius {args.radius}: 1 to 8")
    cv2.setNumThreads(1)
    net = CropNet(args.model)
    (misses if args.what == "misses" else rings)(net, args)


if __name__ == "__main__":
    main()
