#!/usr/bin/python3
"""Trains laserbt's learned spot detector and exports it (and a tiny YOLOv5-layout test model)
to ONNX for OpenCV DNN (perception/learned_detector.h).

The detector ranks the local maxima of half-resolution top-hat maps with a small MLP
(tools/spot_proposals.py, the mirror of perception/spot_proposals.cpp; fitted by
tools/train_proposal_ranker.py) and verifies the best with a small CNN on a 24x24 crop
(--crop) at full resolution; the CNN outputs a spot logit and the sub-pixel offset of the
spot centre from the crop centre (perception/models/README.md explains why). After export the tool
checks that OpenCV DNN reads the file and agrees with PyTorch.

Data: folders written by `laserbt render` (images + labels.csv); pass training folders only.
Evaluation seeds are kept apart (README.md lists them) and never passed here.

  /usr/bin/python3 tools/train_learned_detector.py \
      --train /tmp/l_data/train_hard_1201 --train /tmp/l_data/train_nsm_1203 \
      --train /tmp/l_data/train_hard_7001 --val /tmp/l_data/val_hard_5002 --target-fpr 1.0 \
      --out perception/models/spot_crop_cnn.onnx \
      --yolo-out perception/models/tiny_yolov5_layout.onnx --seed 1 --epochs 8 --neg-weight 2

(the command of the checked-in files; perception/models/README.md lists the render commands).

Needs python3-torch, python3-opencv, python3-numpy (tools/install-training-deps.sh).
"""

import argparse
import csv
import os
import sys
import time

import cv2
import numpy as np
import torch
from torch import nn

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import crop_network  # noqa: E402
import spot_proposals  # noqa: E402

# Crop side [px] at full resolution (--crop); a crop covers x in [cx - CROP/2, cx + CROP/2 - 1].
CROP = 24


def crop_at(padded, cx, cy):
    """CROP x CROP crop centred at (cx, cy) of an image padded by CROP on each side (edges
    replicated)."""
    x0 = cx - CROP // 2 + CROP
    y0 = cy - CROP // 2 + CROP
    return padded[y0:y0 + CROP, x0:x0 + CROP].copy()


