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

    budget_s: float = Field(
        240.0,
        gt=0.0,
        description="Budget of the search, CPU seconds of its process (a loaded machine buys as much). The boulders "
        "end in 10-30 CPU s whatever the budget; from the start, the MoonBoard run's search reaches the top at 114 "
        "CPU s and vertical_44's at 137 (55, the budget before, reached neither).",
    )
    min_contacts: int = Field(
        3,
        ge=1,
        le=4,
        description="Limbs on holds in every contact set of a static move (a dyno's crouch, flight and catch "
        "are its own: pipeline.beta._dyno).",
    )
    dynos: bool = Field(
        True, description="Search dynamic moves too: a crouch, a flight and a catch with both hands, as one move."
    )
    dyno_span: float = Field(
        1.6,
        gt=0.0,
        description="A dyno's catch holds at most this x climber height from every hold of its launch (a static "
        "hand reaches hand_foot_span from a foot; the flight adds the CoM's rise).",
    )
    flight_fraction: float = Field(
        0.5,
        gt=0.0,
        lt=1.0,
        description="A dyno's flight set: its CoM this fraction of the way from the crouch's CoM to the catch's.",
    )
    hand_span: float = Field(
        1.05, gt=0.0, description="Cheap reach filter: hands at most this x climber height apart (arm span ~ height)."
    )
    hand_foot_span: float = Field(
        # the body model's hand-to-foot chain (through the pelvis), stretched straight, is 1.418 x its
        # height; vertical_44's own beta stretches to 1.376 (6 of its 44 sets are past 1.3)
        1.42,
        gt=0.0,
        description="Cheap reach filter: a hand at most this x climber height from a foot (standing, arm up).",
    )
    foot_span: float = Field(0.75, gt=0.0, description="Cheap reach filter: feet at most this x height apart.")
    heuristic_weight: float = Field(
        1.0,
        ge=0.0,
        description="Weight of the height-to-go heuristic (0: none).",
    )
    segment_heuristic_weight: float = Field(
        1.0,
        ge=0.0,
        description="Weight of the heuristic when the route is searched in segments (whose rates are a quantile of the "
        "moves priced: segment_rate_quantile).",
    )
    foot_gap: float = Field(
        1.0,
        ge=0.0,
        description="The heuristic's feet: each foot has to rise to this x the climber's height below the top "
        "(without it a search on a tall route climbs the hands first and leaves the feet out of reach).",
    )
    candidates: int = Field(
        6,
        ge=1,
        description="Goals the search keeps (its cheapest sums of moves) to be re-ranked by the whole-route cost.",
    )
    candidate_slack: float = Field(
        0.25,
        ge=0.0,
        description="After the first goal, the search goes on while its best priority is within this fraction "
        "above the cheapest goal's sum of moves (goals dearer than that are not kept).",
    )
    candidate_time: float = Field(
        0.5,
        ge=0.0,
        description="After the first goal, the search looks for more candidates at most this fraction of the "
        "time the first took (0: it stops at the first goal).",
    )
    paths_per_set: int = Field(
        1,
        ge=1,
        description="Times one contact set may be expanded (1: plain A*, one path per set; more: other paths "
        "through the same sets become candidates too, at more moves priced).",
    )
    segment_m: float = Field(
        0.8,
        ge=0.0,
        description="A route whose top is more than 1.5x this above the start's lower hand is searched in "
        "segments of this much hand rise, m (0: one search to the top).",
    )
    segment_rate_quantile: float = Field(
        0.5,
        ge=0.0,
        le=1.0,
        description="In segments, the heuristic's cost per metre and an unpriced move's cost are this quantile of "
        "the moves priced so far, not their lowest (0): a calibrated estimate, so that a segment's search goes up "
        "instead of pricing most moves out of every set it expands.",
    )
    segment_ends: int = Field(
        3,
        ge=1,
        description="Ends kept per segment (its cheapest goals): the next segment starts from all of them at their "
        "costs, so an end from which the route does not go on is left for another (1: the cheapest end only).",
    )
    segment_feet_below: float | None = Field(
        1.0,
        ge=0.0,
        description="A segment's end also has both feet on holds at most this x the climber's height below the "
        "segment's height (None: feet anywhere).",
    )
    timing: TimingConfig = Field(default_factory=_cheap_timing, description="Timing solver of each move's cost.")
    trajectory: TrajectoryConfig = Field(default_factory=_cheap_path, description="Path of each move priced.")
