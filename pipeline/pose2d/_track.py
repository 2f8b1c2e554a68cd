"""Following one climber from frame to frame (MediaPipe's detect-then-track scheme).

Per frame: if a region of interest (ROI) is known, the landmark model runs on it; if the
person's presence score drops below ``presence_min`` (or no ROI is known) the detector runs on
the whole frame and the candidate that is the climber (:func:`pick_candidate`) gives a new ROI.
Until the climber is first found, a ``climber_box`` hint with no detection inside it is itself
used as the ROI (the landmark model finds people the detector misses), accepted only if the
presence score passes. When the detector finds nobody, the landmark model searches the frame
itself (``_search``, at most every ``SEARCH_EVERY_S``): the detector boxes faces, and a climber
seen from behind shows none.
The next frame's ROI comes from this frame's auxiliary landmarks (hip centre, size point).
While the climber is lost, the last ROI is still tried first for ``lost_hold_s`` (they often
reappear where they were hidden), then the detector.
Landmark positions are smoothed with a One-Euro filter, restarted after every gap.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from pipeline.pose2d._config import Pose2dConfig
from pipeline.pose2d._filter import OneEuroParams, OneEuroState, one_euro_step
from pipeline.pose2d._geometry import Roi, roi_from_box, roi_from_points
from pipeline.pose2d._models import LandmarkResult, PoseModels, detect_people, estimate_landmarks
from pipeline.pose2d._search import search_person
from pipeline.pose2d._select import choose_climber, link_tracks, pick_candidate

__all__ = ["FramePose", "TrackState", "initial_state", "track_step"]

# While the climber is lost, the re-detection gate grows by this many ROI sides per second.
GATE_GROWTH_PER_S = 0.5
#: While the detector finds nobody, the landmark model searches the frame at most this often (s).
SEARCH_EVERY_S = 0.5


@dataclass(frozen=True)
class FramePose:
    """The climber's pose in one frame (NaN positions and zero confidences when not detected).

    landmarks (33, 3) [x_px, y_px, visibility], smoothed; raw (33, 3) the same unsmoothed;
    presence (33,); score (pose presence); roi (5,) [cx, cy, width, height, rotation_rad];
    detected; redetected (the detector ran on this frame); world (33, 3) the model's 3D landmarks, m.
    """

    landmarks: np.ndarray
    raw: np.ndarray
    presence: np.ndarray
    score: float
    roi: np.ndarray
    detected: bool
    redetected: bool
    world: np.ndarray


@dataclass
class TrackState:
    """Working memory of the tracker between frames (mutated by :func:`track_step`)."""

    roi: Roi | None = None
    anchor: np.ndarray | None = None
    anchor_size: float = 0.0
    t_seen: float = 0.0
    filt: OneEuroState | None = None
    box: tuple[float, float, float, float] | None = None
    t_searched: float = -np.inf


def _missing(redetected: bool) -> FramePose:
    nan = np.full((33, 3), np.nan)
    nan[:, 2] = 0.0
    return FramePose(nan, nan.copy(), np.zeros(33), 0.0, np.full(5, np.nan), False, redetected,
                     np.full((33, 3), np.nan))  # fmt: skip


def initial_state(models: PoseModels, window: Iterable[tuple[float, np.ndarray]], cfg: Pose2dConfig) -> TrackState:
    """Where to start: the hint box, or the climber chosen from detections over ``window``.

    ``window`` yields (t_s, BGR image) for the frames of the selection window (already strided).
    """
    if cfg.climber_box is not None:
        return TrackState(box=cfg.climber_box)
    samples, height = [], 1
    for t, image in window:
        height = image.shape[0]
        samples.append((t, detect_people(models, image, min_score=cfg.detect_min_score, nms_iou=cfg.nms_iou)))
    tracks = link_tracks(samples, max_jump=cfg.max_jump, roi_scale=cfg.roi_scale)
    best = choose_climber(tracks, n_samples=len(samples), height_px=height)
    if best is None:
        return TrackState()
    return TrackState(anchor=best.hip[0], anchor_size=best.size[0], t_seen=best.t[0])


def _redetect(models: PoseModels, image: np.ndarray, t: float, state: TrackState, cfg: Pose2dConfig) -> Roi | None:
    found = detect_people(models, image, min_score=cfg.detect_min_score, nms_iou=cfg.nms_iou)
    if state.anchor is None:
        pick = pick_candidate(found, box=state.box)
        if pick is None and state.box is not None:  # the detector may miss a small or dark climber
            return roi_from_box(state.box, scale=cfg.roi_scale)
        near = None
    else:
        gate = state.anchor_size * (cfg.max_jump + GATE_GROWTH_PER_S * max(t - state.t_seen, 0.0))
        pick = pick_candidate(found, anchor=state.anchor, gate_px=gate)
        near = (state.anchor, gate)
    if pick is not None:
        return roi_from_points(pick.keypoints[0], pick.keypoints[1], scale=cfg.roi_scale)
    if t - state.t_searched < SEARCH_EVERY_S:
        return None
    state.t_searched = t
    res = search_person(models, image, min_score=cfg.presence_min, near=near)
    return None if res is None else roi_from_points(res.aux_xy[0], res.aux_xy[1], scale=cfg.roi_scale)


def _landmarks(models: PoseModels, image: np.ndarray, roi: Roi | None, cfg: Pose2dConfig) -> LandmarkResult | None:
    if roi is None:
        return None
    res = estimate_landmarks(models, image, roi, refine=cfg.refine_landmarks)
    return res if res.score >= cfg.presence_min else None


def track_step(models: PoseModels, image: np.ndarray, t: float, state: TrackState, cfg: Pose2dConfig) -> FramePose:
    """The climber's pose in one BGR frame taken at ``t`` seconds; updates ``state``."""
    roi, redetected = state.roi, False
    res = _landmarks(models, image, roi, cfg)
    if res is None:
        roi, redetected = _redetect(models, image, t, state, cfg), True
        res = _landmarks(models, image, roi, cfg)
    if res is None:
        state.filt = None
        if t - state.t_seen > cfg.lost_hold_s:
            state.roi = None
        return _missing(redetected)
    raw = np.column_stack([res.xy, res.visibility])
    smooth = raw.copy()
    if cfg.smooth:
        scale = float(np.mean(np.ptp(res.xy, axis=0)))
        params = OneEuroParams(cfg.filter_min_cutoff_hz, cfg.filter_beta, cfg.filter_d_cutoff_hz)
        state.filt = one_euro_step(state.filt, res.xy, t, scale, params)
        smooth[:, :2] = state.filt.x
    state.roi = roi_from_points(res.aux_xy[0], res.aux_xy[1], scale=cfg.roi_scale)
    state.anchor, state.anchor_size, state.t_seen = res.aux_xy[0].copy(), state.roi.size, t
    roi_row = np.array([roi.cx, roi.cy, roi.size, roi.size, roi.rotation])
    return FramePose(smooth, raw, res.presence, res.score, roi_row, True, redetected, res.world)
