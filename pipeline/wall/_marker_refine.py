"""Sub-pixel ArUco corners by aligning the marker's known image to the frame (ECC, homography).

The corner refinements of cv2.aruco look at the marker's outline only: ``cornerSubPix`` at a few
pixels around each corner, AprilTag's at the four border lines. On small markers (20-40 px) both
left 0.3-0.5 px of corner error that does not average out over the frames of a static camera (the
same compressed image again), enough for 1 cm at the far side of the wall. The marker's pattern is
known, so its whole image (border and bits, every edge inside) can be aligned instead:
``cv2.findTransformECC`` with a homography, started from the detected corners.
"""

from __future__ import annotations

import cv2
import numpy as np

__all__ = ["MarkerTemplate"]

_CRITERIA = (cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_COUNT, 50, 1e-6)
_MARGIN_BITS = 0.5  # white quiet zone assumed around the printed marker, in bit cells
_MIN_CORRELATION = 0.8  # ECC's correlation below this: the marker is occluded or blurred, keep the detection
_MAX_SHIFT_PX = 1.5  # a refinement moving a corner further than this is rejected


class MarkerTemplate:
    """Refines the corners of markers of one ArUco dictionary."""

    def __init__(self, dictionary: cv2.aruco.Dictionary) -> None:
        self._dictionary = dictionary
        self._cells = dictionary.markerSize + 2  # bits plus the black border, per side

    def refine(self, gray: np.ndarray, marker_id: int, corners: np.ndarray) -> np.ndarray:
        """Corners (4, 2) px (ArUco order, pixel centres at integers) aligned on ``gray`` (H, W) uint8.

        Returns ``corners`` unchanged when the alignment fails, fits badly or moves a corner too far.
        """
        side_px = float(np.mean(np.linalg.norm(corners - np.roll(corners, 1, axis=0), axis=1)))
        template, template_corners = self._template(marker_id, side_px)
        warp = cv2.getPerspectiveTransform(template_corners.astype(np.float32), corners.astype(np.float32))
        try:
            rho, warp = cv2.findTransformECC(
                template, gray, warp.astype(np.float32), cv2.MOTION_HOMOGRAPHY, _CRITERIA, None, 1
            )
        except cv2.error:
            return corners
        refined = cv2.perspectiveTransform(template_corners[None].astype(np.float64), warp.astype(np.float64))[0]
        if rho < _MIN_CORRELATION or np.abs(refined - corners).max() > _MAX_SHIFT_PX:
            return corners
        return refined

    def _template(self, marker_id: int, side_px: float) -> tuple[np.ndarray, np.ndarray]:
        """The marker's image (uint8) at about the frame's resolution and its corners in it (4, 2)."""
        per_cell = int(np.clip(round(side_px / self._cells), 3, 12))
        side = per_cell * self._cells
        margin = round(_MARGIN_BITS * per_cell)
        tile = cv2.aruco.generateImageMarker(self._dictionary, marker_id, side)
        tile = cv2.copyMakeBorder(tile, margin, margin, margin, margin, cv2.BORDER_CONSTANT, value=255)
        lo, hi = margin - 0.5, margin + side - 0.5
        return tile, np.array([[lo, lo], [hi, lo], [hi, hi], [lo, hi]])
