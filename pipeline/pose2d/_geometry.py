"""Regions of interest and the affine maps between image pixels and model-input tensors.

Image pixels follow OpenCV: the centre of pixel (0, 0) is at (0, 0), x right, y down. A model
tensor of side S has the same convention; the models themselves output coordinates in "corner"
units (0 = left edge of the tensor, S = right edge), converted by :func:`tensor_to_image`.
"""

from __future__ import annotations

from typing import NamedTuple

import cv2
import numpy as np

__all__ = [
    "Roi",
    "apply_affine",
    "image_from_letterbox",
    "image_from_roi",
    "roi_from_box",
    "roi_from_points",
    "tensor_to_image",
    "warp_to_tensor",
]


class Roi(NamedTuple):
    """A square, rotated region of interest in image pixels.

    ``rotation`` (rad) turns the ROI's "up" axis away from the image's; positive is clockwise
    on screen (y down), as in MediaPipe's ``NormalizedRect.rotation``.
    """

    cx: float
    cy: float
    size: float
    rotation: float


def roi_from_points(center: np.ndarray, scale_point: np.ndarray, *, scale: float = 1.25) -> Roi:
    """The ROI MediaPipe derives from a hip centre and a size/rotation point (pixels).

    Side = ``scale`` x 2 x |scale_point - center|; rotation makes center -> scale_point point up
    (MediaPipe's AlignmentPointsRects with target angle 90 deg, then RectTransformation).

    >>> roi_from_points(np.array([100.0, 200.0]), np.array([100.0, 150.0]))
    Roi(cx=100.0, cy=200.0, size=125.0, rotation=0.0)
    """
    d = np.asarray(scale_point, float) - np.asarray(center, float)
    angle = np.pi / 2 - np.arctan2(-d[1], d[0])
    angle = (angle + np.pi) % (2 * np.pi) - np.pi
    return Roi(float(center[0]), float(center[1]), float(2.0 * scale * np.hypot(*d)), float(angle))


def roi_from_box(box: tuple[float, float, float, float], *, scale: float = 1.25) -> Roi:
    """An upright square ROI on a box (x0, y0, x1, y1) drawn around a person: side = scale x long side.

    >>> roi_from_box((0.0, 0.0, 100.0, 200.0))
    Roi(cx=50.0, cy=100.0, size=250.0, rotation=0.0)
    """
    x0, y0, x1, y1 = (float(v) for v in box)
    return Roi((x0 + x1) / 2, (y0 + y1) / 2, scale * max(x1 - x0, y1 - y0), 0.0)


def image_from_roi(roi: Roi, side: int) -> np.ndarray:
    """(2, 3) affine map from ROI-tensor pixels (side x side) to image pixels."""
    k = roi.size / side
    c, s = np.cos(roi.rotation) * k, np.sin(roi.rotation) * k
    h = side / 2.0 - 0.5
    return np.array([[c, -s, roi.cx - c * h + s * h], [s, c, roi.cy - s * h - c * h]])


def image_from_letterbox(width: int, height: int, side: int) -> np.ndarray:
    """(2, 3) affine map from a side x side letterboxed tensor (aspect kept, centred) to image pixels."""
    s = min(side / width, side / height)
    ox, oy = (side - s * width) / 2.0, (side - s * height) / 2.0
    return np.array([[1 / s, 0.0, (0.5 - ox) / s - 0.5], [0.0, 1 / s, (0.5 - oy) / s - 0.5]])


def apply_affine(M: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Map points (..., 2) by a (2, 3) affine map."""
    return points @ M[:, :2].T + M[:, 2]


def tensor_to_image(M: np.ndarray, points_corner: np.ndarray) -> np.ndarray:
    """Map model outputs (..., 2) in tensor corner units to image pixels, by ``M = image_from_*``."""
    return apply_affine(M, np.asarray(points_corner, float) - 0.5)


def warp_to_tensor(image: np.ndarray, M: np.ndarray, side: int, *, border: int = cv2.BORDER_CONSTANT) -> np.ndarray:
    """The (side, side, C) crop whose pixel (u, v) is the image at ``M @ (u, v, 1)`` (bilinear)."""
    return cv2.warpAffine(
        image, M, (side, side), flags=cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP, borderMode=border, borderValue=0
    )
