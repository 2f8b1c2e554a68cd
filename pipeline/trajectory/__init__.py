"""Trajectory: the spatial climbing path q(s), s in [0, 1], interpolated from the keyposes (§4.3.3)."""

from pipeline.trajectory._config import TrajectoryConfig
from pipeline.trajectory._path import Path
from pipeline.trajectory._quat import slerp, squad
from pipeline.trajectory._solve import Trajectory, build_trajectory

__all__ = ["Path", "Trajectory", "TrajectoryConfig", "build_trajectory", "slerp", "squad"]
