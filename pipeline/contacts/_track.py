"""Release and landing times from the limb's image, tracked by optical flow from where it rests.

Pose points are 1-2 px noisy per frame (about 1-2 cm on a 640 x 360 clip) and a hand or foot moves
less than that in the first and last two frames of a move, so the paths alone cannot see a move
start or end. The image can: a patch of the frame around the resting limb, tracked by pyramidal
Lucas-Kanade (OpenCV) frame after frame, moves with the limb to a few hundredths of a pixel, and
the wall's own motion (a panning camera) is removed by mapping the tracked points onto the wall
with each frame's homography. Tracking starts in a frame where the limb surely rests (``rest_s``
before the release the fits found, or after their landing) and runs forwards to the release or
backwards to the landing; the limb has left (or not yet reached) its hold once the patch has
moved ``threshold_m`` on the wall (the ``percentile`` of its tracked points: the part of the patch
on the limb, not on the hold or wall around it).

A limb needs time to cover those first ``threshold_m``; the time is taken from the minimum-jerk
profile of human reaching (Flash & Hogan 1985, ``_timing``): a move of length ``L`` and duration
``D`` covers ``d`` in ``D τ`` with ``10 τ³ − 15 τ⁴ + 6 τ⁵ = d / L`` (about ``(d / 10 L)^(1/3)``).
With both ends of a move tracked, crossing ``threshold_m`` at ``c_r`` and ``c_l``, the move lasts
``D = (c_l − c_r) / (1 − 2 τ)``; with one, ``D`` is the fits'.
A limb with flatter ends (the synthetic clips' ``smoothstep(smoothstep(u))``, about ``27 u⁴``)
takes longer, so its release comes about a frame late and its landing a frame early.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from itertools import pairwise
from typing import Literal

import cv2
import numpy as np
from scipy.optimize import brentq

from pipeline.contacts._stillness import Interval
from pipeline.contacts._timing import min_jerk
from pipeline.wall import apply_homography

__all__ = ["MAX_SIDE_PX", "TrackRequest", "first_crossing", "gray_windows", "onset_fraction", "patch_displacements",
           "track_requests", "tracking_scale"]  # fmt: skip

#: Tracked points per patch side, and the forward-backward error (px) beyond which a point is lost.
GRID, MAX_FB_PX = 7, 0.5
#: A patch with fewer than this fraction of its points left has lost the limb: the limb moved fast.
MIN_ALIVE = 0.25
#: How far past the fits' time a track runs (s).
SEARCH_S = 0.3
#: Tracking frames are resized to at most this many pixels on their longer side.
MAX_SIDE_PX = 960


@dataclass(frozen=True)
class TrackRequest:
    """Track limb ``limb``'s patch around ``centre_px`` from frame ``k0`` towards ``k_end`` (either way)."""

    limb: int
    move: tuple[int, int]  # indices of the contacts before and after the move, in the interval list
    end: Literal["release", "landing"]  # forwards from the first contact, or backwards from the second
    k0: int
    k_end: int
    centre_px: np.ndarray


def onset_fraction(distance_m: float, length_m: float) -> float:
    """Fraction τ of a minimum-jerk move of ``length_m`` it takes to cover its first ``distance_m``."""
    progress = min(distance_m / length_m, 0.5)
    return float(brentq(lambda tau: min_jerk(np.array([tau]))[0] - progress, 0.0, 0.5))


def _patch(centre_px: np.ndarray, wall_H_image: np.ndarray, radius_m: float) -> tuple[np.ndarray, int]:
    """GRID x GRID points (float32, (P, 1, 2)) over the patch of ``radius_m`` on the wall, and the LK window."""
    centre_uv = apply_homography(wall_H_image, centre_px[None])[0]
    edge = apply_homography(np.linalg.inv(wall_H_image), np.array([[centre_uv[0] + radius_m, centre_uv[1]]]))[0]
    radius_px = float(np.clip(np.linalg.norm(edge - centre_px), 3.0, 40.0))
    offsets = np.linspace(-radius_px, radius_px, GRID)
    grid = np.stack(np.meshgrid(offsets, offsets), axis=-1).reshape(-1, 2)
    window = int(np.clip(2 * round(0.75 * radius_px) + 1, 9, 31))
    return (centre_px + grid).astype(np.float32)[:, None], window


def patch_displacements(frames: dict[int, np.ndarray], wall_H_image: np.ndarray, request: TrackRequest, *,
                        radius_m: float, percentile: float) -> list[tuple[int, float]]:  # fmt: skip
    """``(frame, displacement m)`` along the track of ``request``: the ``percentile`` of the tracked
    points' distances on the wall from where they were in frame ``k0``; ``inf`` once the patch is lost
    (the limb moved too fast), which ends the track. ``frames``: gray images by frame index."""
    if request.k0 not in frames or not np.isfinite(wall_H_image[request.k0]).all():
        return []
    pts, window = _patch(request.centre_px, wall_H_image[request.k0], radius_m)
    start_uv, alive = apply_homography(wall_H_image[request.k0], pts[:, 0]), np.ones(len(pts), bool)
    step, out, k = (1 if request.k_end > request.k0 else -1), [], request.k0
    lk = {"winSize": (window, window), "maxLevel": 3}
    while k != request.k_end and k + step in frames and np.isfinite(wall_H_image[k + step]).all():
        nxt, ok, _ = cv2.calcOpticalFlowPyrLK(frames[k], frames[k + step], pts, None, **lk)
        back, ok_back, _ = cv2.calcOpticalFlowPyrLK(frames[k + step], frames[k], nxt, None, **lk)
        alive &= (ok[:, 0] == 1) & (ok_back[:, 0] == 1) & (np.linalg.norm(back - pts, axis=2)[:, 0] < MAX_FB_PX)
        k, pts = k + step, nxt
        if alive.mean() < MIN_ALIVE:
            out.append((k, float("inf")))
            break
        moved = np.linalg.norm(apply_homography(wall_H_image[k], pts[:, 0]) - start_uv, axis=1)[alive]
        out.append((k, float(np.percentile(moved, percentile))))
    return out


