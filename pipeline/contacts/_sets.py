"""Ordered contact sets with start and end times (thesis fig. 2.21b) from per-limb contacts.

A contact set is a period during which no limb is moving between holds: a limb that is free
between two of its contacts is making a move, and those frames belong to no set. A limb free
before its first contact or after its last one (or never on the wall) is ``None`` in the sets.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["ContactSetRow", "contact_sets"]


@dataclass(frozen=True)
class ContactSetRow:
    """One set: hold index per limb (RF, LF, RH, LH; −1 = none), frames and times (s)."""

    holds: tuple[int, ...]
    first: int
    last: int
    t_start: float
    t_end: float


def contact_sets(t: np.ndarray, hold_per_frame: np.ndarray, *, min_set_s: float = 0.0) -> list[ContactSetRow]:
    """Sets from ``hold_per_frame`` (N, 4) int (−1 = free), in time order.

    Frames where a limb is between two contacts (free after one, before another) belong to no set.
    Consecutive sets with the same holds are merged (a limb re-gripping the same hold is no move).
    """
    in_transit = np.zeros(hold_per_frame.shape, bool)
    for j in range(hold_per_frame.shape[1]):
        in_transit[:, j] = _between_contacts(hold_per_frame[:, j] >= 0)
    stable = ~in_transit.any(axis=1)
    rows: list[ContactSetRow] = []
    for first, last in _runs(stable, hold_per_frame):
        state = tuple(int(h) for h in hold_per_frame[first])
        if rows and rows[-1].holds == state:
            prev = rows.pop()
            first = prev.first
        rows.append(ContactSetRow(state, first, last, float(t[first]), float(t[last])))
    return [r for r in rows if r.t_end - r.t_start >= min_set_s]


def _between_contacts(on: np.ndarray) -> np.ndarray:
    idx = np.flatnonzero(on)
    out = np.zeros_like(on)
    if idx.size:
        out[idx[0] : idx[-1] + 1] = ~on[idx[0] : idx[-1] + 1]
    return out


def _runs(stable: np.ndarray, holds: np.ndarray) -> list[tuple[int, int]]:
    runs, k, n = [], 0, len(stable)
    while k < n:
        if not stable[k]:
            k += 1
            continue
        j = k
        while j + 1 < n and stable[j + 1] and np.array_equal(holds[j + 1], holds[k]):
            j += 1
        runs.append((k, j))
        k = j + 1
    return runs
