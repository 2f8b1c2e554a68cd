"""Keyposes: one full-body pose per contact set by inverse kinematics (thesis §4.4.3)."""

from pipeline.keyposes._climb import ClimbSelection, climb_start, leaves_wall, select_climb
from pipeline.keyposes._config import ClimbConfig, KeyposesConfig
from pipeline.keyposes._ik import IKResult, IKTask, solve_ik
from pipeline.keyposes._solve import Keyposes, com_target, solve_keyposes
from pipeline.keyposes._stage import load_climb, load_keyposes, run_stage, write_keyposes

__all__ = [
    "ClimbConfig",
    "ClimbSelection",
    "IKResult",
    "IKTask",
    "Keyposes",
    "KeyposesConfig",
    "climb_start",
    "com_target",
    "leaves_wall",
    "load_climb",
    "load_keyposes",
    "run_stage",
    "select_climb",
    "solve_ik",
    "solve_keyposes",
    "write_keyposes",
]
