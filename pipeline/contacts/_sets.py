"""Ordered contact sets with start and end times (thesis fig. 2.21b) from per-limb contacts.

A limb that is free between two of its contacts is making a move; while any limb moves there is
no set. A limb free before its first contact or after its last one (or never on the wall) is
``None`` in the sets, and its arrival or departure starts a new set.

When one limb lands just as another lifts (their moves overlap by at most ``overlap_s``, within
the timing noise), the set between them is kept with zero duration, at the midpoint: climbers
chain moves like that, and fig. 2.21b lists such sets. Moves that overlap more are simultaneous
(a dyno, a jump to match): no set between them.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import pairwise

import numpy as np

from pipeline.contacts._intervals import Interval

__all__ = ["ContactSetRow", "contact_sets"]


@dataclass(frozen=True)
class ContactSetRow:
    """One set: hold index per limb (RF, LF, RH, LH; −1 = none) and its start and end times (s)."""

    holds: tuple[int, ...]
    t_start: float
    t_end: float


def contact_sets(
    intervals: list[Interval], hold_of: np.ndarray, *, t_range: tuple[float, float], overlap_s: float = 0.0,
    min_set_s: float = 0.0,
) -> list[ContactSetRow]:  # fmt: skip
    """Sets from ``intervals`` (any limb order) with hold indices ``hold_of``, within ``t_range`` (s).

    Consecutive sets with the same holds are merged (a limb re-gripping the same hold is no move).
    """
    spans = [[iv.limb, iv.t_start, iv.t_end, int(h)] for iv, h in zip(intervals, hold_of, strict=True)]
    moves = _touching(sorted(_moves(spans)), spans, overlap_s)
    rows: list[ContactSetRow] = []
    for start, end in _stable(moves, t_range):
        for a, b in _split(start, end, spans):
            state = _state(spans, a, b)
            if rows and rows[-1].holds == state:
                a = rows.pop().t_start
            rows.append(ContactSetRow(state, a, b))
    return [r for r in rows if r.t_end - r.t_start >= min_set_s]


def _moves(spans: list[list]) -> list[list]:
    """[lift, land, from span, to span] of every move: the gap between two consecutive contacts of a limb."""
    moves = []
    for limb in range(4):
        own = sorted((k for k, s in enumerate(spans) if s[0] == limb), key=lambda k: spans[k][1])
        moves += [[spans[a][2], spans[b][1], a, b] for a, b in pairwise(own)]
    return moves


def _touching(moves: list[list], spans: list[list], overlap_s: float) -> list[list]:
    """Moves overlapping by ≤ ``overlap_s`` are cut at the middle of the overlap, so they touch
    (the landing and the lift-off contacts move with them)."""
    for m0, m1 in pairwise(moves):
        if m0[0] <= m1[0] < m0[1] <= m1[0] + overlap_s:
            m0[1] = m1[0] = spans[m0[3]][1] = spans[m1[2]][2] = 0.5 * (m0[1] + m1[0])
    return moves


def _stable(moves: list[list[float]], t_range: tuple[float, float]) -> list[tuple[float, float]]:
    """Periods during which no limb moves (possibly of zero length, between touching moves)."""
    periods, cursor = [], t_range[0]
    for lift, land, *_ in moves:
        if lift >= cursor:
            periods.append((cursor, lift))
        cursor = max(cursor, land)
    if cursor <= t_range[1]:
        periods.append((cursor, t_range[1]))
    return periods


def _split(start: float, end: float, spans: list[list]) -> list[tuple[float, float]]:
    """A stable period cut where a limb arrives from or leaves to nowhere (first / last contacts)."""
    cuts = sorted({x for s in spans for x in (s[1], s[2]) if start < x < end})
    edges = [start, *cuts, end]
    return list(pairwise(edges)) if len(edges) > 2 or start < end else [(start, end)]


def _state(spans: list[list], a: float, b: float) -> tuple[int, ...]:
    """Hold per limb during [a, b] (at its middle; at a instant, contacts touching it)."""
    mid = 0.5 * (a + b)
    state = [-1] * 4
    for limb, t0, t1, h in spans:
        if t0 <= mid <= t1:
            state[limb] = h
    return tuple(state)
