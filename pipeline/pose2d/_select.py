"""Choosing the climber among the people the detector finds.

Over the first seconds of the clip every detection is linked into hip tracks (nearest hip centre
from one sampled frame to the next). The climber is the track with the best
``coverage x (RISE_WEIGHT x rise + height + size)``, all in image heights: ``rise`` how far its
hips went up between its first and last sample, ``height`` how high its hips are on average
(1 = top), ``size`` its mean region-of-interest side, ``coverage`` the fraction of the sampled
frames it was seen in. A hint box, when given, overrides this.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from pipeline.pose2d._detect import Detection

__all__ = ["HipTrack", "choose_climber", "link_tracks", "pick_candidate", "track_score"]

RISE_WEIGHT = 3.0


@dataclass
class HipTrack:
    """One person followed over sampled frames: times t (s), hip centres (px), ROI sides (px)."""

    t: list[float] = field(default_factory=list)
    hip: list[np.ndarray] = field(default_factory=list)
    size: list[float] = field(default_factory=list)

    def add(self, t: float, hip: np.ndarray, size: float) -> None:
        self.t.append(t)
        self.hip.append(np.asarray(hip, float))
        self.size.append(float(size))


def _roi_side(d: Detection, scale: float) -> float:
    return float(2.0 * scale * np.hypot(*(d.keypoints[1] - d.keypoints[0])))


def link_tracks(
    samples: list[tuple[float, list[Detection]]], *, max_jump: float, roi_scale: float = 1.25
) -> list[HipTrack]:
    """Link each sampled frame's detections to the nearest track's last hip within ``max_jump`` x its side.

    ``samples`` is a time-ordered list of (t_s, detections in pixels); unmatched detections
    start new tracks; a track takes at most one detection per frame. A track's side is the ROI
    side its detection gives (``roi_scale`` x 2 x hip-to-size-point distance).
    """
    tracks: list[HipTrack] = []
    for t, dets in samples:
        free = list(range(len(tracks)))
        for d in sorted(dets, key=lambda d: -d.score):
            hip = d.keypoints[0]
            dist = [np.hypot(*(tracks[k].hip[-1] - hip)) / tracks[k].size[-1] for k in free]
            if dist and min(dist) <= max_jump:
                k = free.pop(int(np.argmin(dist)))
            else:
                tracks.append(HipTrack())
                k = len(tracks) - 1
            tracks[k].add(t, hip, _roi_side(d, roi_scale))
    return tracks


def track_score(track: HipTrack, *, n_samples: int, height_px: int) -> float:
    """The climber score of a track (see the module docstring); higher is more climber-like."""
    y = np.array([h[1] for h in track.hip]) / height_px
    rise = y[0] - y[-1]
    height = 1.0 - float(np.mean(y))
    size = float(np.mean(track.size)) / height_px
    return len(track.t) / max(n_samples, 1) * (RISE_WEIGHT * rise + height + size)


def choose_climber(tracks: list[HipTrack], *, n_samples: int, height_px: int) -> HipTrack | None:
    """The best-scoring track, or None when there is none."""
    if not tracks:
        return None
    return max(tracks, key=lambda tr: track_score(tr, n_samples=n_samples, height_px=height_px))


def pick_candidate(
    candidates: list[Detection],
    *,
    anchor: np.ndarray | None = None,
    gate_px: float = np.inf,
    box: tuple[float, float, float, float] | None = None,
) -> Detection | None:
    """The candidate to follow: hip inside ``box`` (nearest its centre), else nearest ``anchor``
    within ``gate_px``, else (no anchor, no box) the most confident; None if none qualifies."""
    if box is not None:
        x0, y0, x1, y1 = box
        inside = [d for d in candidates if x0 <= d.keypoints[0, 0] <= x1 and y0 <= d.keypoints[0, 1] <= y1]
        centre = np.array([(x0 + x1) / 2, (y0 + y1) / 2])
        return min(inside, key=lambda d: np.hypot(*(d.keypoints[0] - centre)), default=None)
    if anchor is None:
        return max(candidates, key=lambda d: d.score, default=None)
    near = [d for d in candidates if np.hypot(*(d.keypoints[0] - anchor)) <= gate_px]
    return min(near, key=lambda d: np.hypot(*(d.keypoints[0] - anchor)), default=None)