def first_crossing(t: np.ndarray, track: list[tuple[int, float]], k0: int, threshold_m: float, *,
                   departure: float = 3.0) -> float | None:  # fmt: skip
    """Time (s) the limb left: when the displacement last rose through ``threshold_m`` before it went
    on past ``departure`` x ``threshold_m`` (or the patch was lost), linear between frames; None if
    it never went that far. A grip adjusted or a foot settling on its hold moves the patch by a
    centimetre or so and stops; only a departure that goes on ends the contact."""
    ks = [k0] + [k for k, _ in track]
    d = np.array([0.0] + [v for _, v in track])
    gone = np.flatnonzero(d > departure * threshold_m)
    if not len(gone):
        return None
    below = np.flatnonzero(d[: gone[0]] <= threshold_m)
    i = int(below[-1])  # d[0] = 0: there is one
    if not np.isfinite(d[i + 1]):
        return float(t[ks[i + 1]])
    return float(t[ks[i]] + (threshold_m - d[i]) / (d[i + 1] - d[i]) * (t[ks[i + 1]] - t[ks[i]]))


def track_requests(t: np.ndarray, intervals: list[Interval], limb_px: np.ndarray, *, rest_s: float,
                   min_move_m: float) -> list[TrackRequest]:  # fmt: skip
    """One request per release and per landing of every move of ``min_move_m`` or more between two
    contacts of a limb; ``limb_px`` (N, 4, ≥2) the limb points, whose median over 4 resting frames
    centres the patch."""
    order = sorted(range(len(intervals)), key=lambda i: (intervals[i].limb, intervals[i].first))
    n, out = len(t), []
    for i, j in pairwise(order):
        a, b = intervals[i], intervals[j]
        if a.limb != b.limb or np.linalg.norm(b.position - a.position) < min_move_m:
            continue
        k0 = max(a.first, int(np.searchsorted(t, a.t_end - rest_s)))
        centre = np.nanmedian(limb_px[max(a.first, k0 - 3) : k0 + 1, a.limb, :2], axis=0)
        out.append(TrackRequest(a.limb, (i, j), "release", k0, min(n - 1, int(np.searchsorted(t, a.t_end + SEARCH_S))),
                                centre))  # fmt: skip
        k0 = min(b.last, int(np.searchsorted(t, b.t_start + rest_s)))
        centre = np.nanmedian(limb_px[k0 : min(b.last, k0 + 3) + 1, b.limb, :2], axis=0)
        out.append(TrackRequest(b.limb, (i, j), "landing", k0, max(0, int(np.searchsorted(t, b.t_start - SEARCH_S))),
                                centre))  # fmt: skip
    return [r for r in out if np.isfinite(r.centre_px).all() and r.k_end != r.k0]


def gray_windows(frames: Iterable[tuple[int, float, np.ndarray]], requests: list[TrackRequest], *, scale: float = 1.0
                 ) -> Iterator[tuple[TrackRequest, dict[int, np.ndarray]]]:  # fmt: skip
    """Each request with the gray frames it needs (resized by ``scale``), from one pass over ``frames``
    (``iter_frames``), converting only the frames some request needs and keeping only a sliding
    window of them in memory."""
    spans = sorted((((min(r.k0, r.k_end), max(r.k0, r.k_end)), r) for r in requests), key=lambda s: s[0][1])
    if not spans:
        return
    needed = {f for (lo, hi), _ in spans for f in range(lo, hi + 1)}
    keep, pending, queue = max(b - a for (a, b), _ in spans) + 1, deque(spans), {}
    for k, _, image in frames:
        if k in needed:
            gray = cv2.cvtColor(image, cv2.COLOR_BGR2GRAY)
            small = scale != 1.0
            queue[k] = cv2.resize(gray, None, fx=scale, fy=scale, interpolation=cv2.INTER_AREA) if small else gray
        for old in [f for f in queue if f <= k - keep]:
            del queue[old]
        while pending and pending[0][0][1] <= k:
            (lo, hi), request = pending.popleft()
            yield request, {f: queue[f] for f in range(lo, hi + 1) if f in queue}
        if not pending:
            return


def tracking_scale(size: tuple[int, int]) -> float:
    """Resize factor for tracking frames of ``size`` (width, height): the longer side at most
    :data:`MAX_SIDE_PX` (optical flow on a 1080p frame costs 4x, for sub-millimetre precision not needed)."""
    return min(1.0, MAX_SIDE_PX / max(size))
