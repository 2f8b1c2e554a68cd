"""One contact set of the beta search (``BetaState``) and the cheap reach filter on it."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from pipeline.beta._config import BetaConfig
from pipeline.route import LIMBS, ContactSet

__all__ = ["FEET", "FOOT_ONLY", "HANDS", "BetaState", "reach_ok"]

FOOT_ONLY = ("foothold", "smear")  # hold types a hand never takes
FEET = (0, 1)  # RF, LF in LIMBS
HANDS = (2, 3)  # RH, LH


@dataclass(frozen=True, order=True)
class BetaState:
    """One contact set of the search: the hold per limb (RF, LF, RH, LH; None = free) and the hooked feet.

    ``via``: the sets a dynamic move passes through on its way into this one (a dyno's crouch and
    flight, ``pipeline.beta._dyno``): they are part of the move, so of the state (a set reached by a
    dyno is not the same search state as the set reached by a static move), and a route through the
    state goes through them first (``sets``)."""

    holds: tuple[str | None, str | None, str | None, str | None]
    hooks: tuple[str, ...] = ()
    com: tuple[float, float, float] | None = None  # a CoM hint: a route's flights, a dyno's flight
    via: tuple[BetaState, ...] = ()

    @classmethod
    def of(cls, cs: ContactSet) -> BetaState:
        """A route's contact set as a state (its hooks and CoM hint kept)."""
        return cls(cs.holds(), tuple(cs.hooks), None if cs.com is None else tuple(cs.com))

    @property
    def bare(self) -> BetaState:
        """This set without the way into it (its ``via``): what its static check and its keypose see."""
        return replace(self, via=()) if self.via else self

    def sets(self) -> tuple[BetaState, ...]:
        """The sets a route passes through into this state and on it: its ``via``, then itself."""
        return (*self.via, self.bare)

    def contact_set(self) -> ContactSet:
        """This state as a route contact set (without its ``via``)."""
        return ContactSet(**dict(zip(LIMBS, self.holds, strict=True)), hooks=self.hooks, com=self.com)

    @property
    def n_contacts(self) -> int:
        return sum(h is not None for h in self.holds)

    def describe(self) -> str:
        """e.g. ``RF f1, LF f3, RH -, LH h2 (hook RF)``; a set reached by a dyno says so."""
        text = ", ".join(f"{limb} {h or '-'}" for limb, h in zip(LIMBS, self.holds, strict=True))
        text += f" (hook {', '.join(self.hooks)})" if self.hooks else ""
        return text + (f" (by a dyno: {', '.join(_kind(s) for s in self.via)})" if self.via else "")


def _kind(state: BetaState) -> str:
    return "flight" if state.n_contacts == 0 else "crouch"


def reach_ok(state: BetaState, positions: dict[str, np.ndarray], height_m: float, config: BetaConfig) -> bool:
    """Cheap reach filter before the IK: every pair of limbs on holds within its span (x climber height)."""
    on = [(i, positions[h]) for i, h in enumerate(state.holds) if h is not None]
    for a in range(len(on)):
        for b in range(a + 1, len(on)):
            (i, p), (j, r) = on[a], on[b]
            hands = (i in HANDS) + (j in HANDS)
            span = (config.foot_span, config.hand_foot_span, config.hand_span)[hands]
            if np.linalg.norm(p - r) > span * height_m:
                return False
    return True
