"""Beta search: the cheapest sequence of contact sets from a route's start holds to its top (issue 22)."""

from pipeline.beta._config import BetaConfig
from pipeline.beta._find import BetaFound, find_beta
from pipeline.beta._moves import BetaState, goal_reached, neighbours, start_state, top_holds
from pipeline.beta._physics import MoveEvaluator
from pipeline.beta._search import BetaResult, Candidate, search_beta
from pipeline.beta._stage import stages_with_beta

__all__ = [
    "BetaConfig",
    "BetaFound",
    "BetaResult",
    "BetaState",
    "Candidate",
    "MoveEvaluator",
    "find_beta",
    "goal_reached",
    "neighbours",
    "search_beta",
    "stages_with_beta",
    "start_state",
    "top_holds",
]
