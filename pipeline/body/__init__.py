"""The climber's body model (thesis §3.3.1, §4.3.1): 18 rigid bodies on pinocchio, de Leva 1996.

See ``pipeline/body/README.md`` for the joint order, frame names and the q layout.
"""

from pipeline.body._config import ClimberConfig, SegmentLengths
from pipeline.body._kinematics import (
    body_data,
    check_q,
    com,
    contact_points,
    default_pose,
    forward_kinematics,
    pose_from_rotations,
    rotated_body,
)
from pipeline.body._landmarks import POSE_LANDMARK_NAMES, pose_landmark_markers
from pipeline.body._limits import LIMIT_CONES, LimitCone, LimitReport, check_limits, cone_margins
from pipeline.body._marker_ik import MarkerIKResult, MarkerSet, calibrate_markers, fit_markers, marker_positions
from pipeline.body._model import HINGE_RANGES, LIMBS, BodyModel, build_body_model, with_contact_points

__all__ = [
    "HINGE_RANGES",
    "LIMBS",
    "LIMIT_CONES",
    "POSE_LANDMARK_NAMES",
    "BodyModel",
    "ClimberConfig",
    "LimitCone",
    "LimitReport",
    "MarkerIKResult",
    "MarkerSet",
    "SegmentLengths",
    "body_data",
    "build_body_model",
    "calibrate_markers",
    "check_limits",
    "check_q",
    "com",
    "cone_margins",
    "contact_points",
    "default_pose",
    "fit_markers",
    "forward_kinematics",
    "marker_positions",
    "pose_from_rotations",
    "pose_landmark_markers",
    "rotated_body",
    "with_contact_points",
]
