"""Keyposes: one full-body pose per contact set by inverse kinematics (thesis §4.4.3)."""

from pipeline.keyposes._config import KeyposesConfig
from pipeline.keyposes._ik import IKResult, IKTask, solve_ik
from pipeline.keyposes._solve import Keyposes, com_target, solve_keyposes

__all__ = ["IKResult", "IKTask", "Keyposes", "KeyposesConfig", "com_target", "solve_ik", "solve_keyposes"]
