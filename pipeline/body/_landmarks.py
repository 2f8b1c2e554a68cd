"""The pose model's landmarks as points on the body model: what a 2D keypoint is a picture of.

BlazePose (33 landmarks, MediaPipe's topology) marks joint centres (shoulders, elbows, wrists,
hips, knees, ankles), the hand's index and pinky knuckles, the heel, the toe tip, the ears and the
nose. Each is placed on one body of the model: joint centres at the joint's origin, on the body
the joint hangs from (the shoulder on the clavicle, the elbow at the upper arm's end, the hip on
the pelvis, ...: where a skin point near the joint moves with it), the hand points at the knuckles
(de Leva's hand ends at the third metacarpal head), heel and toe on the sole, the face points from
average head proportions. Offsets are fractions of the climber's own segment lengths, so they
scale with ``ClimberConfig``.

Where the pose model marks a point on a given climber is not where these put it (BlazePose's
shoulder is above the joint centre, its knuckles nearer the wrist, ...): the ``bodyfit`` stage
estimates each landmark's offset from its point per clip (``pipeline/bodyfit/_calibrate.py``).
"""

from __future__ import annotations

import numpy as np

from pipeline.body._config import ClimberConfig
from pipeline.body._marker_ik import MarkerSet
from pipeline.body._skeleton import (
    ANKLE_HEIGHT,
    HEEL_BEHIND_ANKLE,
    HIP_HALF_WIDTH,
    SC_FORWARD,
    SC_HALF_WIDTH,
    SHOULDER_HALF_WIDTH,
    segment_lengths,
)

__all__ = ["POSE_LANDMARK_NAMES", "pose_landmark_markers"]

#: BlazePose landmark index -> name (only those placed on the body model).
POSE_LANDMARK_NAMES: dict[int, str] = {
    0: "nose", 7: "left_ear", 8: "right_ear",
    11: "left_shoulder", 12: "right_shoulder", 13: "left_elbow", 14: "right_elbow",
    15: "left_wrist", 16: "right_wrist", 17: "left_pinky", 18: "right_pinky", 19: "left_index", 20: "right_index",
    23: "left_hip", 24: "right_hip", 25: "left_knee", 26: "right_knee", 27: "left_ankle", 28: "right_ankle",
    29: "left_heel", 30: "right_heel", 31: "left_foot_index", 32: "right_foot_index",
}  # fmt: skip

#: Knuckles lateral of the hand's axis, fraction of hand length (index on the thumb side).
_KNUCKLE_SPREAD = 0.35
#: Ears: lateral, above the neck joint and forward of it, fractions of head length (cervicale-vertex).
_EAR = (0.30, 0.42, -0.10)
#: Nose tip: above the neck joint and forward of it, fractions of head length.
_NOSE = (0.40, -0.45)


def pose_landmark_markers(climber: ClimberConfig) -> tuple[MarkerSet, np.ndarray]:
    """The BlazePose landmarks as markers on the body of ``climber``, and their indices (M,) in the 33.

    Body frames: x = climber's right, y = up, z = backwards (``pipeline/body/README.md``); the
    climber faces -z, so the face and the toes are at -z.
    """
    L = segment_lengths(climber)
    h = climber.height_m
    sole, heel = ANKLE_HEIGHT * h, HEEL_BEHIND_ANKLE * L["foot"]
    hand, head = L["hand"], L["head"]
    rows: dict[int, tuple[str, tuple[float, float, float]]] = {
        0: ("head", (0.0, _NOSE[0] * head, _NOSE[1] * head)),
        7: ("head", (-_EAR[0] * head, _EAR[1] * head, _EAR[2] * head)),
        8: ("head", (_EAR[0] * head, _EAR[1] * head, _EAR[2] * head)),
    }
    for side, first in (("l", 11), ("r", 12)):
        out = 1.0 if side == "r" else -1.0  # lateral direction of this side
        rows[first] = (f"{side}_clavicle", (out * (SHOULDER_HALF_WIDTH - SC_HALF_WIDTH) * h, 0.0, SC_FORWARD * h))
        rows[first + 2] = (f"{side}_upper_arm", (0.0, -L["upper_arm"], 0.0))
        rows[first + 4] = (f"{side}_forearm", (0.0, -L["forearm"], 0.0))
        rows[first + 6] = (f"{side}_hand", (-out * _KNUCKLE_SPREAD * hand, -hand, 0.0))  # pinky
        rows[first + 8] = (f"{side}_hand", (out * _KNUCKLE_SPREAD * hand, -hand, 0.0))  # index
        rows[first + 12] = ("lower_trunk", (out * HIP_HALF_WIDTH * h, 0.0, 0.0))
        rows[first + 14] = (f"{side}_thigh", (0.0, -L["thigh"], 0.0))
        rows[first + 16] = (f"{side}_shank", (0.0, -L["shank"], 0.0))
        rows[first + 18] = (f"{side}_foot", (0.0, -sole, heel))
        rows[first + 20] = (f"{side}_foot", (0.0, -sole, heel - 0.95 * L["foot"]))  # the toe tip, as contact_RF
    index = np.array(sorted(rows))
    offsets = np.array([rows[i][1] for i in index], float)
    markers = MarkerSet(tuple(POSE_LANDMARK_NAMES[i] for i in index), tuple(rows[i][0] for i in index), offsets)
    return markers, index
