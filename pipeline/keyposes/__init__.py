"""Keyposes: one full-body pose per contact set by inverse kinematics (thesis §4.4.3)."""

import lazy_loader

# Names load with their submodule on first use: importing the package (or its config, for
# pipeline.config) does not load the stage's heavy libraries.
__getattr__, __dir__, __all__ = lazy_loader.attach(
    __name__,
    submod_attrs={
        "_climb": ["ClimbSelection", "climb_start", "leaves_wall", "select_climb"],
        "_config": ["ClimbConfig", "KeyposesConfig"],
        "_ik": ["IKResult", "IKTask", "solve_ik"],
        "_solve": ["Keyposes", "com_target", "solve_keyposes"],
        "_stage": ["load_climb", "load_keyposes", "run_stage", "write_keyposes"],
    },
)
