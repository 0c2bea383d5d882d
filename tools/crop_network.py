"""The crop-network layout of laserbt's learned detector, as the Python tools read it
(perception/learned_detector.cpp, checkedCropSide, is the C++ side): an ONNX network that
takes [N, 3, S, S] crops and gives [N, 3] (spot logit, dx, dy)."""

import cv2
import numpy as np


def crop_side(dnn, max_side=64):
    """The smallest side S in 8, 16, ..., max_side for which `dnn` (cv2.dnn.Net) maps two grey
    S x S crops to a [2, 3] output; None when there is none."""
    for s in range(8, max_side + 1, 8):
        try:
            dnn.setInput(np.full((2, 3, s, s), 0.5, np.float32))
            if dnn.forward().shape == (2, 3):
                return s
        except cv2.error:
            continue
    return None
