"""Whether the hold nearest each limb is covered in the image: evidence that is not the pose point.

A limb on a hold covers it and stays: the hold's patch of the frame, rectified onto the wall plane
with the frame's homography (a panning camera drops out), then differs from the hold's own
appearance and hardly changes from frame to frame. A limb passing over it, or the pose point of a
moving limb near it, changes the patch from frame to frame; a free hold looks like itself. So the
evidence is *covered and still*:

- cover: the mean CIELAB distance of the patch from the hold's reference appearance (the per-pixel
  median of its patches in the frames in which nothing covers it, ``_hold_image.free_frames``:
  no limb is on it, no bone of the skeleton is near), over the median of the free frames' (the
  clip's noise: compression, exposure);
- change: the mean CIELAB distance of the patch from the previous or the next frame's, whichever
  is smaller, over the median of the free frames';
- the feature is ``log10((cover + 1) / (change + 1))`` with each normalised as above: about 0 for
  a free hold, high for a resting limb, low for a moving one. On the frames with a candidate near
  the limb it tells *on* from *moving* with an AUC of 0.83-0.91 on the six labelled clips (the
  cover alone 0.51-0.80: a limb near a hold covers it whether it rests or not).

The candidates are the holds of a first decoding pass (the speeds without the image evidence);
each limb's feature in a frame is the cover of the candidate nearest its contact point within
:data:`SEARCH_M`, unknown when none is that near, the hold is out of view, or it is never free.
The patches are small (:data:`PATCH_M` at :data:`PATCH_PPM`) and are cut from the frames of the
flow's pass over the video (:meth:`HoldCover.tap`), so no frame is decoded twice.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator

import cv2
import numpy as np

from pipeline.contacts._hold_image import BUSY_MARGIN_S, free_frames
from pipeline.contacts._intervals import Interval

__all__ = ["MIN_FREE_FRAMES", "PATCH_M", "PATCH_PPM", "SEARCH_M", "HoldCover", "busy_frames", "limb_cover"]

#: Side of the square patch around a hold (m): a hold's size (3-25 cm), so that a limb on it
#: covers much of the patch, and a limb beside it little.
PATCH_M = 0.12
#: Resolution of the patches (pixels per metre): 12 x 12 px.
PATCH_PPM = 100.0
#: A limb's point within this distance of a hold candidate (m) reads that hold's cover: the pose
#: point's distance from the hold a limb is on (3-5 cm median on the labels, up to ~10 cm for
#: cypher's feet) and a hold's half-size.
SEARCH_M = 0.15
#: A hold free in fewer frames than this has no reference appearance: its cover is unknown.
MIN_FREE_FRAMES = 3


def busy_frames(intervals: Iterable[Interval], hold_of: Iterable[int], n_frames: int, n_holds: int,
                dt: float) -> np.ndarray:  # fmt: skip
    """(N, H) bool: the frames a limb is on each hold, widened by :data:`BUSY_MARGIN_S` (the limb
    still over it just before it lands and after it leaves)."""
    busy, margin = np.zeros((n_frames, n_holds), bool), round(BUSY_MARGIN_S / dt)
    for iv, h in zip(intervals, hold_of, strict=True):
        busy[max(0, iv.first - margin) : iv.last + margin + 1, h] = True
    return busy


def _patch_to_image(wall_H_image: np.ndarray, uv: np.ndarray) -> np.ndarray:
    """Patch pixels around wall-plane point ``uv`` (2,) -> image pixels of one frame (3, 3)."""
    half, c = PATCH_M / 2, 0.5 / PATCH_PPM
    plane_H_patch = np.array([[1 / PATCH_PPM, 0, uv[0] - half + c], [0, -1 / PATCH_PPM, uv[1] + half - c], [0, 0, 1]])
    return np.linalg.inv(wall_H_image) @ plane_H_patch


class HoldCover:
    """The cover of hold candidates ``holds_uv`` (H, 2) wall-plane m in every frame of a clip.

    ``wall_H_image`` (N, 3, 3) and ``mapped`` (N,) the wall's mapping, ``landmarks_px`` (N, 33, ≥2)
    BlazePose pixels, ``busy`` (N, H) (:func:`busy_frames`), ``size`` (width, height) px. Feed it
    the frames with :meth:`tap`, then read :meth:`cover`.
    """

    def __init__(self, holds_uv: np.ndarray, wall_H_image: np.ndarray, mapped: np.ndarray, landmarks_px: np.ndarray,
                 busy: np.ndarray, size: tuple[int, int]) -> None:  # fmt: skip
        self.holds_uv = np.asarray(holds_uv, float).reshape(-1, 2)
        n, self._side = len(wall_H_image), round(PATCH_M * PATCH_PPM)
        self._free = free_frames(wall_H_image, mapped, landmarks_px, self.holds_uv, busy, size)
        self._M = np.full((n, len(self.holds_uv), 3, 3), np.nan)
        in_view = np.zeros((n, len(self.holds_uv)), bool)
        corners = np.array([[0, 0, 1], [self._side, 0, 1], [0, self._side, 1], [self._side, self._side, 1]], float)
        for k in np.flatnonzero(np.asarray(mapped) & np.isfinite(wall_H_image).all(axis=(1, 2))):
            for h, uv in enumerate(self.holds_uv):
                M = _patch_to_image(wall_H_image[k], uv)
                px = corners @ M.T
                px = px[:, :2] / px[:, 2:3]
                if np.all((px >= 0) & (px <= np.array(size) - 1)):
                    self._M[k, h], in_view[k, h] = M, True
        self._in_view = in_view
        self._patches = np.zeros((n, len(self.holds_uv), self._side, self._side, 3), np.float32)

    def tap(self, frames: Iterable[tuple[int, float, np.ndarray]]) -> Iterator[tuple[int, float, np.ndarray]]:
        """Yield ``frames`` (``iter_frames``) on, cutting each frame's hold patches on the way."""
        for item in frames:
            k, _, image = item
            if 0 <= k < len(self._in_view):
                for h in np.flatnonzero(self._in_view[k]):
                    patch = cv2.warpPerspective(image, self._M[k, h], (self._side, self._side),
                                                flags=cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP)  # fmt: skip
                    self._patches[k, h] = cv2.cvtColor(patch.astype(np.float32) / 255.0, cv2.COLOR_BGR2LAB)
            yield item

    def cover(self) -> np.ndarray:
        """(N, H) each hold's log10 cover over its change (module docstring); NaN unknown."""
        out = np.full(self._in_view.shape, np.nan)
        for h in range(len(self.holds_uv)):
            free = self._free[:, h] & self._in_view[:, h]
            if free.sum() < MIN_FREE_FRAMES:
                continue
            patches, seen = self._patches[:, h], self._in_view[:, h]
            reference = np.median(patches[free], axis=0)
            cover = np.linalg.norm(patches - reference, axis=-1).mean(axis=(1, 2))
            step = np.linalg.norm(np.diff(patches, axis=0), axis=-1).mean(axis=(1, 2))  # frame k-1 to k
            step = np.where(seen[1:] & seen[:-1], step, np.nan)
            change = np.fmin(np.r_[np.nan, step], np.r_[step, np.nan])  # the stiller side of each frame
            free_steps = step[free[1:] & free[:-1]]
            step_noise = np.nanmedian(free_steps) if np.isfinite(free_steps).sum() >= MIN_FREE_FRAMES else np.nan
            ratio = (cover + 1.0) / (np.median(cover[free]) + 1.0) / ((change + 1.0) / (step_noise + 1.0))
            out[seen, h] = np.log10(ratio[seen])
        return out


def limb_cover(points_uv: np.ndarray, holds_uv: np.ndarray, cover: np.ndarray) -> np.ndarray:
    """(N, L) the ``cover`` (N, H) of the hold nearest each limb point ``points_uv`` (N, L, 2) within
    :data:`SEARCH_M` among the holds whose cover is known in that frame; NaN where none."""
    n, limbs = points_uv.shape[:2]
    out = np.full((n, limbs), np.nan)
    if not len(holds_uv):
        return out
    d = np.linalg.norm(points_uv[:, :, None, :] - np.asarray(holds_uv)[None, None], axis=-1)  # (N, L, H)
    d = np.where(np.isfinite(cover)[:, None, :] & np.isfinite(d), d, np.inf)
    nearest = np.argmin(d, axis=2)
    near = np.take_along_axis(d, nearest[..., None], axis=2)[..., 0] <= SEARCH_M
    value = np.take_along_axis(cover, nearest.reshape(n, -1), axis=1).reshape(n, limbs)
    return np.where(near, value, np.nan)
