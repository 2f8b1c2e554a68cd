"""Keyposes: one full-body pose per contact set by inverse kinematics (thesis §4.4.3)."""

from pipeline.keyposes._config import KeyposesConfig
from pipeline.keyposes._ik import IKResult, IKTask, solve_ik
from pipeline.keyposes._solve import Keyposes, com_target, solve_keyposes
from pipeline.keyposes._stage import load_keyposes, run_stage, write_keyposes

__all__ = [
    "IKResult",
    "IKTask",
    "Keyposes",
    "KeyposesConfig",
    "com_target",
    "load_keyposes",
    "run_stage",
    "solve_ik",
    "solve_keyposes",
    "write_keyposes",
]
