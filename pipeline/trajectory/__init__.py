"""Trajectory: the spatial climbing path q(s), s in [0, 1], interpolated from the keyposes (§4.3.3)."""

import lazy_loader

# Names load with their submodule on first use: importing the package (or its config, for
# pipeline.config) does not load the stage's heavy libraries.
__getattr__, __dir__, __all__ = lazy_loader.attach(
    __name__,
    submod_attrs={
        "_config": ["TrajectoryConfig"],
        "_observed": ["observed_knots", "observed_motion"],
        "_path": ["Path"],
        "_quat": ["slerp", "squad"],
        "_solve": ["Trajectory", "build_trajectory"],
        "_stage": ["load_trajectory", "run_stage", "write_trajectory"],
    },
)
