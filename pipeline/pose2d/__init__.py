"""The ``pose2d`` stage: BlazePose (shipped as ONNX, run with onnxruntime) finds and follows the climber.

See :mod:`pipeline.pose2d._stage` for the files it writes and :func:`load_pose2d` to read them.
"""

import lazy_loader

# Names load with their submodule on first use: importing the package (or its config, for
# pipeline.config) does not load the stage's heavy libraries.
__getattr__, __dir__, __all__ = lazy_loader.attach(
    __name__,
    submod_attrs={
        "_config": ["Pose2dConfig"],
        "_detect": ["Detection", "decode_detections", "ssd_anchors", "weighted_nms"],
        "_filter": ["OneEuroParams", "OneEuroState", "one_euro_step"],
        "_geometry": [
            "Roi",
            "apply_affine",
            "image_from_letterbox",
            "image_from_roi",
            "roi_from_box",
            "roi_from_points",
            "tensor_to_image",
            "warp_to_tensor",
        ],
        "_limbs": [
            "LANDMARK_NAMES",
            "LIMB_JOINTS",
            "LIMB_LANDMARKS",
            "LIMB_NAMES",
            "contact_points",
            "joint_points",
            "limb_points",
        ],
        "_load": ["Pose2D", "load_pose2d"],
        "_models": [
            "LandmarkResult",
            "MODEL_DIR",
            "MODEL_FILES",
            "PoseModels",
            "detect_people",
            "estimate_landmarks",
            "load_models",
            "model_hashes",
            "refine_from_heatmap",
        ],
        "_select": ["HipTrack", "choose_climber", "link_tracks", "pick_candidate", "track_score"],
        "_stage": [
            "POSE2D_JSON",
            "POSE2D_NPZ",
            "decode_budget",
            "pose_arrays",
            "pose_frames",
            "run_stage",
            "track_clip",
        ],
        "_track": ["FramePose", "TrackState", "initial_state", "track_step"],
    },
)
