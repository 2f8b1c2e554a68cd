"""The moves between contact-set states: one limb changes hold, leaves its hold, or a hand matches onto
the other hand's hold; a foot may go onto a hand hold hooked (a heel hook) or standing; and the dynos
of ``pipeline.beta._dyno`` (a crouch, a flight, a catch: one move)."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

from pipeline.beta._config import BetaConfig
from pipeline.beta._dyno import dynos
from pipeline.beta._state import FEET, FOOT_ONLY, HANDS, BetaState, reach_ok
from pipeline.errors import ConfigError
from pipeline.route import LIMBS, Route

__all__ = ["BetaState", "goal_reached", "neighbours", "reach_ok", "start_state", "top_holds"]


def start_state(route: Route) -> BetaState:
    """The route's first contact set: where the climb starts."""
    return BetaState.of(route.contact_sets[0])


def top_holds(route: Route, top: str | None = None) -> tuple[str, str]:
    """The holds both hands must end on: ``top`` for both (a match), else the hands of the last set with
    both hands on holds (a climb seen in video goes on after the top: the climber lets go and drops)."""
    if top is not None:
        if top not in {h.id for h in route.holds}:
            raise ConfigError(f"top hold {top!r} is not a hold of {route.name!r}; use one of its hold ids")
        return (top, top)
    last = next((cs for cs in reversed(route.contact_sets) if cs.RH is not None and cs.LH is not None), None)
    if last is None:
        raise ConfigError(f"{route.name!r}: no contact set has both hands on holds, so none names a top; "
                          "give --top HOLD_ID")  # fmt: skip
    return (last.RH, last.LH)


def goal_reached(state: BetaState, top: tuple[str, str]) -> bool:
    """Both hands on the top holds, in either order (feet anywhere)."""
    return None not in state.holds[2:] and sorted(state.holds[2:]) == sorted(top)


def neighbours(state: BetaState, route: Route, config: BetaConfig) -> Iterator[BetaState]:
    """Every state one move from ``state`` that passes the cheap filters (``reach_ok``, min contacts): the
    one-limb moves, then the dynos (whose catch has the two hands alone on holds)."""
    types = {h.id: h.type for h in route.holds}
    positions = {h.id: np.asarray(h.position, float) for h in route.holds}
    height = route.climber.height_m
    for i in range(4):
        for hold in _targets(state, i, types):
            holds = list(state.holds)
            holds[i] = hold
            kept = tuple(f for f in state.hooks if LIMBS.index(f) != i)
            variants = [kept]
            if i in FEET and hold is not None and types[hold] not in FOOT_ONLY:
                variants.append(tuple(sorted((*kept, LIMBS[i]))))  # a foot on a hand hold may hook it
            for hooks in variants:
                new = BetaState(tuple(holds), hooks)
                if new.n_contacts >= config.min_contacts and reach_ok(new, positions, height, config):
                    yield new
    yield from dynos(state, route, config)


def _targets(state: BetaState, i: int, types: dict[str, str]) -> list[str | None]:
    """Holds limb ``i`` may go to: any other hold it may use, or none (it lets go)."""
    current = state.holds[i]
    others = {h for j, h in enumerate(state.holds) if j != i and h is not None}
    hand = i in HANDS
    mate = state.holds[5 - i] if hand else state.holds[1 - i]  # RH<->LH are 2<->3, RF<->LF 0<->1
    out: list[str | None] = [] if current is None else [None]
    for hold, kind in types.items():
        if hold == current or (hand and kind in FOOT_ONLY):
            continue
        if hold in others and hold != mate:
            continue  # a hand and a foot never share a hold; only the two hands (or feet) match
        out.append(hold)
    return out
