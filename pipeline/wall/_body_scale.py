"""Image scale from the climber's body: pixels per metre from 2D pose segment lengths.

Used by the fronto-parallel fallback (no references at all) when ``climber_height_px`` is not given.

Method
------
For each body segment whose real length the body model knows (thigh = hip -> knee, shank = knee ->
ankle, upper arm = shoulder -> elbow, forearm = elbow -> wrist, trunk = mid-shoulder -> mid-hip; left
and right pooled), take in every frame where both ends have BlazePose confidence >= ``min_conf`` the
segment's pixel length; per segment take a high percentile over frames (a limb is foreshortened most
of the time, its near-maximum image length is the least foreshortened one), divide by the real
length, and take the median over segments (robust to one badly detected segment).

The result is APPROXIMATE. Foreshortening only ever shortens an image length, so the estimate is a
lower bound on the true px/m (metres per pixel come out too large) unless some segment lies
parallel to the image plane in at least ``100 - percentile`` % of its frames; BlazePose landmarks
are not exactly the model's joint centres; and the body is nearer to the camera than the wall (by
its depth off the wall), so the body's scale is slightly larger than the wall's.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from pipeline.body._config import ClimberConfig
from pipeline.body._skeleton import SHOULDER_DROP, segment_lengths

__all__ = ["BLAZEPOSE_SEGMENTS", "BodyScale", "body_scale", "reference_lengths"]

#: Segment -> (proximal, distal) BlazePose landmark indices, one pair per side; the trunk's ends
#: are the midpoints of the two shoulders (11, 12) and of the two hips (23, 24).
BLAZEPOSE_SEGMENTS: dict[str, tuple[tuple[tuple[int, ...], tuple[int, ...]], ...]] = {
    "thigh": (((23,), (25,)), ((24,), (26,))),
    "shank": (((25,), (27,)), ((26,), (28,))),
    "upper_arm": (((11,), (13,)), ((12,), (14,))),
    "forearm": (((13,), (15,)), ((14,), (16,))),
    "trunk": (((11, 12), (23, 24)),),
}


@dataclass(frozen=True)
class BodyScale:
    """Pixels per metre from the climber's 2D pose; falsy on failure, with the reason.

    Attributes
    ----------
    success : bool
    reason : str
        Why it failed ("" on success).
    px_per_m : float
        Median over segments of (percentile pixel length / real length), px/m; NaN on failure.
    frames_used : int
        Frames with at least one confidently detected segment.
    per_segment : dict[str, float]
        px/m of each segment that had enough frames.
    """

    success: bool
    reason: str
    px_per_m: float = float("nan")
    frames_used: int = 0
    per_segment: dict[str, float] = field(default_factory=dict)

    def __bool__(self) -> bool:
        return self.success


def reference_lengths(climber: ClimberConfig) -> dict[str, float]:
    """Real lengths (m) of the segments of :data:`BLAZEPOSE_SEGMENTS` from the body model's geometry."""
    L = segment_lengths(climber)
    # shoulder joint centres sit SHOULDER_DROP * height below the top of the upper trunk (cervicale)
    trunk = L["lower_trunk"] + L["mid_trunk"] + L["upper_trunk"] - SHOULDER_DROP * climber.height_m
    return {"thigh": L["thigh"], "shank": L["shank"], "upper_arm": L["upper_arm"], "forearm": L["forearm"],
            "trunk": trunk}  # fmt: skip


def body_scale(
    landmarks: np.ndarray,
    lengths_m: dict[str, float],
    *,
    min_conf: float = 0.5,
    percentile: float = 90.0,
    min_frames: int = 3,
) -> BodyScale:
    """Estimate the image scale (px/m) from BlazePose landmarks and known segment lengths.

    Parameters
    ----------
    landmarks : ndarray, shape (N, 33, 3)
        BlazePose landmarks per frame, [x_px, y_px, confidence]; NaN where undetected.
    lengths_m : dict[str, float]
        Real length (m) of each segment of :data:`BLAZEPOSE_SEGMENTS` to use (see :func:`reference_lengths`).
    min_conf : float
        Both ends of a segment need at least this confidence in a frame.
    percentile : float
        Percentile (0-100] of a segment's pixel lengths over frames taken as its unforeshortened length.
    min_frames : int
        A segment seen confidently in fewer frames is left out.

    Returns
    -------
    BodyScale
        Falsy with a reason when no segment has ``min_frames`` confident frames.
    """
    landmarks = np.asarray(landmarks, float)
    if landmarks.ndim != 3 or landmarks.shape[1:] != (33, 3):
        raise ValueError(f"landmarks must have shape (N, 33, 3), got {landmarks.shape}")
    unknown = sorted(set(lengths_m) - set(BLAZEPOSE_SEGMENTS))
    if unknown:
        raise ValueError(f"unknown segments {unknown}; valid: {sorted(BLAZEPOSE_SEGMENTS)}")
    per_segment, used = {}, np.zeros(len(landmarks), bool)
    for name, length_m in lengths_m.items():
        px, ok = _pixel_lengths(landmarks, BLAZEPOSE_SEGMENTS[name], min_conf)
        used |= ok.any(axis=0)
        if ok.sum() >= min_frames:
            per_segment[name] = float(np.percentile(px[ok], percentile)) / length_m
    if not per_segment:
        return BodyScale(False, f"no body segment detected with confidence >= {min_conf} in >= {min_frames} "
                         f"of {len(landmarks)} frames", frames_used=int(used.sum()))  # fmt: skip
    return BodyScale(True, "", float(np.median(list(per_segment.values()))), int(used.sum()), per_segment)


def _pixel_lengths(landmarks: np.ndarray, sides: tuple, min_conf: float) -> tuple[np.ndarray, np.ndarray]:
    """Pixel lengths (S sides, N) of a segment and whether both its ends are confident (S, N)."""
    lengths, ok = [], []
    for a, b in sides:
        ends = [landmarks[:, list(idx)] for idx in (a, b)]  # (N, k, 3) each
        conf = np.min([e[..., 2].min(axis=1) for e in ends], axis=0)
        d = np.linalg.norm(ends[0][..., :2].mean(axis=1) - ends[1][..., :2].mean(axis=1), axis=1)
        lengths.append(d)
        ok.append(np.isfinite(d) & (np.nan_to_num(conf, nan=-1.0) >= min_conf))
    return np.array(lengths), np.array(ok)
