"""Hesitations: a limb that lets go of its hold and comes back to it, inside what looks like one contact.

The 0.3 s moving median that cleans the limb paths (``smooth_path``) flattens a short excursion
(``static_vertical``: the left hand goes 11 cm up and 6 cm off the wall and back in 0.35 s; 6 cm
in the smoothed path), so the stillness thresholds keep the contact whole and its release comes
at the limb's final departure. A stray of the pose point alone is no release: the pose model
loses a limb as often (on the real MoonBoard clip, 3-frame strays of 6-18 cm are common, at
confidence 0.1-0.9, in contacts the hand labels keep). A hesitation is a stray

1. the pose model is sure of: confidence at least ``min_confidence`` in it and in the frame before;
2. far and long: the 3-frame median point at least ``stray_m`` from the contact's position for at
   least ``min_s``, after the contact lasted ``min_dwell_s``;
3. that comes back: the contact goes on after it;
4. that the image confirms: the limb's patch, tracked (``_track``) from a frame before the stray
   while the limb rests, goes as far as the stray (``stray_m`` on the wall), or is lost.

On ``static_vertical`` two strays pass 1-3: the left foot at 0.4 s (9-13 cm for 3 frames, a pose
glitch; its patch moves 0.7 cm) and the hesitation (its patch is lost 5 frames in); only the
hesitation passes 4. On the MoonBoard clip seven strays pass 1-3 and none passes 4: their patches
move 0.2-4.4 cm and stop (a foot settling on the kicker board, a shadow), where a limb that lets
go takes its patch away.
A confirmed hesitation cuts the contact (``detect_contacts(..., off=...)``): the piece before ends
where the stray begins and is re-timed like any release; the piece after is a contact if it lasts
``min_dwell_s``.
"""

from __future__ import annotations

import warnings
from collections.abc import Iterable
from dataclasses import dataclass, replace

import numpy as np

from pipeline.contacts._stillness import Interval
from pipeline.contacts._track import TrackRequest, gray_windows, patch_displacements, tracking_scale

__all__ = ["Stray", "cut_strays", "hesitation_candidates", "image_confirmed"]


@dataclass(frozen=True)
class Stray:
    """Frames ``first..last`` (inclusive) in which limb ``limb`` was off the hold of its contact ``contact``."""

    limb: int
    contact: int  # index in the interval list the candidates were found in
    first: int
    last: int


def hesitation_candidates(t: np.ndarray, xyz: np.ndarray, confidence: np.ndarray, intervals: list[Interval], *,
                          stray_m: float, min_s: float, min_confidence: float,
                          min_dwell_s: float) -> list[Stray]:  # fmt: skip
    """Strays inside ``intervals`` that pass tests 1-3 of the module docstring; ``xyz`` (N, 4, 3) m the
    raw limb points on the wall, ``confidence`` (N, 4)."""
    n = len(t)
    dt = float(np.median(np.diff(t))) if n > 1 else 1.0
    sure = (confidence >= min_confidence) & np.isfinite(xyz).all(axis=2)
    points = np.where(sure[..., None], xyz, np.nan)
    padded = np.concatenate([points[:1], points, points[-1:]])
    with warnings.catch_warnings():  # all three unknown: NaN, as meant
        warnings.simplefilter("ignore", RuntimeWarning)
        median3 = np.nanmedian(np.stack([padded[:-2], padded[1:-1], padded[2:]]), axis=0)  # (N, 4, 3)
    out = []
    for c, iv in enumerate(intervals):
        frames = np.arange(iv.first, iv.last + 1)
        far = sure[frames, iv.limb] & (np.linalg.norm(median3[frames, iv.limb] - iv.position, axis=1) >= stray_m)
        for first, last in _runs(far):
            a, b = iv.first + first, iv.first + last
            long_enough = (b - a + 1) * dt >= min_s - 1e-9
            settled = t[a] - t[iv.first] >= min_dwell_s
            if long_enough and settled and b < iv.last and sure[a - 1, iv.limb]:
                out.append(Stray(iv.limb, c, a, b))
    return out


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """(first, last) index of each run of True in ``mask``."""
    edges = np.diff(np.concatenate([[0], mask.astype(int), [0]]))
    return list(zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1, strict=True))


def image_confirmed(t: np.ndarray, strays: list[Stray], frames: Iterable[tuple[int, float, np.ndarray]],
                    wall_H_image: np.ndarray, limb_px: np.ndarray, size: tuple[int, int], *, depart_m: float,
                    radius_m: float, percentile: float, lead_s: float) -> list[Stray]:  # fmt: skip
    """The ``strays`` whose limb patch departs (test 4: moves ``depart_m`` on the wall, or is lost),
    tracked from ``lead_s`` before the stray to its last frame, in one pass over ``frames``
    (``iter_frames``, images of ``size`` px); ``limb_px`` (N, 4, ≥2) the limb points in pixels."""
    dt = float(np.median(np.diff(t))) if len(t) > 1 else 1.0
    requests = []
    for i, s in enumerate(strays):
        k0 = max(s.first - max(1, round(lead_s / dt)), 0)
        centre = np.nanmedian(limb_px[max(0, k0 - 3) : k0 + 1, s.limb, :2], axis=0)
        if np.isfinite(centre).all():
            requests.append(TrackRequest(s.limb, (i, -1), "release", k0, s.last, centre))
    scale = tracking_scale(size)
    H = wall_H_image @ np.diag([1.0 / scale, 1.0 / scale, 1.0])  # wall from resized-frame pixels
    small = [replace(r, centre_px=r.centre_px * scale) for r in requests]
    departed = set()
    for request, window in gray_windows(frames, small, scale=scale):
        track = patch_displacements(window, H, request, radius_m=radius_m, percentile=percentile)
        if max((d for _, d in track), default=0.0) >= depart_m:  # inf: lost
            departed.add(request.move[0])
    return [s for i, s in enumerate(strays) if i in departed]


def cut_strays(t: np.ndarray, intervals: list[Interval], strays: list[tuple[int, int]], *,
               min_dwell_s: float) -> list[Interval]:  # fmt: skip
    """One limb's ``intervals`` cut where it was off (``strays``: (first, last) frames): the piece
    before a stray ends at the frame before it, the piece after starts at the frame after it; pieces
    shorter than ``min_dwell_s`` are dropped. Contacts keep their positions (the same hold)."""
    out = list(intervals)
    for first, last in strays:
        cut = []
        for iv in out:
            if not (iv.first < first and last < iv.last):
                cut.append(iv)
                continue
            before = replace(iv, last=first - 1, t_end=float(t[first - 1]))
            after = replace(iv, first=last + 1, t_start=float(t[last + 1]))
            cut += [p for p in (before, after) if p.t_end - p.t_start >= min_dwell_s]
        out = cut
    return out
