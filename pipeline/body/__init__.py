"""The climber's body model (thesis §3.3.1, §4.3.1): 18 rigid bodies on pinocchio, de Leva 1996.

See ``pipeline/body/README.md`` for the joint order, frame names and the q layout.
"""

import lazy_loader

# Names load with their submodule on first use: importing the package (or its config, for
# pipeline.config) does not load the stage's heavy libraries.
__getattr__, __dir__, __all__ = lazy_loader.attach(
    __name__,
    submod_attrs={
        "_config": ["ClimberConfig", "SegmentLengths"],
        "_kinematics": [
            "body_data",
            "check_q",
            "com",
            "contact_points",
            "default_pose",
            "forward_kinematics",
            "pose_from_rotations",
            "rotated_body",
        ],
        "_landmarks": ["POSE_LANDMARK_NAMES", "pose_landmark_markers"],
        "_manifold_lm": ["DAMPING", "Damping", "LMProblem", "LMResult", "levenberg_marquardt", "solve_dense"],
        "_limits": ["LIMIT_CONES", "LimitCone", "LimitReport", "check_limits", "cone_margins"],
        "_marker_ik": ["MarkerIKResult", "MarkerSet", "calibrate_markers", "fit_markers", "marker_positions"],
        "_model": ["BodyModel", "HINGE_RANGES", "LIMBS", "build_body_model", "with_contact_points"],
    },
)
