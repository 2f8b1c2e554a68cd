"""Contact-set states and the moves between them: one limb changes hold, leaves its hold, or a hand
matches onto the other hand's hold; a foot may go onto a hand hold hooked (a heel hook) or standing."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from pipeline.beta._config import BetaConfig
from pipeline.errors import ConfigError
from pipeline.route import LIMBS, ContactSet, Route

__all__ = ["BetaState", "goal_reached", "neighbours", "reach_ok", "start_state", "top_holds"]

_FOOT_ONLY = ("foothold", "smear")
_FEET = (0, 1)
_HANDS = (2, 3)


@dataclass(frozen=True, order=True)
class BetaState:
    """One contact set of the search: the hold per limb (RF, LF, RH, LH; None = free) and the hooked feet."""

    holds: tuple[str | None, str | None, str | None, str | None]
    hooks: tuple[str, ...] = ()
    com: tuple[float, float, float] | None = None  # a route's CoM hint (its flights); the search sets none

    @classmethod
    def of(cls, cs: ContactSet) -> BetaState:
        """A route's contact set as a state (its hooks and CoM hint kept)."""
        return cls(cs.holds(), tuple(cs.hooks), None if cs.com is None else tuple(cs.com))

    def contact_set(self) -> ContactSet:
        """This state as a route contact set."""
        return ContactSet(**dict(zip(LIMBS, self.holds, strict=True)), hooks=self.hooks, com=self.com)

    @property
    def n_contacts(self) -> int:
        return sum(h is not None for h in self.holds)

    def describe(self) -> str:
        """e.g. ``RF f1, LF f3, RH -, LH h2 (hook RF)``."""
        text = ", ".join(f"{limb} {h or '-'}" for limb, h in zip(LIMBS, self.holds, strict=True))
        return text + (f" (hook {', '.join(self.hooks)})" if self.hooks else "")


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
    """Every state one move from ``state`` that passes the cheap filters (``reach_ok``, min contacts)."""
    types = {h.id: h.type for h in route.holds}
    positions = {h.id: np.asarray(h.position, float) for h in route.holds}
    height = route.climber.height_m
    for i in range(4):
        for hold in _targets(state, i, types):
            holds = list(state.holds)
            holds[i] = hold
            kept = tuple(f for f in state.hooks if LIMBS.index(f) != i)
            variants = [kept]
            if i in _FEET and hold is not None and types[hold] not in _FOOT_ONLY:
                variants.append(tuple(sorted((*kept, LIMBS[i]))))  # a foot on a hand hold may hook it
            for hooks in variants:
                new = BetaState(tuple(holds), hooks)
                if new.n_contacts >= config.min_contacts and reach_ok(new, positions, height, config):
                    yield new


def _targets(state: BetaState, i: int, types: dict[str, str]) -> list[str | None]:
    """Holds limb ``i`` may go to: any other hold it may use, or none (it lets go)."""
    current = state.holds[i]
    others = {h for j, h in enumerate(state.holds) if j != i and h is not None}
    hand = i in _HANDS
    mate = state.holds[5 - i] if hand else state.holds[1 - i]  # RH<->LH are 2<->3, RF<->LF 0<->1
    out: list[str | None] = [] if current is None else [None]
    for hold, kind in types.items():
        if hold == current or (hand and kind in _FOOT_ONLY):
            continue
        if hold in others and hold != mate:
            continue  # a hand and a foot never share a hold; only the two hands (or feet) match
        out.append(hold)
    return out


def reach_ok(state: BetaState, positions: dict[str, np.ndarray], height_m: float, config: BetaConfig) -> bool:
    """Cheap reach filter before the IK: every pair of limbs on holds within its span (x climber height)."""
    on = [(i, positions[h]) for i, h in enumerate(state.holds) if h is not None]
    for a in range(len(on)):
        for b in range(a + 1, len(on)):
            (i, p), (j, r) = on[a], on[b]
            hands = (i in _HANDS) + (j in _HANDS)
            span = (config.foot_span, config.hand_foot_span, config.hand_span)[hands]
            if np.linalg.norm(p - r) > span * height_m:
                return False
    return True
