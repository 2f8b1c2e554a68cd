"""Settings of the beta search (``pipeline/beta``)."""

from __future__ import annotations

from pydantic import Field

from pipeline.config._base import StrictModel
from pipeline.timing import TimingConfig
from pipeline.trajectory import TrajectoryConfig

__all__ = ["BetaConfig"]


def _cheap_timing() -> TimingConfig:
    # One initial interval instead of three: on boulder_deadpoint the six two-set moves get the same
    # optimal costs (to 4 digits) at half the time of the default's three starts.
    return TimingConfig(x0_s=(0.1,))


def _cheap_path() -> TrajectoryConfig:
    # 8 path samples per move instead of 16: the fixture moves of boulder_deadpoint and boulder_dyno
    # then cost within 0.9 % of the default's (most within 0.5 %) at ~0.7x the time.
    return TrajectoryConfig(samples_per_interval=8)


class BetaConfig(StrictModel):
    """How the beta search bounds its moves and its time."""

    budget_s: float = Field(55.0, gt=0.0, description="Wall-clock budget of the search, s.")
    min_contacts: int = Field(
        3,
        ge=1,
        le=4,
        description="Limbs on holds in every contact set searched (flights and two-limb sets are left out).",
    )
    hand_span: float = Field(
        1.05, gt=0.0, description="Cheap reach filter: hands at most this x climber height apart (arm span ~ height)."
    )
    hand_foot_span: float = Field(
        1.3,
        gt=0.0,
        description="Cheap reach filter: a hand at most this x climber height from a foot (standing, arm up).",
    )
    foot_span: float = Field(0.75, gt=0.0, description="Cheap reach filter: feet at most this x height apart.")
    heuristic_weight: float = Field(
        1.0,
        ge=0.0,
        description="Weight of the height-to-go heuristic (0: none).",
    )
    timing: TimingConfig = Field(default_factory=_cheap_timing, description="Timing solver of each move's cost.")
    trajectory: TrajectoryConfig = Field(default_factory=_cheap_path, description="Path of each move priced.")
