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

The patches are tracked in the same pass over the video as the moves' ends (``_retime``). A
hesitation cuts its contact: the piece before it ends at the release seen in the tracked patch
(its crossing of ``track_threshold_m``, less the minimum-jerk time to cover it on the way out to
the stray's farthest point); the piece after it is a contact if it lasts ``min_dwell_s``.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, replace

import numpy as np

from pipeline.contacts._stillness import Interval, frame_step
from pipeline.contacts._track import TrackRequest, first_crossing, onset_fraction

__all__ = ["Stray", "cut_at_hesitations", "hesitation_candidates", "hesitation_release", "stray_requests"]


@dataclass(frozen=True)
class Stray:
    """Frames ``first..last`` (inclusive) in which limb ``limb`` was off the hold of its contact ``contact``."""

    limb: int
    contact: int  # index in the interval list the candidates were found in
    first: int
    last: int
    peak_m: float  # farthest the limb point went
    t_peak: float  # when


def hesitation_candidates(t: np.ndarray, xyz: np.ndarray, confidence: np.ndarray, intervals: list[Interval], *,
                          stray_m: float, min_s: float, min_confidence: float,
                          min_dwell_s: float) -> list[Stray]:  # fmt: skip
    """Strays inside ``intervals`` that pass tests 1-3 of the module docstring; ``xyz`` (N, 4, 3) m the
    raw limb points on the wall, ``confidence`` (N, 4)."""
    dt = frame_step(t)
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
                away = np.linalg.norm(median3[a : b + 1, iv.limb] - iv.position, axis=1)
                peak = int(np.argmax(away))
                out.append(Stray(iv.limb, c, int(a), int(b), float(away[peak]), float(t[a + peak])))
    return out


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """(first, last) index of each run of True in ``mask``."""
    edges = np.diff(np.concatenate([[0], mask.astype(int), [0]]))
    return list(zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1, strict=True))


def stray_requests(t: np.ndarray, strays: list[Stray], limb_px: np.ndarray, *, lead_s: float) -> list[TrackRequest]:
    """A track per stray (``move`` = (its index in ``strays``, -1)): its limb's patch, centred on the
    limb points ``limb_px`` (N, 4, ≥2) px, from ``lead_s`` before it to its last frame."""
    dt = frame_step(t)
    out = []
    for i, s in enumerate(strays):
        k0 = max(s.first - max(1, round(lead_s / dt)), 0)
        centre = np.nanmedian(limb_px[max(0, k0 - 3) : k0 + 1, s.limb, :2], axis=0)
        if np.isfinite(centre).all():
            out.append(TrackRequest(s.limb, (i, -1), "release", k0, s.last, centre))
    return out


def hesitation_release(t: np.ndarray, stray: Stray, track: list[tuple[int, float]], k0: int, *, depart_m: float,
                       threshold_m: float) -> float | None:  # fmt: skip
    """When the limb let go, from its patch ``track`` (``patch_displacements`` from frame ``k0``), or
    None if the patch did not go ``depart_m`` (test 4). The patch crossed ``threshold_m`` at ``c``;
    a minimum-jerk move out to the stray's farthest point (``peak_m`` at ``t_peak``) covers that in
    ``τ`` of its duration ``D``: ``D = (t_peak − c) / (1 − τ)``, the release ``c − τ D``."""
    if max((d for _, d in track), default=0.0) < depart_m:  # inf: lost
        return None
    crossed = first_crossing(t, track, k0, threshold_m)
    if crossed is None:
        return None
    tau = onset_fraction(threshold_m, max(stray.peak_m, 2 * threshold_m))
    duration = max(stray.t_peak - crossed, 0.0) / (1.0 - tau)
    return crossed - tau * duration


def cut_at_hesitations(t: np.ndarray, intervals: list[Interval], releases: dict[int, tuple[Stray, float]], *,
                       min_dwell_s: float) -> list[Interval]:  # fmt: skip
    """``intervals`` with each contact ``c`` of ``releases`` (``c`` -> (its stray, release time s))
    cut: the piece before ends at the release (at the stray's start if that is not inside the
    contact), the piece after starts the frame after the stray and is kept if it lasts
    ``min_dwell_s``. Both keep the contact's position (the same hold)."""
    out: list[Interval] = []
    for c, iv in enumerate(intervals):
        if c not in releases:
            out.append(iv)
            continue
        stray, release = releases[c]
        if not t[iv.first] < release <= t[stray.first]:
            release = float(t[stray.first - 1])
        last = max(iv.first, int(np.searchsorted(t, release, "right")) - 1)
        out.append(replace(iv, last=last, t_end=float(release)))
        if stray.last + 1 <= iv.last and iv.t_end - t[stray.last + 1] >= min_dwell_s:
            out.append(replace(iv, first=stray.last + 1, t_start=float(t[stray.last + 1])))
    return out