def read_labels(folder):
    with open(os.path.join(folder, "labels.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    return [(r["image"], r["visible"] == "1", float(r["x"] or 0), float(r["y"] or 0))
            for r in rows]


def read_extra_centres(path):
    """Per image, the candidates of another detector from an `eval-detector --per-frame` file
    (column all_candidates: "x y confidence" separated by ';'), as integer crop centres."""
    out = {}
    if not path or not os.path.exists(path):
        return out
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            centres = out.setdefault(row["image"], [])
            for entry in filter(None, row.get("all_candidates", "").split(";")):
                x, y, _ = (float(v) for v in entry.split())
                centres.append((int(round(x)), int(round(y))))
    return out


def build_samples(folders, rng, pos_radius, neg_radius, jitter_copies, ranker, count,
                  extra_name=None, neg_jitter=0.0):
    """Crops (uint8 N x 24 x 24 x 3), targets (N x 3: is_spot, dx, dy), proposal statistics.
    With `extra_name`, a folder's FOLDER/extra_name (an `eval-detector --per-frame` file, e.g.
    of the classical detector) adds crops at that detector's candidates: what "combined"
    shows the network besides its own proposals.

    Positives come centred (proposals on the spot) and off centre (the jittered copies). With
    `neg_jitter` 0 every negative is centred on its proposal, that is on the peak of the
    distractor, so "something bright off the crop centre" is a spot to the network whatever it
    looks like; `neg_jitter` P moves a share P of the negatives by the same kind of random
    offset (up to 4 px per axis) so that the place in the crop tells nothing."""
    crops, targets = [], []
    frames = with_spot = covered = 0
    for folder in folders:
        extra = read_extra_centres(os.path.join(folder, extra_name)) if extra_name else {}
        for image, visible, lx, ly in read_labels(folder):
            bgr = cv2.imread(os.path.join(folder, image), cv2.IMREAD_COLOR)
            padded = cv2.copyMakeBorder(bgr, CROP, CROP, CROP, CROP, cv2.BORDER_REPLICATE)
            frames += 1
            with_spot += int(visible)
            hit = False
            for cx, cy in spot_proposals.propose(bgr, ranker, count) + extra.get(image, []):
                d = np.hypot(lx - cx, ly - cy) if visible else 1e9
                if d <= pos_radius:
                    hit = True
                    crops.append(crop_at(padded, cx, cy))
                    targets.append((1.0, lx - cx, ly - cy))
                elif d > neg_radius:
                    if neg_jitter > 0.0 and rng.random() < neg_jitter:
                        ox, oy = 0, 0
                        while ox == 0 and oy == 0:
                            ox, oy = (int(v) for v in rng.integers(-4, 5, size=2))
                        moved = np.hypot(lx - cx - ox, ly - cy - oy) if visible else 1e9
                        if moved > neg_radius:
                            cx, cy = cx + ox, cy + oy
                    crops.append(crop_at(padded, cx, cy))
                    targets.append((0.0, 0.0, 0.0))
            covered += int(hit)
            if visible:
                # Extra positives around the label: offsets the proposals may produce.
                for _ in range(jitter_copies):
                    cx = int(round(lx)) + int(rng.integers(-4, 5))
                    cy = int(round(ly)) + int(rng.integers(-4, 5))
                    crops.append(crop_at(padded, cx, cy))
                    targets.append((1.0, lx - cx, ly - cy))
    stats = {"frames": frames, "with_spot": with_spot, "proposal_recall":
             covered / max(with_spot, 1)}
    return np.stack(crops), np.array(targets, dtype=np.float32), stats


class BlurDown(nn.Module):
    """Anti-aliased downsampling: a fixed binomial [1 2 1] x [1 2 1] / 16 low-pass over each
    channel, then every second pixel (a depthwise 3x3 convolution at stride 2, padding 1).
    After a 2x2 max-pool at stride 1 it halves the size as the plain 2x2 max-pool does, but a
    feature that moves by one pixel changes the output smoothly instead of jumping between
    pooling cells."""

    def __init__(self, channels):
        super().__init__()
        k = torch.tensor([1.0, 2.0, 1.0])
        k = torch.outer(k, k) / 16.0
        # A plain attribute, not a buffer: the ONNX export then writes each layer's kernel as a
        # constant of its own. Buffers of equal shape would be merged into one initializer read
        # through Identity nodes, which OpenCV DNN 4.6 cannot load.
        self.kernel = k.expand(channels, 1, 3, 3).contiguous()
        self.channels = channels

    def forward(self, x):
        return nn.functional.conv2d(x, self.kernel, stride=2, padding=1, groups=self.channels)


def pool(channels, blur):
    return [nn.MaxPool2d(2, stride=1), BlurDown(channels)] if blur else [nn.MaxPool2d(2)]


class SpotCropNet(nn.Module):
    """CROPxCROP BGR crop (values 0..1) -> (spot logit, dx, dy [px from the crop centre]).
    With `blur` the three poolings are anti-aliased (BlurDown; --blur-pool)."""

    def __init__(self, widths=(8, 16, 24, 32), blur=False):
        super().__init__()
        c1, c2, c3, fc = widths
        self.features = nn.Sequential(
            nn.Conv2d(3, c1, 3, padding=1), nn.ReLU(), *pool(c1, blur),
            nn.Conv2d(c1, c2, 3, padding=1), nn.ReLU(), *pool(c2, blur),
            nn.Conv2d(c2, c3, 3, padding=1), nn.ReLU(), *pool(c3, blur))
        self.head = nn.Sequential(nn.Flatten(1), nn.Linear(c3 * (CROP // 8) ** 2, fc), nn.ReLU(),
                                  nn.Linear(fc, 3))

    def forward(self, x):
        return self.head(self.features(x - 0.5))


def to_tensor(crops):
    return torch.from_numpy(crops.astype(np.float32) / 255.0).permute(0, 3, 1, 2).contiguous()


def augment(x, t, gen):
    """Random flips and transposes (the spot has no preferred direction); offsets follow."""
    t = t.clone()
    if torch.rand(1, generator=gen).item() < 0.5:
        x = x.flip(3)
        t[:, 1] = -t[:, 1] - 1.0  # crop x index j -> CROP - 1 - j: offset about cx - 0.5
    if torch.rand(1, generator=gen).item() < 0.5:
        x = x.flip(2)
        t[:, 2] = -t[:, 2] - 1.0
    if torch.rand(1, generator=gen).item() < 0.5:
        x = x.transpose(2, 3)
        t[:, [1, 2]] = t[:, [2, 1]]
    gain = 0.8 + 0.4 * torch.rand(x.shape[0], 1, 1, 1, generator=gen)
    return (x * gain).clamp(0.0, 1.0), t


def state_from_onnx(path, widths, blur=False):
    """The state_dict of a crop network this tool exported to `path` (read back through OpenCV
    DNN), checked: the network rebuilt from it agrees with OpenCV's on random crops. The file
    may have plain or anti-aliased pooling; the state returned is for a network with `blur`
    pooling either way (the learned weights are the same; only the fixed low-pass differs)."""
    onnx = cv2.dnn.readNetFromONNX(path)
    blobs = {"Convolution": [], "InnerProduct": []}
    file_blur = False
    for name in onnx.getLayerNames():
        layer = onnx.getLayer(onnx.getLayerId(name))
        if layer.type not in blobs:
            continue
        if layer.type == "Convolution" and len(layer.blobs) == 1:
            file_blur = True  # a BlurDown: a depthwise convolution without a bias, not learned
            continue
        blobs[layer.type].append([b.copy() for b in layer.blobs])
    layers = blobs["Convolution"] + blobs["InnerProduct"]

    def learned_keys(net):
        keys = [f"features.{i}" for i, m in enumerate(net.features) if isinstance(m, nn.Conv2d)]
        return keys + ["head.1", "head.3"]

    net = SpotCropNet(tuple(widths), file_blur)
    state = net.state_dict()
    keys = learned_keys(net)
    if len(layers) != len(keys) or any(len(b) != 2 for b in layers):
        sys.exit(f"{path}: not a crop network of this tool (layers {[len(b) for b in layers]})")
    for key, (w, b) in zip(keys, layers):
        if w.size != state[key + ".weight"].numel() or b.size != state[key + ".bias"].numel():
            sys.exit(f"{path}: {key} has {w.shape} weights, not {tuple(state[key + '.weight'].shape)}"
                     f" (--widths {' '.join(map(str, widths))} --crop {CROP}?)")
        state[key + ".weight"] = torch.from_numpy(w.reshape(state[key + ".weight"].shape))
        state[key + ".bias"] = torch.from_numpy(b.reshape(-1))
    net.load_state_dict(state)
    net.eval()
    x = np.random.default_rng(0).random((4, 3, CROP, CROP), dtype=np.float32)
    onnx.setInput(x)
    with torch.no_grad():
        diff = float(np.abs(onnx.forward() - net(torch.from_numpy(x)).numpy()).max())
    if diff > 1e-4:
        sys.exit(f"{path}: the rebuilt network differs from OpenCV's by {diff}")
    if file_blur == blur:
        return net.state_dict()
    out = SpotCropNet(tuple(widths), blur)
    moved = out.state_dict()
    for src, dst in zip(keys, learned_keys(out)):
        moved[dst + ".weight"] = state[src + ".weight"]
        moved[dst + ".bias"] = state[src + ".bias"]
    return moved


def train(crops, targets, args):
    gen = torch.Generator().manual_seed(args.seed)
    torch.manual_seed(args.seed)
    net = SpotCropNet(tuple(args.widths), args.blur_pool)
    if args.init:
        net.load_state_dict(torch.load(args.init))
    elif args.init_onnx:
        net.load_state_dict(state_from_onnx(args.init_onnx, args.widths, args.blur_pool))
    n = len(crops)
    perm = torch.randperm(n, generator=gen)
    n_val = n // 10
    val, tr = perm[:n_val], perm[n_val:]
    x_all, t_all = to_tensor(crops), torch.from_numpy(targets)
    opt = torch.optim.Adam(net.parameters(), lr=args.lr)
    sched = torch.optim.lr_scheduler.CosineAnnealingLR(opt, T_max=args.epochs)
    bce = nn.BCEWithLogitsLoss(reduction="none")
    for epoch in range(args.epochs):
        net.train()
        t0 = time.time()
        order = tr[torch.randperm(len(tr), generator=gen)]
        total = 0.0
        for i in range(0, len(order), args.batch):
            idx = order[i:i + args.batch]
            x, t = augment(x_all[idx], t_all[idx], gen)
            out = net(x)
            w = torch.where(t[:, 0] > 0.5, torch.tensor(1.0), torch.tensor(args.neg_weight))
            if args.centred_weight != 1.0:
                # At run time a spot's crop is centred on it (a proposal sits on its peak), but
                # most training positives are cropped off it: weigh the centred ones up.
                centred = (t[:, 0] > 0.5) & (t[:, 1:].norm(dim=1) < args.centred_px)
                w = torch.where(centred, w * args.centred_weight, w)
            if args.focal_gamma > 0:
                # Focal loss: a crop the network already gets right weighs little. The weights
                # are scaled to a mean of 1, so the offset term keeps its share of the loss.
                with torch.no_grad():
                    p = torch.sigmoid(out[:, 0])
                    focal = (1.0 - torch.where(t[:, 0] > 0.5, p, 1.0 - p)).pow(args.focal_gamma)
                    w = w * focal / focal.mean().clamp_min(1e-12)
            loss_cls = (bce(out[:, 0], t[:, 0]) * w).mean()
            pos = t[:, 0] > 0.5
            loss_off = nn.functional.smooth_l1_loss(out[pos, 1:], t[pos, 1:]) if pos.any() else 0
            loss = loss_cls + 0.1 * loss_off
            opt.zero_grad()
            loss.backward()
            opt.step()
            total += float(loss) * len(idx)
        sched.step()
        net.eval()
        with torch.no_grad():
            out = net(x_all[val])
            t = t_all[val]
            prob = torch.sigmoid(out[:, 0])
            pos = t[:, 0] > 0.5
            tpr = float((prob[pos] >= 0.55).float().mean())
            fpr = float((prob[~pos] >= 0.55).float().mean())
            off = float((out[pos, 1:] - t[pos, 1:]).norm(dim=1).median())
        print(f"epoch {epoch + 1}/{args.epochs}: loss {total / len(tr):.4f}; validation crops: "
              f"tpr {tpr:.4f} fpr {fpr:.5f} median offset error {off:.2f} px "
              f"({time.time() - t0:.0f} s)", flush=True)
    return net, {"val_tpr": tpr, "val_fpr": fpr, "val_offset_px": off}


def frame_scores(net, folders, ranker, count):
    """Per validation frame: best logit among proposals, and whether its refined position is
    within 8 px of a visible spot (the eval-detector rule)."""
    best, correct, visible = [], [], []
    net.eval()
    for folder in folders:
        for image, vis, lx, ly in read_labels(folder):
            bgr = cv2.imread(os.path.join(folder, image), cv2.IMREAD_COLOR)
            padded = cv2.copyMakeBorder(bgr, CROP, CROP, CROP, CROP, cv2.BORDER_REPLICATE)
            centres = spot_proposals.propose(bgr, ranker, count)
            visible.append(vis)
            if not centres:
                best.append(-1e9)
                correct.append(False)
                continue
            with torch.no_grad():
                out = net(to_tensor(np.stack([crop_at(padded, cx, cy) for cx, cy in centres])))
            i = int(out[:, 0].argmax())
            best.append(float(out[i, 0]))
            px, py = centres[i][0] + float(out[i, 1]), centres[i][1] + float(out[i, 2])
            correct.append(bool(vis and np.hypot(px - lx, py - ly) <= 8.0))
    return np.array(best), np.array(correct), np.array(visible)


def calibrate(net, folders, target_fpr, ranker, count, gate=0.55):
    """Shifts the output logit so that frames without a spot (and wrong best candidates) reach
    the gate at most at `target_fpr` on the validation frames; returns the shift and figures."""
    best, correct, visible = frame_scores(net, folders, ranker, count)
    gate_logit = float(np.log(gate / (1.0 - gate)))
    wrong = best[~visible]
    # Smallest shift s >= 0 with (wrong + s >= gate_logit) rate <= target_fpr.
    k = int(np.floor(target_fpr * len(wrong)))
    ordered = np.sort(wrong)[::-1]
    threshold = ordered[k] if k < len(ordered) else -1e9
    shift = max(0.0, float(threshold - gate_logit) + 1e-3)
    fig = {}
    for name, s in (("before", 0.0), ("after", shift)):
        fig[name] = {
            "val_recall": float(((best - s >= gate_logit) & correct).sum() / max(visible.sum(), 1)),
            "val_fpr": float((wrong - s >= gate_logit).sum() / max(len(wrong), 1))}
    fig["logit_shift"] = shift
    fig["val_frames"] = int(len(best))
    return shift, fig


def first_stage_confidences(model_path, crops):
    """The confidence sigmoid(logit) of the crop network in `model_path` (ONNX, any crop side up
    to the cache's) on the centre of each cached crop: what the detector's first network said at
    the place the verifier is shown."""
    dnn = cv2.dnn.readNetFromONNX(model_path)
    side = crop_network.crop_side(dnn, crops.shape[1])
    if side is None:
        sys.exit(f"{model_path}: not a crop network taking crops of at most {crops.shape[1]} px")
    # A cached crop covers [c - CROP/2, c + CROP/2 - 1]; one of side s [c - s/2, c + s/2 - 1].
    o = (crops.shape[1] - side) // 2
    out = np.empty(len(crops), np.float32)
    for i in range(0, len(crops), 4096):
        x = to_tensor(crops[i:i + 4096, o:o + side, o:o + side]).numpy()
        dnn.setInput(x)
        out[i:i + len(x)] = 1.0 / (1.0 + np.exp(-dnn.forward()[:, 0]))
    return out, side


def export_onnx(net, path):
    net.eval()
    dummy = torch.zeros(4, 3, CROP, CROP)
    torch.onnx.export(net, dummy, path, opset_version=11, input_names=["crops"],
                      output_names=["spot"], dynamic_axes={"crops": {0: "n"}, "spot": {0: "n"}})


class TinyYoloV5Layout(nn.Module):
    """A fixed-weight network with the output layout of an exported YOLOv5 model:
    input 1x3x128x128 RGB in 0..1, output 1 x 1024 x 7 rows (cx, cy, w, h [input px],
    objectness, score of class 0 "red spot", score of class 1 (always ~0.0067)),
    one row per cell of a stride-4 32x32 grid. Objectness is high where the cell's mean red
    excess R - (G + B) / 2 exceeds 0.1; the box is the cell centre, 24 x 24 input px."""

    def __init__(self):
        super().__init__()
        self.red = nn.Conv2d(3, 1, 1, bias=False)
        with torch.no_grad():
            self.red.weight[:] = torch.tensor([1.0, -0.5, -0.5]).view(1, 3, 1, 1)
        self.pool = nn.AvgPool2d(4)
        ys, xs = torch.meshgrid(torch.arange(32.0), torch.arange(32.0), indexing="ij")
        xy = torch.stack([(xs + 0.5) * 4.0, (ys + 0.5) * 4.0], dim=-1).view(1, 1024, 2)
        self.register_buffer("xy", xy)
        self.register_buffer("wh", torch.full((1, 1024, 2), 24.0))
        self.register_buffer("cls1", torch.full((1, 1024, 1), 1.0 / (1.0 + np.exp(5.0))))

    def forward(self, x):
        m = self.pool(self.red(x)).view(1, 1024, 1)
        obj = torch.sigmoid(40.0 * (m - 0.1))
        cls0 = torch.sigmoid(40.0 * (m - 0.05))
        return torch.cat([self.xy, self.wh, obj, cls0, self.cls1], dim=2)


def export_tiny_yolo(path):
    net = TinyYoloV5Layout().eval()
    torch.onnx.export(net, torch.zeros(1, 3, 128, 128), path, opset_version=11,
                      input_names=["images"], output_names=["output0"])
    x = torch.rand(1, 3, 128, 128, generator=torch.Generator().manual_seed(3))
    dnn = cv2.dnn.readNetFromONNX(path)
    dnn.setInput(x.numpy())
    with torch.no_grad():
        diff = float(np.abs(dnn.forward() - net(x).numpy()).max())
    print(f"tiny YOLOv5-layout model, OpenCV DNN vs PyTorch: max |difference| {diff:.2e}")
    if diff > 1e-4:
        sys.exit(f"{path}: OpenCV DNN disagrees with PyTorch (max difference {diff})")


def check_onnx(net, crops, path):
    """OpenCV DNN must read the file and agree with PyTorch."""
    dnn = cv2.dnn.readNetFromONNX(path)
    x = to_tensor(crops[:24])
    dnn.setInput(x.numpy())
    got = dnn.forward()
    with torch.no_grad():
        want = net(x).numpy()
    diff = float(np.abs(got - want).max())
    print(f"OpenCV DNN vs PyTorch on 24 crops: max |difference| {diff:.2e}")
    if diff > 1e-3:
        sys.exit(f"{path}: OpenCV DNN disagrees with PyTorch (max difference {diff})")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--train", action="append", default=[],
                    help="a `laserbt render` folder (training seeds only); repeatable")
    ap.add_argument("--out", help="ONNX file of the crop network (required unless --yolo-only)")
    ap.add_argument("--yolo-out", help="also export the tiny YOLOv5-layout test model here")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--epochs", type=int, default=8)
    ap.add_argument("--batch", type=int, default=256)
    ap.add_argument("--neg-weight", type=float, default=1.0)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--cache", help="npz cache of the crops (built when missing)")
    ap.add_argument("--val", action="append",
                    help="validation `laserbt render` folder for the logit calibration "
                         "(not a training or evaluation seed); repeatable")
    ap.add_argument("--target-fpr", type=float, default=0.002,
                    help="frame false-positive rate the calibration aims at on --val")
    ap.add_argument("--state", help="also save the PyTorch state_dict here")
    ap.add_argument("--init", help="start from this saved state_dict (--state of an earlier run) "
                    "instead of random weights")
    ap.add_argument("--init-onnx", metavar="ONNX",
                    help="start from the weights of a crop network this tool exported (e.g. the "
                    "checked-in model, to go on training it on more frames)")
    ap.add_argument("--lr", type=float, default=3e-3, help="Adam learning rate at the start")
    ap.add_argument("--widths", type=int, nargs=4, default=[8, 16, 24, 32],
                    metavar=("C1", "C2", "C3", "FC"),
                    help="channels of the three conv layers and width of the hidden layer")
    ap.add_argument("--crop", type=int, default=24,
                    help="crop side [px], a multiple of 8 from 16 to 64; the C++ detector "
                         "reads it from the model's input")
    ap.add_argument("--extra-centres", metavar="NAME",
                    help="also crop at the candidates listed in TRAIN_DIR/NAME, an "
                         "`eval-detector --per-frame` file (e.g. of the classical detector)")
    ap.add_argument("--ranker", default=os.path.join(
        os.path.dirname(os.path.abspath(__file__)), "..", "perception", "models",
        "proposal_ranker.json"), help="proposal ranker (tools/train_proposal_ranker.py --json)")
    ap.add_argument("--train-proposals", type=int, default=32,
                    help="ranked proposals cropped per training frame")
    ap.add_argument("--proposals", type=int, default=16,
                    help="ranked proposals per frame for the --val figures (as `learned`)")
    ap.add_argument("--centred-weight", type=float, default=1.0, metavar="W",
                    help="weight of the positive crops whose spot is less than --centred-px "
                         "from the crop centre (1: as every other positive)")
    ap.add_argument("--centred-px", type=float, default=2.0,
                    help="see --centred-weight [px]")
    ap.add_argument("--focal-gamma", type=float, default=0.0, metavar="G",
                    help="weigh each crop's classification loss by (1 - p)^G, p the probability "
                         "the network gives its true class (focal loss; 0: plain cross-entropy)")
    ap.add_argument("--blur-pool", action="store_true",
                    help="anti-aliased pooling (a 2x2 max-pool at stride 1, then a fixed "
                         "binomial low-pass at stride 2): the score changes smoothly when the "
                         "spot moves by a pixel in the crop (perception/models/README.md)")
    ap.add_argument("--negative-jitter", type=float, default=0.0, metavar="P",
                    help="share of the negative crops moved off their proposal by a random "
                         "offset of up to 4 px per axis, as the extra positives are (0: all "
                         "centred, the earlier models)")
    ap.add_argument("--verifier-for", metavar="ONNX",
                    help="train a verifier for this crop network: only on the crops it scores "
                         "at least --verifier-min (and every positive)")
    ap.add_argument("--verifier-min", type=float, default=0.1,
                    help="the first network's confidence from which the verifier is asked")
    ap.add_argument("--verifier-easy-share", type=float, default=0.05,
                    help="share of the other negatives a verifier is also trained on")
    ap.add_argument("--yolo-only", action="store_true",
                    help="only export the tiny YOLOv5-layout model (--yolo-out); no training")
    args = ap.parse_args()
    if args.crop % 8 or not 16 <= args.crop <= 64:
        ap.error(f"--crop {args.crop}: a multiple of 8 from 16 to 64")
    if args.epochs < 1:
        ap.error(f"--epochs {args.epochs}: at least 1")
    if not 0.0 < args.centred_weight <= 100.0 or not 0.0 < args.centred_px <= 12.0:
        ap.error(f"--centred-weight {args.centred_weight} / --centred-px {args.centred_px}: "
                 "a weight in (0, 100] and a radius in (0, 12] px")
    if not 0.0 <= args.focal_gamma <= 5.0:
        ap.error(f"--focal-gamma {args.focal_gamma}: from 0 to 5")
    if not 0.0 <= args.negative_jitter <= 1.0:
        ap.error(f"--negative-jitter {args.negative_jitter}: a share from 0 to 1")
    global CROP
    CROP = args.crop
    torch.set_num_threads(args.threads)
    if args.yolo_only:
        if not args.yolo_out:
            ap.error("--yolo-only needs --yolo-out")
        export_tiny_yolo(args.yolo_out)
        print(f"wrote {args.yolo_out} ({os.path.getsize(args.yolo_out)} bytes)")
        return
    if not args.train or not args.out:
        ap.error("--train (at least one) and --out are required")
    rng = np.random.default_rng(args.seed)
    ranker = spot_proposals.Ranker.load(args.ranker)
    t0 = time.time()
    if args.cache and os.path.exists(args.cache):
        z = np.load(args.cache, allow_pickle=True)
        crops, targets, stats = z["crops"], z["targets"], dict(z["stats"].item())
        if crops.shape[1] != CROP:
            sys.exit(f"{args.cache}: crops of {crops.shape[1]} px, not --crop {CROP}")
        if stats.get("negative_jitter", 0.0) != args.negative_jitter:
            sys.exit(f"{args.cache}: built with --negative-jitter "
                     f"{stats.get('negative_jitter', 0.0)}, not {args.negative_jitter}")
    else:
        crops, targets, stats = build_samples(args.train, rng, pos_radius=6.0, neg_radius=10.0,
                                              jitter_copies=3, ranker=ranker,
                                              count=args.train_proposals,
                                              extra_name=args.extra_centres,
                                              neg_jitter=args.negative_jitter)
        stats["negative_jitter"] = args.negative_jitter
        if args.cache:
            np.savez(args.cache, crops=crops, targets=targets, stats=np.array(stats))
    print(f"{stats['frames']} frames ({stats['with_spot']} with a spot), proposal recall "
          f"(a proposal within 6 px) {stats['proposal_recall']:.4f}; {len(crops)} crops, "
          f"{int(targets[:, 0].sum())} positive ({time.time() - t0:.0f} s)", flush=True)
    if args.verifier_for:
        # A verifier only sees the crops the first network did not rule out: keep those
        # negatives (the hard ones) and every positive.
        conf, side = first_stage_confidences(args.verifier_for, crops)
        easy = rng.random(len(crops)) < args.verifier_easy_share
        keep = (targets[:, 0] > 0.5) | (conf >= args.verifier_min) | easy
        print(f"verifier for {args.verifier_for} ({side} px crops): {int(keep.sum())} of "
              f"{len(crops)} crops kept (every positive, negatives the first network scores "
              f">= {args.verifier_min}: {int(((conf >= args.verifier_min) & (targets[:, 0] < 0.5)).sum())}, "
              f"others: {int((easy & (conf < args.verifier_min) & (targets[:, 0] < 0.5)).sum())})",
              flush=True)
        crops, targets = crops[keep], targets[keep]
    net, figures = train(crops, targets, args)
    if args.val:
        shift, cal = calibrate(net, args.val, args.target_fpr, ranker, args.proposals)
        print(f"calibration on {args.val}: {cal}", flush=True)
        figures["calibration"] = cal
        with torch.no_grad():
            net.head[-1].bias[0] -= shift  # baked into the model: the gate stays 0.55
    if args.state:
        torch.save(net.state_dict(), args.state)
    export_onnx(net, args.out)
    check_onnx(net, crops, args.out)
    print(f"wrote {args.out} ({os.path.getsize(args.out)} bytes); {figures}")
    if args.yolo_out:
        export_tiny_yolo(args.yolo_out)
        print(f"wrote {args.yolo_out} ({os.path.getsize(args.yolo_out)} bytes)")


if __name__ == "__main__":
    main()
