"""The climb proper: the contact sets seen in video between getting onto the wall and leaving it.

Video contact sets include the approach (a foot stepping onto a hold while the climber still stands
on the ground) and the drop-off (the climber lets go and lands, or someone else climbs the low
holds). The motion synthesis (ch. 4) takes every set as a route move, so those are left out here;
the contacts artefact keeps them (it is the observation). Rules: :class:`ClimbConfig`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipeline.errors import InputError
from pipeline.keyposes._config import ClimbConfig
from pipeline.route import LIMBS, Route

__all__ = ["ClimbSelection", "climb_start", "leaves_wall", "select_climb"]


@dataclass(frozen=True)
class ClimbSelection:
    """The climb proper of a route.

    Attributes
    ----------
    route : Route
        The kept sets ``first..last``, each named by its 1-based number in the full table.
    first, last : int
        0-based indices (inclusive) of the kept sets in the full route.
    n_sets : int
        Number of sets of the full route.
    left_out : tuple of (int, str)
        (0-based index, reason) of every set left out.
    """

    route: Route
    first: int
    last: int
    n_sets: int
    left_out: tuple[tuple[int, str], ...]

    def to_json(self) -> dict:
        """``climb.json``: sets numbered 1-based as in the report."""
        return {
            "format": "climbtime.climb/1",
            "n_sets": self.n_sets,
            "first": self.first + 1,
            "last": self.last + 1,
            "left_out": [{"set": k + 1, "reason": r} for k, r in self.left_out],
        }


def _on(route: Route, k: int) -> tuple[int, int]:
    """(hands, feet) on holds in set ``k``."""
    holds = route.contact_sets[k].holds()
    return (
        sum(h is not None for h, limb in zip(holds, LIMBS, strict=True) if limb.endswith("H")),
        sum(h is not None for h, limb in zip(holds, LIMBS, strict=True) if limb.endswith("F")),
    )


def climb_start(route: Route, config: ClimbConfig) -> int | None:
    """0-based index of the first set with ``start_hands`` hands and ``start_feet`` feet on holds (None: none)."""
    for k in range(route.n_keys):
        hands, feet = _on(route, k)
        if hands >= config.start_hands and feet >= config.start_feet:
            return k
    return None


def leaves_wall(route: Route, k: int, config: ClimbConfig) -> str | None:
    """Why move ``k -> k+1`` is the climber leaving the wall, or None when it is a climbing move."""
    a, b = route.contact_sets[k], route.contact_sets[k + 1]
    changed = sum(x != y for x, y in zip(a.holds(), b.holds(), strict=True))
    if changed < config.end_changed_limbs:
        return None
    drop = _top(route, k) - _top(route, k + 1)
    if drop >= config.end_drop_m:
        return f"move {k + 1}→{k + 2} changes {changed} limbs and lowers the highest contact by {drop:.2f} m"
    gap = None if a.t_end is None or b.t_start is None else b.t_start - a.t_end
    if config.end_gap_s is not None and gap is not None and gap >= config.end_gap_s:
        return f"move {k + 1}→{k + 2} changes {changed} limbs after {gap:.2f} s without a contact set"
    return None


def _top(route: Route, k: int) -> float:
    """Height of the highest hold in contact in set ``k``, m (-inf: no contact)."""
    y = route.set_positions(k)[:, 1]
    return float(np.nanmax(y)) if np.isfinite(y).any() else -np.inf


def select_climb(route: Route, config: ClimbConfig) -> ClimbSelection:
    """The climb proper of ``route`` (all of it when ``config.select`` is False).

    Raises
    ------
    InputError
        No set meets the start rule, or fewer than 2 sets are left; the message says which rule and
        which ``keyposes.climb`` setting to change.
    """
    n = route.n_keys
    if not config.select:
        return ClimbSelection(route, 0, n - 1, n, ())
    first = climb_start(route, config)
    if first is None:
        raise InputError(
            f"contact sets: none of the {n} sets has {_limbs(config)} on holds, so the climb never starts "
            "(keyposes.climb.start_hands/start_feet); lower them, or set keyposes.climb.select: false "
            "to take every set as a move"
        )
    last, why = first, None
    while last + 1 < n and (why := leaves_wall(route, last, config)) is None:
        last += 1
    if last == first:
        raise InputError(
            f"contact sets: the climb starts and ends at set {first + 1} ({why or 'the last set'}): one set "
            "is no climb; raise keyposes.climb.end_drop_m / end_changed_limbs, or set keyposes.climb.select: false"
        )
    before = f"before the start (set {first + 1}: the first with {_limbs(config)} on holds)"
    reasons = [(k, before) for k in range(first)] + [
        (k, f"after the climber left the wall ({why})") for k in range(last + 1, n)
    ]
    return ClimbSelection(_kept(route, first, last), first, last, n, tuple(reasons))


def _limbs(config: ClimbConfig) -> str:
    hands, feet = config.start_hands, config.start_feet
    return f"{hands} hand{'s' * (hands != 1)} and {feet} {'foot' if feet == 1 else 'feet'}"


def _kept(route: Route, first: int, last: int) -> Route:
    """Sets ``first..last`` named by their number; holds only the left-out sets touched are dropped."""
    sets = route.contact_sets
    kept = {h for cs in sets[first : last + 1] for h in cs.holds()}
    off = {h for cs in sets[:first] + sets[last + 1 :] for h in cs.holds()} - kept
    named = tuple(
        cs.model_copy(update={"name": cs.name or str(k + 1)}) for k, cs in enumerate(sets) if first <= k <= last
    )
    return route.model_copy(update={"contact_sets": named, "holds": tuple(h for h in route.holds if h.id not in off)})
