"""From reference correspondences and tracking to per-frame wall homographies (pure arrays)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from pipeline.wall._chain import Track, anchor_chain
from pipeline.wall._homography import HomographyFit, apply_homography, fit_homography
from pipeline.wall._pose_graph import GraphOptions, smooth_homographies
from pipeline.wall._references import Correspondences

__all__ = [
    "FrameMapping",
    "fit_anchors",
    "fronto_parallel_homography",
    "solve_constant",
    "solve_moving",
    "solve_static",
]


@dataclass(frozen=True)
class FrameMapping:
    """Per-frame mapping of N frames (the arrays of ``mapping.npz``; see ``_stage``)."""

    wall_H_image: np.ndarray  # noqa: N815
    mapped: np.ndarray
    reprojection_error_px: np.ndarray
    inliers: np.ndarray
    anchor_frame: np.ndarray
    tracking_rmse_px: np.ndarray
    reason: list[str]
    smoothing: dict = field(default_factory=dict)  # moving camera: how the frames were tied together


def fit_anchors(refs: Correspondences, *, ransac_px: float, max_rmse_px: float) -> dict[int, HomographyFit]:
    """One reference fit per frame that has references (successful or not, with its reason)."""
    return {t: fit_homography(px, uv, ransac_px=ransac_px, max_rmse_px=max_rmse_px) for t, (px, uv) in refs.items()}


def solve_static(n: int, refs: Correspondences, *, ransac_px: float, max_rmse_px: float) -> FrameMapping:
    """Static camera: one homography from the references of all frames.

    Each reference (a point, a marker corner) seen in several frames counts once, at the mean of its
    pixel positions near their median: noise averages out over frames and no reference outweighs the others.
    """
    pooled_px, pooled_uv = _median_per_reference(refs)
    fit = fit_homography(pooled_px, pooled_uv, ransac_px=ransac_px, max_rmse_px=max_rmse_px)
    first = min(refs) if refs else -1
    return solve_constant(n, fit, first, reason=fit.reason)


def _median_per_reference(refs: Correspondences) -> tuple[np.ndarray, np.ndarray]:
    if not refs:
        return np.zeros((0, 2)), np.zeros((0, 2))
    px = np.vstack([p for p, _ in refs.values()])
    uv = np.vstack([u for _, u in refs.values()])
    unique, index = np.unique(uv, axis=0, return_inverse=True)
    median = np.array([_robust_mean(px[index.ravel() == k]) for k in range(len(unique))])
    return median, unique


def _robust_mean(px: np.ndarray, within_px: float = 1.0) -> np.ndarray:
    """Mean of the pixel positions (k, 2) within ``within_px`` of their median (stray detections dropped)."""
    median = np.median(px, axis=0)
    near = np.linalg.norm(px - median, axis=1) <= within_px
    return px[near].mean(axis=0)


def fronto_parallel_homography(width: int, height: int, metres_per_px: float) -> np.ndarray:
    """wall_H_image of the image plane itself: origin at the image's bottom centre, v up, scaled."""
    s = metres_per_px
    return np.array([[s, 0.0, -s * width / 2.0], [0.0, -s, s * height], [0.0, 0.0, 1.0]])


def solve_moving(
    track: Track,
    anchors: dict[int, HomographyFit],
    refs: Correspondences | None = None,
    *,
    size: tuple[int, int] | None = None,
    smoothing: Literal["pose_graph", "none"] = "pose_graph",
    options: GraphOptions | None = None,
) -> FrameMapping:
    """Moving camera: chain through keyframes to the nearest good reference frame, then (``smoothing:
    pose_graph``, with ``refs`` and the frame ``size``) solve all frames jointly (``_pose_graph``).

    The chain's mapping is the pose graph's start and what is kept, whole, when the graph cannot be
    solved (``smoothing`` of the result says why): then, or with ``smoothing: none``, the result is
    the chain's exactly. ``anchor_frame`` stays the chain's anchor and ``reprojection_error_px`` is
    the RMS of that anchor's reference inliers under the final mapping (its own fit's for the chain).
    """
    good = {t: f.H for t, f in anchors.items() if f}
    wall_H, used = anchor_chain(track, good)
    mapped = used >= 0
    info: dict = {"method": "nearest_anchor"}
    smoothed_refs = None  # the references to re-measure the anchors' error with, once the graph moved them
    if smoothing == "pose_graph" and refs and size is not None and mapped.any():
        smoothed = smooth_homographies(track, refs, anchors, wall_H, mapped, size, options)
        if smoothed.success:
            wall_H, info, smoothed_refs = smoothed.wall_H_image, smoothed.info, refs
        else:
            info["pose_graph_failed"] = smoothed.info["reason"]
    err = np.array([_anchor_rmse(wall_H, a, smoothed_refs, anchors) if a >= 0 else np.nan for a in used])
    inliers = np.array([anchors[t].n_inliers if t in good else track.inliers[t] for t in range(len(used))])
    reason = [_moving_reason(track, t, mapped[t], good) for t in range(len(used))]
    return FrameMapping(wall_H, mapped, err, inliers.astype(int), used, track.rmse_px.copy(), reason, info)


def _anchor_rmse(wall_H: np.ndarray, a: int, refs: Correspondences | None, anchors: dict[int, HomographyFit]) -> float:
    """RMS (px) of anchor a's reference inliers under ``wall_H[a]`` (the fit's own without ``refs``)."""
    fit = anchors[a]
    if not refs or a not in refs or len(fit.inliers) != len(refs[a][0]):
        return fit.rmse_px
    px, uv = refs[a][0][fit.inliers], refs[a][1][fit.inliers]
    try:
        err = apply_homography(np.linalg.inv(wall_H[a]), uv) - px
    except np.linalg.LinAlgError:
        return float("nan")
    return float(np.sqrt(np.mean(np.sum(err**2, axis=1))))


def _moving_reason(track: Track, t: int, mapped: bool, good: dict[int, np.ndarray]) -> str:
    if mapped:
        return ""
    if track.segment[t] < 0:
        return "tracking lost and no references in this frame"
    return f"no usable reference frame in tracking segment {track.segment[t]} (frames tracked together)"


def solve_constant(n: int, fit: HomographyFit, anchor: int, *, reason: str) -> FrameMapping:
    """The same homography for all n frames (static camera), from ``fit`` made at frame ``anchor``."""
    ok = bool(fit)
    H = np.broadcast_to(fit.H, (n, 3, 3)).copy()
    return FrameMapping(
        H, np.full(n, ok), np.full(n, fit.rmse_px), np.full(n, fit.n_inliers), np.full(n, anchor if ok else -1),
        np.zeros(n), [reason] * n,
    )  # fmt: skip
