"""Per-limb contact intervals from a limb point's path on the wall: still, with hysteresis."""

from __future__ import annotations

from dataclasses import dataclass
from itertools import pairwise

import numpy as np
from scipy.ndimage import median_filter

__all__ = ["Interval", "frame_step", "limb_intervals", "smooth_path", "still_position", "sure_position"]


@dataclass(frozen=True)
class Interval:
    """One contact of one limb: frames ``first..last`` inclusive, times in s, mean position (3,) m."""

    limb: int
    first: int
    last: int
    t_start: float
    t_end: float
    position: np.ndarray


def frame_step(t: np.ndarray) -> float:
    """The clip's typical frame interval (s): the median step of ``t`` (1 for fewer than 2 frames)."""
    return float(np.median(np.diff(t))) if len(t) > 1 else 1.0


def smooth_path(t: np.ndarray, xyz: np.ndarray, valid: np.ndarray, window_s: float, max_gap_s: float) -> np.ndarray:
    """Fill gaps up to ``max_gap_s`` by linear interpolation, then a moving median; (N, 3), NaN elsewhere."""
    out = np.full_like(xyz, np.nan)
    if valid.sum() < 2:
        return out
    idx = np.flatnonzero(valid)
    for a in range(3):
        out[:, a] = np.interp(t, t[idx], xyz[idx, a])
    gap_ok = _bridgeable(t, valid, max_gap_s)
    out[~gap_ok] = np.nan
    dt = frame_step(t)
    size = max(1, round(window_s / dt) | 1)
    if size > 1:
        filled = np.where(np.isnan(out), 0.0, out)
        out = np.where(np.isnan(out), np.nan, median_filter(filled, size=(size, 1), mode="nearest"))
    return out


def _bridgeable(t: np.ndarray, valid: np.ndarray, max_gap_s: float) -> np.ndarray:
    ok = valid.copy()
    idx = np.flatnonzero(valid)
    for a, b in pairwise(idx):
        if b - a > 1 and t[b] - t[a] <= max_gap_s:
            ok[a:b] = True
    return ok


def limb_intervals(
    limb: int, t: np.ndarray, path: np.ndarray, *, speed_on: float, speed_off: float, radius: float, min_dwell: float,
    min_edge_dwell: float | None = None,
) -> list[Interval]:  # fmt: skip
    """Contact intervals of one limb from its smoothed wall path (N, 3) (NaN = unknown).

    Still phases shorter than ``min_dwell`` s are not contacts, except that one cut by the clip's
    first or last frame (it began before the clip or lasts beyond it, so its dwell is unknown)
    needs only ``min_edge_dwell`` (default ``min_dwell``).
    """
    edge_dwell = min_dwell if min_edge_dwell is None else min_edge_dwell
    speed = _speed(t, path)
    intervals, k, floor, n = [], 0, 0, len(t)
    while k < n:
        if not (speed[k] < speed_on):
            k += 1
            continue
        last = _extend(t, path, speed, k, speed_off, radius)
        interval = _refine(limb, t, path, k, last, radius, floor, still=speed < speed_on)
        cut = interval.first == 0 or interval.last == n - 1
        dwell = edge_dwell if cut else min_dwell
        if interval.t_end - interval.t_start >= dwell and _holds_still(path, interval, speed_on / 2):
            intervals.append(interval)
            floor = interval.last + 1
        k = max(last, interval.last) + 1
    return intervals


def _holds_still(path: np.ndarray, iv: Interval, max_drift_mps: float) -> bool:
    """A contact does not creep: a point sliding slowly but steadily (net drift faster than
    ``max_drift_mps`` over the interval) is moving, however still it looks frame to frame."""
    drift = float(np.linalg.norm(path[iv.last] - path[iv.first]))
    return drift <= max_drift_mps * max(iv.t_end - iv.t_start, 1e-9)


def _speed(t: np.ndarray, path: np.ndarray) -> np.ndarray:
    v = np.gradient(path, t, axis=0) if len(t) > 1 else np.zeros_like(path)
    return np.linalg.norm(v, axis=1)  # NaN where the path is unknown


def _extend(t, path, speed, start, speed_off, radius) -> int:
    anchor, last = path[start], start
    for j in range(start + 1, len(t)):
        if not (speed[j] <= speed_off) or np.linalg.norm(path[j] - anchor) > radius:
            break
        last = j
        anchor = np.nanmean(path[start : j + 1], axis=0)
    return last


def _refine(limb, t, path, first, last, radius, floor, still) -> Interval:
    # The still phase's mean marks the hold; walk out from it while the point stays within the
    # phase's own jitter (3 RMS), so start and end are not delayed by the speed thresholds.
    # The contact's position is the median of its still frames (``still``: slower than speed_on),
    # robust to pose glitches and not pulled towards the moves at its ends.
    core = path[first : last + 1]
    centre = np.nanmean(core, axis=0)
    jitter = float(np.sqrt(np.nanmean(np.sum((core - centre) ** 2, axis=1))))
    near = np.linalg.norm(path - centre, axis=1) <= float(np.clip(3.0 * jitter, 0.008, radius / 2))
    while first > floor and near[first - 1]:
        first -= 1
    while last + 1 < len(t) and near[last + 1]:
        last += 1
    return Interval(limb, first, last, float(t[first]), float(t[last]), still_position(path[first : last + 1],
                                                                                        still[first : last + 1]))


def still_position(path: np.ndarray, still: np.ndarray) -> np.ndarray:
    """Position (3,) of a contact: the per-axis median of its ``path`` (K, 3) over the ``still`` (K,)
    frames (all frames when fewer than 3 are still); NaN rows are ignored."""
    rows = path[still] if np.count_nonzero(still & np.isfinite(path).all(axis=1)) >= 3 else path
    return np.nanmedian(rows, axis=0)


def sure_position(points: np.ndarray, confidence: np.ndarray, min_visibility: float) -> np.ndarray | None:
    """Position (3,) of a contact from its raw points (K, 3) in the frames where the pose model saw
    the limb: the per-axis median over the frames whose ``confidence`` (K,, BlazePose's visibility)
    is at least ``min_visibility``; None with fewer than 3 such frames. An occluded limb's point
    wanders while its visibility drops (the MoonBoard's right hand behind the hip: within 3 cm of
    its hold at 0.6-0.7, 10-18 cm above it at 0.15-0.4)."""
    seen = np.isfinite(points).all(axis=1) & (confidence >= min_visibility)
    return np.median(points[seen], axis=0) if np.count_nonzero(seen) >= 3 else None
