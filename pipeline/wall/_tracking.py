"""Frame-to-frame homographies from feature matches on the wall (OpenCV SIFT/ORB + RANSAC), ECC-refined."""

from __future__ import annotations

from dataclasses import dataclass, replace

import cv2
import numpy as np

from pipeline.wall._config import TrackingConfig
from pipeline.wall._homography import HomographyFit, apply_homography

__all__ = ["FeatureTracker", "Features", "boxes_mask"]

_ECC_CRITERIA = (cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_COUNT, 100, 1e-7)


@dataclass(frozen=True)
class Features:
    """Key points (K, 2) in full-resolution pixels, their descriptors (K, D), and the tracking image.

    ``gray`` is the downscaled float32 grey image, ``scale`` its size over the full frame's, and
    ``exclude`` its mask (0 = not wall, e.g. the climber) or None.
    """

    points: np.ndarray
    descriptors: np.ndarray | None
    gray: np.ndarray
    scale: float
    exclude: np.ndarray | None = None


def boxes_mask(shape: tuple[int, int], boxes: np.ndarray | None) -> np.ndarray | None:
    """uint8 mask (H, W): 255 where features may be taken, 0 inside ``boxes`` (k, 4) [x0, y0, x1, y1] px."""
    if boxes is None or len(boxes) == 0:
        return None
    mask = np.full(shape, 255, np.uint8)
    for x0, y0, x1, y1 in np.asarray(boxes, float):
        if np.all(np.isfinite([x0, y0, x1, y1])):
            cv2.rectangle(mask, (int(x0), int(y0)), (int(np.ceil(x1)), int(np.ceil(y1))), 0, thickness=-1)
    return mask


class FeatureTracker:
    """Detects features on a downscaled grey image and fits ``a_H_b`` between two frames."""

    def __init__(self, config: TrackingConfig) -> None:
        self._config = config
        if config.features == "sift":
            self._detector = cv2.SIFT_create(nfeatures=config.max_features, contrastThreshold=0.01)
            self._matcher = cv2.BFMatcher(cv2.NORM_L2)
        else:
            self._detector = cv2.ORB_create(nfeatures=config.max_features)
            self._matcher = cv2.BFMatcher(cv2.NORM_HAMMING)

    def detect(self, image: np.ndarray, exclude: np.ndarray | None = None) -> Features:
        """Features of a BGR or grey image (H, W[, 3]); ``exclude`` (H, W) uint8, 0 = masked out."""
        gray = image if image.ndim == 2 else cv2.cvtColor(image, cv2.COLOR_BGR2GRAY)
        scale = min(1.0, self._config.max_side_px / max(gray.shape))
        small = cv2.resize(gray, None, fx=scale, fy=scale, interpolation=cv2.INTER_AREA) if scale < 1 else gray
        mask = None if exclude is None else cv2.resize(exclude, small.shape[::-1], interpolation=cv2.INTER_NEAREST)
        keypoints, descriptors = self._detector.detectAndCompute(small, mask)
        points = np.array([k.pt for k in keypoints], float).reshape(-1, 2)
        return Features((points + 0.5) / scale - 0.5, descriptors, small.astype(np.float32), scale, mask)

    def match(self, a: Features, b: Features) -> HomographyFit:
        """Fit ``a_H_b`` (pixels of b -> pixels of a); falsy with a reason when too few inliers."""
        if a.descriptors is None or b.descriptors is None or len(a.points) < 8 or len(b.points) < 8:
            return HomographyFit(False, "too few features (texture-less or masked-out frame)")
        pairs = self._matcher.knnMatch(b.descriptors, a.descriptors, k=2)
        good = [p[0] for p in pairs if len(p) == 2 and p[0].distance < self._config.ratio * p[1].distance]
        if len(good) < self._config.min_inliers:
            return HomographyFit(False, f"{len(good)} feature matches, need {self._config.min_inliers}")
        src = b.points[[m.queryIdx for m in good]]
        dst = a.points[[m.trainIdx for m in good]]
        return self._fit(src, dst)

    def refine(self, a: Features, b: Features, fit: HomographyFit) -> HomographyFit:
        """Refine ``a_H_b`` by ECC image alignment, pixels that disagree (the climber) masked out.

        The refinement is kept only if it converges within ``ecc_max_shift_px`` of the feature fit.
        """
        S = _scaling(a.scale)
        small_H = S @ fit.H @ np.linalg.inv(_scaling(b.scale))
        refined = _ecc(a, b, small_H)
        if refined is None:
            return fit
        H = np.linalg.inv(S) @ refined @ _scaling(b.scale)
        corners = _frame_corners(b)
        if (
            np.abs(apply_homography(H, corners) - apply_homography(fit.H, corners)).max()
            > self._config.ecc_max_shift_px
        ):
            return fit
        return replace(fit, H=H / H[2, 2])

    def _fit(self, src: np.ndarray, dst: np.ndarray) -> HomographyFit:
        cv2.setRNGSeed(0)  # RANSAC draws: the same inputs give the same homography
        H, mask = cv2.findHomography(src, dst, cv2.USAC_MAGSAC, self._config.ransac_px, maxIters=5000, confidence=0.999)
        if H is None:
            return HomographyFit(False, "RANSAC found no homography between the frames")
        inliers = mask.ravel().astype(bool)
        if inliers.sum() < self._config.min_inliers:
            reason = f"{inliers.sum()} RANSAC inliers, need {self._config.min_inliers}"
            return HomographyFit(False, reason, inliers=inliers)
        err = apply_homography(H, src[inliers]) - dst[inliers]
        return HomographyFit(True, "", H / H[2, 2], float(np.sqrt(np.mean(np.sum(err**2, 1)))), inliers)


