"""Per-frame evidence of each limb's state: how fast it moves on the wall, seen three ways.

- ``point_speed``: the contact point (``pose2d.contact_points``, mapped onto the wall);
- ``joint_speed``: the limb's last joint (ankle, wrist: ``pose2d.joint_points``), which BlazePose
  places more steadily than fingers, heel and toe;
- ``flow_speed``: the limb's image patch, tracked frame to frame by optical flow (``_flow``), which
  sees the first and last centimetres of a move that pose jitter hides;
- ``shift_speed``: how far the joint's median position over the next ``SHIFT_FRAMES`` frames lies
  from its median over the last ``SHIFT_FRAMES`` (divided by that time): near zero for a limb
  that stays on its hold however its points jitter, the move's length for one that goes
  somewhere, so a pose glitch does not look like a move.

Each is ``log10(speed + SPEED_FLOOR_MPS)``; its weight is the pose model's visibility of the limb
(the patch is placed by the pose point too), 0 where the feature is unknown.
"""

from __future__ import annotations

import warnings

import numpy as np

__all__ = ["FEATURES", "SHIFT_FRAMES", "SPEED_FLOOR_MPS", "limb_features", "median3", "point_speeds", "shift_speeds"]

FEATURES = ("point_speed", "joint_speed", "flow_speed", "shift_speed")
#: Frames on each side of the windows whose medians ``shift_speed`` compares (0.17 s at 30 fps).
SHIFT_FRAMES = 5
#: Added to every speed before the log: below it, speeds are noise (a few mm per frame).
SPEED_FLOOR_MPS = 0.02


def median3(points: np.ndarray) -> np.ndarray:
    """3-frame moving median of ``points`` (N, ...) over the first axis, the ends repeated; NaN
    entries are left out, and a window of NaN only stays NaN."""
    padded = np.concatenate([points[:1], points, points[-1:]])
    with warnings.catch_warnings():  # all-NaN windows stay NaN
        warnings.simplefilter("ignore", RuntimeWarning)
        return np.nanmedian(np.stack([padded[:-2], padded[1:-1], padded[2:]]), axis=0)


def point_speeds(t: np.ndarray, xyz: np.ndarray, valid: np.ndarray) -> np.ndarray:
    """Speed (N, L) m/s of points ``xyz`` (N, L, 3): a 3-frame median of the ``valid`` (N, L) points,
    then the central difference over ±2 frames (one-sided at the ends); NaN where unknown."""
    n = len(t)
    if n < 2:
        return np.full(xyz.shape[:2], np.nan)
    med = median3(np.where(valid[..., None], xyz, np.nan))
    lo, hi = np.clip(np.arange(n) - 2, 0, n - 1), np.clip(np.arange(n) + 2, 0, n - 1)
    span = (t[hi] - t[lo])[:, None]
    return np.linalg.norm(med[hi] - med[lo], axis=2) / np.where(span > 0, span, np.nan)


def shift_speeds(t: np.ndarray, xyz: np.ndarray, valid: np.ndarray, frames: int = SHIFT_FRAMES) -> np.ndarray:
    """(N, L) m/s: distance between the median of the ``valid`` points (N, L, 3) over the ``frames``
    frames after each frame and over the ``frames`` before it, over the time between the windows'
    middles; NaN where a window has fewer than 2 valid points (so at the clip's first and last frame)."""
    n = len(t)
    if n < 3:
        return np.full(xyz.shape[:2], np.nan)
    pad = np.full((frames, *xyz.shape[1:]), np.nan)
    p = np.concatenate([pad, np.where(valid[..., None], xyz, np.nan), pad])
    tp = np.concatenate([np.full(frames, np.nan), np.asarray(t, float), np.full(frames, np.nan)])
    win = np.lib.stride_tricks.sliding_window_view(p, frames, axis=0)  # (N + frames + 1, L, 3, frames)
    twin = np.lib.stride_tricks.sliding_window_view(tp, frames)
    before, after = win[:n], win[frames + 1 : frames + 1 + n]
    with warnings.catch_warnings():  # windows with too few points stay NaN
        warnings.simplefilter("ignore", RuntimeWarning)
        shift = np.linalg.norm(np.nanmedian(after, axis=-1) - np.nanmedian(before, axis=-1), axis=-1)
        span = np.nanmean(twin[frames + 1 : frames + 1 + n], axis=-1) - np.nanmean(twin[:n], axis=-1)
    count = lambda w: np.isfinite(w).all(axis=2).sum(axis=-1)  # noqa: E731
    enough = (count(before) >= 2) & (count(after) >= 2)
    return np.where(enough, shift / np.where(span > 0, span, np.nan)[:, None], np.nan)


def limb_features(
    t: np.ndarray, point_xyz: np.ndarray, joint_xyz: np.ndarray, confidence: np.ndarray, *,
    flow_speed: np.ndarray | None = None, min_confidence: float = 0.2,
) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """Features (N, 4, F) and weights (N, 4, F) in the order of :data:`FEATURES`.

    ``point_xyz``, ``joint_xyz`` (N, 4, 3) m on the wall (NaN unmapped), ``confidence`` (N, 4) the
    limbs' visibility, ``flow_speed`` (N, 4) m/s (NaN unknown; None: no video, the feature unknown).
    Points below ``min_confidence`` are unknown.
    """
    n = len(t)
    if point_xyz.shape != (n, 4, 3) or joint_xyz.shape != (n, 4, 3) or confidence.shape != (n, 4):
        raise ValueError(f"expected (N, 4, 3) points and (N, 4) confidence for N={n}, got "
                         f"{point_xyz.shape}, {joint_xyz.shape}, {confidence.shape}")  # fmt: skip
    seen = np.nan_to_num(confidence) >= min_confidence
    speeds = [point_speeds(t, point_xyz, seen & np.isfinite(point_xyz).all(2)),
              point_speeds(t, joint_xyz, seen & np.isfinite(joint_xyz).all(2)),
              np.full((n, 4), np.nan) if flow_speed is None else np.asarray(flow_speed, float),
              shift_speeds(t, joint_xyz, seen & np.isfinite(joint_xyz).all(2))]  # fmt: skip
    features = np.log10(np.stack(speeds, axis=2) + SPEED_FLOOR_MPS)
    weight = np.where(seen, np.clip(np.nan_to_num(confidence), 0.0, 1.0), 0.0)
    weights = np.where(np.isfinite(features), weight[..., None], 0.0)
    return features, weights
