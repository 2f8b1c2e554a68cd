"""Contacts re-timed from the tracked limb patches (``_track``): each move's release and landing.

The same pass over the video tracks the strays that may be hesitations (a limb leaving its hold
and coming back, ``_hesitation``), and the contacts are cut where they are.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from itertools import pairwise

import numpy as np

from pipeline.contacts._config import ContactsConfig
from pipeline.contacts._hesitation import Stray, cut_at_hesitations, hesitation_release, stray_requests
from pipeline.contacts._stillness import Interval
from pipeline.contacts._track import (
    TrackRequest,
    first_crossing,
    gray_windows,
    onset_fraction,
    patch_displacements,
    track_requests,
    tracking_scale,
)
from pipeline.video import FrameReader

__all__ = ["retime_by_tracking"]

def retime_by_tracking(
    t: np.ndarray, intervals: list[Interval], read_frames: FrameReader, wall_H_image: np.ndarray,
    limb_px: np.ndarray, size: tuple[int, int], config: ContactsConfig, strays: Sequence[Stray] = (),
) -> list[Interval]:  # fmt: skip
    """``intervals`` with each release and landing re-timed from the tracked limb patch (``_track``),
    where the track crosses ``track_threshold_m`` within ``track_max_adjust_s`` of the given time, and
    cut at the ``strays`` (``_hesitation.hesitation_candidates`` of these ``intervals``) the video
    confirms as hesitations.

    ``read_frames``: the clip's frames of ``size`` (width, height) px that the tracks need, ``wall_H_image``
    (N, 3, 3) per frame (NaN: unmapped), ``limb_px`` (N, 4, ≥2) the limb points in pixels.
    """
    requests = track_requests(t, intervals, limb_px, rest_s=config.track_rest_s, min_move_m=config.min_move_m)
    requests += stray_requests(t, list(strays), limb_px, lead_s=2 * config.track_rest_s)
    needed = {k for r in requests for k in range(min(r.k0, r.k_end), max(r.k0, r.k_end) + 1)}
    crossed, released = _tracked(t, read_frames(needed), wall_H_image, size, requests, list(strays), config)
    out = list(intervals)
    for (i, j), ends in crossed.items():
        _retime_move(t, out, intervals[i], intervals[j], (i, j), ends, config)
    return cut_at_hesitations(t, _keep_order(intervals, out), released, min_dwell_s=config.min_dwell_s)


def _tracked(t, frames, wall_H_image, size, requests: list[TrackRequest], strays: list[Stray], config: ContactsConfig
             ) -> tuple[dict[tuple[int, int], dict[str, float]], dict[int, tuple[Stray, float]]]:  # fmt: skip
    """Per move and end, the time its tracked patch departed; per contact with a confirmed
    hesitation (its first), the stray and the release."""
    scale = tracking_scale(size)
    small = [replace(r, centre_px=r.centre_px * scale) for r in requests]
    H = wall_H_image @ np.diag([1.0 / scale, 1.0 / scale, 1.0])  # wall from resized-frame pixels
    crossed: dict[tuple[int, int], dict[str, float]] = {}
    released: dict[int, tuple[Stray, float]] = {}
    for request, window in gray_windows(frames, small, scale=scale):
        track = patch_displacements(window, H, request, radius_m=config.track_radius_m,
                                    percentile=config.track_percentile)  # fmt: skip
        if request.move[1] < 0:  # a stray
            stray = strays[request.move[0]]
            release = hesitation_release(t, stray, track, request.k0, depart_m=config.hesitation_stray_m,
                                         threshold_m=config.track_threshold_m)  # fmt: skip
            earlier = released.get(stray.contact)
            if release is not None and (earlier is None or stray.first < earlier[0].first):
                released[stray.contact] = (stray, release)
            continue
        found = first_crossing(t, track, request.k0, config.track_threshold_m)
        if found is not None:
            crossed.setdefault(request.move, {})[request.end] = found
    return crossed, released


def _retime_move(t, out: list[Interval], a: Interval, b: Interval, move: tuple[int, int], ends: dict[str, float],
                 config: ContactsConfig) -> None:  # fmt: skip
    """Set the release of ``a`` and the landing of ``b`` (``out[move]``) from the tracked crossings ``ends``."""
    tau = onset_fraction(config.track_threshold_m, float(np.linalg.norm(b.position - a.position)))
    duration = b.t_start - a.t_end
    if "release" in ends and "landing" in ends and ends["landing"] > ends["release"]:
        duration = (ends["landing"] - ends["release"]) / (1.0 - 2.0 * tau)
    lead, (i, j), adjust = tau * max(duration, 1e-3), move, config.track_max_adjust_s
    release, landing = ends.get("release", np.nan) - lead, ends.get("landing", np.nan) + lead
    if abs(release - a.t_end) <= adjust and release >= a.t_start:
        out[i] = replace(out[i], t_end=float(release), last=max(a.first, int(np.searchsorted(t, release, "right")) - 1))
    if abs(landing - b.t_start) <= adjust and landing <= b.t_end:
        out[j] = replace(out[j], t_start=float(landing), first=min(b.last, int(np.searchsorted(t, landing))))


def _keep_order(before: list[Interval], after: list[Interval]) -> list[Interval]:
    """``after``, except that a move whose re-timed landing is not after its re-timed release keeps
    ``before``'s release and landing."""
    out = list(after)
    order = sorted(range(len(after)), key=lambda i: (after[i].limb, before[i].first))
    for i, j in pairwise(order):
        if out[i].limb == out[j].limb and out[j].t_start <= out[i].t_end:
            out[i] = replace(out[i], t_end=before[i].t_end, last=before[i].last)
            out[j] = replace(out[j], t_start=before[j].t_start, first=before[j].first)
    return out