def _scaling(scale: float) -> np.ndarray:
    """Full-resolution pixels -> downscaled pixels (pixel centres kept)."""
    return np.array([[scale, 0, 0.5 * scale - 0.5], [0, scale, 0.5 * scale - 0.5], [0, 0, 1.0]])


def _frame_corners(f: Features) -> np.ndarray:
    h, w = f.gray.shape
    return np.array([[0, 0], [w, 0], [w, h], [0, h]], float) / f.scale


def _ecc(a: Features, b: Features, a_H_b: np.ndarray) -> np.ndarray | None:
    """ECC-refined a_H_b on the small images, or None if it fails. ECC warps template a into b."""
    warp = np.linalg.inv(a_H_b).astype(np.float32)
    size = a.gray.shape[::-1]
    flags = cv2.INTER_LINEAR + cv2.WARP_INVERSE_MAP
    b_in_a = cv2.warpPerspective(b.gray, warp, size, flags=flags)
    valid = cv2.warpPerspective(np.ones_like(b.gray), warp, size, flags=cv2.INTER_NEAREST + cv2.WARP_INVERSE_MAP)
    residual = np.abs(cv2.GaussianBlur(b_in_a, (0, 0), 1.5) - cv2.GaussianBlur(a.gray, (0, 0), 1.5))
    mask = ((residual < 12) & (valid > 0)).astype(np.uint8)
    if a.exclude is not None:
        mask &= (a.exclude > 0).astype(np.uint8)
    mask = cv2.erode(mask, np.ones((7, 7), np.uint8))
    if mask.mean() < 0.2:
        return None
    # The mask is in the template's (a's) frame: findTransformECC's inputMask would take it as b's.
    b_mask = np.full(b.gray.shape, 255, np.uint8) if b.exclude is None else b.exclude
    try:
        _, warp = cv2.findTransformECCWithMask(
            a.gray, b.gray, mask, b_mask, warp, cv2.MOTION_HOMOGRAPHY, _ECC_CRITERIA, 5
        )
    except cv2.error:
        return None
    H = np.linalg.inv(warp.astype(float))
    return H / H[2, 2]
