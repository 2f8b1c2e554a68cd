"""How fast each limb's image moves on the wall, frame to frame, by optical flow.

Pose points jitter by 1-2 px per frame, more than a hand moves in the first and last frames of a
move, and far more than a foot resting on a hold. The image itself is steadier: a patch of the
frame around the limb point (``radius_m`` on the wall, a 7 x 7 grid) is tracked from each frame to
the next by OpenCV's pyramidal Lucas-Kanade with a forward-backward check, and the tracked points
are mapped onto the wall with each frame's homography, so a panning camera's own motion drops
out. The patch's speed is the median of its points' (the limb fills the middle of the patch).
"""

from __future__ import annotations

from collections.abc import Iterable

import cv2
import numpy as np

from pipeline.wall import apply_homography

__all__ = ["MAX_SIDE_PX", "limb_flow_speeds", "tracking_scale"]

#: Tracked points per patch side, and the forward-backward error (px) beyond which a point is lost.
GRID, MAX_FB_PX = 7, 0.5
#: A patch with fewer than this fraction of its points tracked gives no speed.
MIN_ALIVE = 0.25
#: Frames are resized to at most this many pixels on their longer side.
MAX_SIDE_PX = 960
#: Pyramid levels of the Lucas-Kanade tracker, and the largest window it is given (px).
LEVELS, MAX_WINDOW = 3, 31


def tracking_scale(size: tuple[int, int]) -> float:
    """Resize factor for frames of ``size`` (width, height): the longer side at most :data:`MAX_SIDE_PX`."""
    return min(1.0, MAX_SIDE_PX / max(size))


def _patch(centre_px: np.ndarray, wall_H_image: np.ndarray, radius_m: float) -> tuple[np.ndarray, int]:
    """GRID x GRID points (float32, (P, 1, 2)) over the patch of ``radius_m`` on the wall, and the LK window."""
    centre_uv = apply_homography(wall_H_image, centre_px[None])[0]
    edge = apply_homography(np.linalg.inv(wall_H_image), np.array([[centre_uv[0] + radius_m, centre_uv[1]]]))[0]
    radius_px = float(np.clip(np.linalg.norm(edge - centre_px), 3.0, 40.0))
    offsets = np.linspace(-radius_px, radius_px, GRID)
    grid = np.stack(np.meshgrid(offsets, offsets), axis=-1).reshape(-1, 2)
    window = int(np.clip(2 * round(0.75 * radius_px) + 1, 9, MAX_WINDOW))
    return (centre_px + grid).astype(np.float32)[:, None], window


def _step_speeds(prev: np.ndarray, cur: np.ndarray, centres_px: np.ndarray, H_prev: np.ndarray, H_cur: np.ndarray,
                 radius_m: float, dt: float) -> np.ndarray:  # fmt: skip
    """Speed (L,) m/s of the patches around ``centres_px`` (L, 2) from gray frame ``prev`` to ``cur``
    (NaN where lost or unknown): every limb's points in one forward and one backward LK call."""
    out = np.full(len(centres_px), np.nan)
    if not (np.isfinite(H_prev).all() and np.isfinite(H_cur).all() and dt > 0):
        return out
    limbs = [j for j in range(len(centres_px)) if np.isfinite(centres_px[j]).all()]
    if not limbs:
        return out
    patches = [_patch(centres_px[j], H_prev, radius_m) for j in limbs]
    pts = np.concatenate([p for p, _ in patches])
    window = max(w for _, w in patches)
    lk = {"winSize": (window, window), "maxLevel": LEVELS}
    nxt, ok, _ = cv2.calcOpticalFlowPyrLK(prev, cur, pts, None, **lk)
    back, ok_back, _ = cv2.calcOpticalFlowPyrLK(cur, prev, nxt, None, **lk)
    alive = (ok[:, 0] == 1) & (ok_back[:, 0] == 1) & (np.linalg.norm(back - pts, axis=2)[:, 0] < MAX_FB_PX)
    moved = np.linalg.norm(apply_homography(H_cur, nxt[:, 0]) - apply_homography(H_prev, pts[:, 0]), axis=1)
    for i, j in enumerate(limbs):
        part = slice(i * GRID * GRID, (i + 1) * GRID * GRID)
        if alive[part].mean() >= MIN_ALIVE:
            out[j] = float(np.median(moved[part][alive[part]])) / dt
    return out


def limb_flow_speeds(frames: Iterable[tuple[int, float, np.ndarray]], t: np.ndarray, wall_H_image: np.ndarray,
                     limbs_px: np.ndarray, size: tuple[int, int], *, radius_m: float = 0.05) -> np.ndarray:  # fmt: skip
    """Speed (N, 4) m/s of each limb's image patch in each frame (the mean of the steps into and out
    of it; NaN unknown), from one pass over ``frames`` (``iter_frames``: every frame, in order).

    ``wall_H_image`` (N, 3, 3) per frame (NaN: unmapped), ``limbs_px`` (N, 4, ≥2) the limb points,
    ``size`` (width, height) px of the frames.
    """
    n = len(t)
    scale = tracking_scale(size)
    H = wall_H_image @ np.diag([1.0 / scale, 1.0 / scale, 1.0])  # wall from resized-frame pixels
    centres = np.asarray(limbs_px, float)[:, :, :2] * scale
    step = np.full((n, 4), np.nan)  # step[k]: from frame k-1 to k
    prev = None
    for k, _, image in frames:
        if k >= n:
            break
        gray = cv2.cvtColor(image, cv2.COLOR_BGR2GRAY)
        if scale != 1.0:
            gray = cv2.resize(gray, None, fx=scale, fy=scale, interpolation=cv2.INTER_AREA)
        if prev is not None and prev[0] == k - 1:
            step[k] = _step_speeds(prev[1], gray, centres[k - 1], H[k - 1], H[k], radius_m, t[k] - t[k - 1])
        prev = (k, gray)
    into, out = step, np.concatenate([step[1:], np.full((1, 4), np.nan)])
    both = np.stack([into, out])
    count = np.isfinite(both).sum(axis=0)
    return np.where(count > 0, np.nansum(both, axis=0) / np.maximum(count, 1), np.nan)
