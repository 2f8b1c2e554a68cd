"""Colour blobs in a patch of the wall rectified onto the wall plane: what differs from the wall."""

from __future__ import annotations

import cv2
import numpy as np

__all__ = ["HOLD_SIZE_M", "MIN_CONTRAST", "PATCH_PPM", "one_blob_offset", "wall_colour_mask"]

#: Resolution of the rectified patches (pixels per metre).
PATCH_PPM = 250.0
#: Blob sizes (m, side of the square of the same area) of a hold: a small foothold to a big sloper.
HOLD_SIZE_M = (0.03, 0.25)
#: Colour difference (CIELAB) below which a pixel is wall, whatever Otsu's threshold says.
MIN_CONTRAST = 20.0


def wall_colour_mask(patch: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The patch in CIELAB (n, n, 3) float, and where its colour differs from the wall's (the
    median of its border) by more than Otsu's threshold, at least :data:`MIN_CONTRAST` (n, n) bool."""
    lab = cv2.cvtColor(patch, cv2.COLOR_BGR2LAB).astype(float)
    border = np.concatenate([lab[:4].reshape(-1, 3), lab[-4:].reshape(-1, 3), lab[:, :4].reshape(-1, 3),
                             lab[:, -4:].reshape(-1, 3)])  # fmt: skip
    diff = np.linalg.norm(lab - np.median(border, axis=0), axis=2)
    otsu, _ = cv2.threshold(np.clip(diff, 0, 255).astype(np.uint8), 0, 255, cv2.THRESH_BINARY + cv2.THRESH_OTSU)
    return lab, diff > max(otsu, MIN_CONTRAST)


def one_blob_offset(mask: np.ndarray, on_m: float, size_m: tuple[float, float]) -> np.ndarray | None:
    """Offset (2,) m in wall-plane (u, v) from the centre of the square patch ``mask`` (n, n) bool
    to the centre of its one blob of ``size_m`` (side of the square of the same area) within
    ``on_m`` of the centre, or None (none, or more than one)."""
    opened = cv2.morphologyEx(mask.astype(np.uint8), cv2.MORPH_OPEN, np.ones((3, 3), np.uint8))
    count, labels, stats, centres = cv2.connectedComponentsWithStats(opened)
    centre = (np.array(mask.shape[1::-1]) - 1) / 2.0
    found = []
    for i in range(1, count):
        side = np.sqrt(stats[i, cv2.CC_STAT_AREA]) / PATCH_PPM
        if not size_m[0] <= side <= size_m[1]:
            continue
        ys, xs = np.nonzero(labels == i)
        if np.min(np.hypot(xs - centre[0], ys - centre[1])) / PATCH_PPM <= on_m:
            found.append(centres[i])
    if len(found) != 1:
        return None
    x, y = found[0] - centre
    return np.array([x, -y]) / PATCH_PPM
