"""The ``pose2d`` stage: BlazePose (shipped as ONNX, run with onnxruntime) finds and follows the climber.

See :mod:`pipeline.pose2d._stage` for the files it writes and :func:`load_pose2d` to read them.
"""

from pipeline.pose2d._config import Pose2dConfig
from pipeline.pose2d._detect import Detection, decode_detections, ssd_anchors, weighted_nms
from pipeline.pose2d._filter import OneEuroParams, OneEuroState, one_euro_step
from pipeline.pose2d._geometry import (
    Roi,
    apply_affine,
    image_from_letterbox,
    image_from_roi,
    roi_from_box,
    roi_from_points,
    tensor_to_image,
    warp_to_tensor,
)
from pipeline.pose2d._limbs import (
    LANDMARK_NAMES,
    LIMB_JOINTS,
    LIMB_LANDMARKS,
    LIMB_NAMES,
    contact_points,
    joint_points,
    limb_points,
)
from pipeline.pose2d._load import Pose2D, load_pose2d
from pipeline.pose2d._models import (
    MODEL_DIR,
    MODEL_FILES,
    LandmarkResult,
    PoseModels,
    detect_people,
    estimate_landmarks,
    load_models,
    model_hashes,
    refine_from_heatmap,
)
from pipeline.pose2d._select import HipTrack, choose_climber, link_tracks, pick_candidate, track_score
from pipeline.pose2d._stage import (
    POSE2D_JSON,
    POSE2D_NPZ,
    decode_budget,
    pose_arrays,
    pose_frames,
    run_stage,
    track_clip,
)
from pipeline.pose2d._track import FramePose, TrackState, initial_state, track_step

__all__ = [
    "LANDMARK_NAMES",
    "LIMB_JOINTS",
    "LIMB_LANDMARKS",
    "LIMB_NAMES",
    "MODEL_DIR",
    "MODEL_FILES",
    "POSE2D_JSON",
    "POSE2D_NPZ",
    "Detection",
    "FramePose",
    "HipTrack",
    "LandmarkResult",
    "OneEuroParams",
    "OneEuroState",
    "Pose2D",
    "Pose2dConfig",
    "PoseModels",
    "Roi",
    "TrackState",
    "apply_affine",
    "choose_climber",
    "contact_points",
    "decode_budget",
    "decode_detections",
    "detect_people",
    "estimate_landmarks",
    "image_from_letterbox",
    "image_from_roi",
    "initial_state",
    "joint_points",
    "limb_points",
    "link_tracks",
    "load_models",
    "load_pose2d",
    "model_hashes",
    "one_euro_step",
    "pick_candidate",
    "pose_arrays",
    "pose_frames",
    "refine_from_heatmap",
    "roi_from_box",
    "roi_from_points",
    "run_stage",
    "ssd_anchors",
    "tensor_to_image",
    "track_clip",
    "track_score",
    "track_step",
    "warp_to_tensor",
    "weighted_nms",
]
