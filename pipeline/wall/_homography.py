"""Homography estimation with a failure-with-a-reason result, and point transfer."""

from __future__ import annotations

from dataclasses import dataclass, field

import cv2
import numpy as np

__all__ = ["HomographyFit", "apply_homography", "fit_homography"]


@dataclass(frozen=True)
class HomographyFit:
    """Result of a homography estimate; falsy when it failed.

    Attributes
    ----------
    success : bool
        Whether ``H`` can be used.
    reason : str
        Why it failed ("" on success).
    H : (3, 3) float array
        ``dst_H_src`` with ``H[2, 2] = 1``; NaN when it failed.
    rmse_px : float
        RMS reprojection error of the inliers in the image (pixels); NaN when it failed.
    inliers : (N,) bool array
        Which correspondences RANSAC kept.
    """

    success: bool
    reason: str = ""
    H: np.ndarray = field(default_factory=lambda: np.full((3, 3), np.nan))
    rmse_px: float = float("nan")
    inliers: np.ndarray = field(default_factory=lambda: np.zeros(0, bool))

    def __bool__(self) -> bool:
        return self.success

    @property
    def n_inliers(self) -> int:
        return int(self.inliers.sum())


def apply_homography(H: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Map points (N, 2) through a homography (3, 3): ``dst ~ H @ [x, y, 1]``; (N, 2)."""
    points = np.asarray(points, float)
    if points.ndim != 2 or points.shape[1] != 2:
        raise ValueError(f'Parameter "points" must have shape (N, 2), got {points.shape}')
    ph = np.hstack([points, np.ones((len(points), 1))]) @ np.asarray(H, float).T
    return ph[:, :2] / ph[:, 2:]


def fit_homography(
    image_px: np.ndarray, wall_uv: np.ndarray, *, ransac_px: float = 2.0, max_rmse_px: float = np.inf
) -> HomographyFit:
    """Fit ``wall_H_image`` from pixel (N, 2) / wall-plane (N, 2) m correspondences.

    The fit is done wall -> image so the RANSAC threshold and the reported error are in pixels;
    4 points give an exact fit, more use RANSAC. It fails (falsy result with a reason) for fewer
    than 4 points, (near-)collinear points, no solution, or an RMS error above ``max_rmse_px``.
    """
    image_px, wall_uv = np.asarray(image_px, float), np.asarray(wall_uv, float)
    if image_px.shape != wall_uv.shape or image_px.ndim != 2 or image_px.shape[1] != 2:
        raise ValueError(f"image_px {image_px.shape} and wall_uv {wall_uv.shape} must both be (N, 2)")
    n = len(image_px)
    if n < 4:
        return HomographyFit(False, f"{n} reference point(s), a homography needs at least 4")
    if _degenerate(wall_uv) or _degenerate(image_px):
        return HomographyFit(False, "reference points are (nearly) collinear; spread them over the wall")
    method = cv2.RANSAC if n > 4 else 0
    cv2.setRNGSeed(0)  # RANSAC draws: the same references give the same homography
    image_H_wall, mask = cv2.findHomography(wall_uv, image_px, method, ransacReprojThreshold=ransac_px)
    if image_H_wall is None or not np.all(np.isfinite(image_H_wall)):
        return HomographyFit(False, "no homography fits these points")
    inliers = mask.ravel().astype(bool) if mask is not None else np.ones(n, bool)
    rmse = _rmse(image_H_wall, wall_uv[inliers], image_px[inliers])
    if inliers.sum() < 4 or not rmse <= max_rmse_px:
        return HomographyFit(False, f"reprojection error {rmse:.2f} px exceeds {max_rmse_px} px", inliers=inliers)
    H = np.linalg.inv(image_H_wall)
    return HomographyFit(True, "", H / H[2, 2], rmse, inliers)


def _rmse(image_H_wall: np.ndarray, wall_uv: np.ndarray, image_px: np.ndarray) -> float:
    err = apply_homography(image_H_wall, wall_uv) - image_px
    return float(np.sqrt(np.mean(np.sum(err**2, axis=1))))


def _degenerate(points: np.ndarray) -> bool:
    centred = points - points.mean(axis=0)
    s = np.linalg.svd(centred, compute_uv=False)
    return bool(s[1] <= 1e-3 * max(s[0], 1e-12))
