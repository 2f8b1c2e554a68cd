"""Trajectory: the spatial climbing path q(s), s in [0, 1], interpolated from the keyposes (§4.3.3)."""

from pipeline.trajectory._config import TrajectoryConfig
from pipeline.trajectory._observed import observed_knots, observed_motion
from pipeline.trajectory._path import Path
from pipeline.trajectory._quat import slerp, squad
from pipeline.trajectory._solve import Trajectory, build_trajectory
from pipeline.trajectory._stage import load_trajectory, run_stage, write_trajectory

__all__ = [
    "Path",
    "Trajectory",
    "TrajectoryConfig",
    "build_trajectory",
    "load_trajectory",
    "observed_knots",
    "observed_motion",
    "run_stage",
    "slerp",
    "squad",
    "write_trajectory",
]
