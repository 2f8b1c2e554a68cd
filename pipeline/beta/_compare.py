"""The beta found against a given sequence (the route's own, or a run's observed beta): per move,
what changes, its optimal cost and time; where the two part; each optimised whole in one go."""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass

from pipeline.beta._moves import BetaState, goal_reached
from pipeline.beta._physics import MoveCost, MoveEvaluator
from pipeline.beta._search import Candidate
from pipeline.route import LIMBS

__all__ = ["Comparison", "SequenceCost", "compare", "move_label", "rerank", "sequence_cost"]


@dataclass(frozen=True)
class SequenceCost:
    """A sequence of sets with the optimal cost of each move (None: out of reach), of the whole, and of
    the whole up to the first set with both hands on the top (``to_top``; the whole when it ends there)."""

    states: tuple[BetaState, ...]
    moves: tuple[MoveCost | None, ...]
    whole: MoveCost | None
    to_top: MoveCost | None = None

    @property
    def total_cost(self) -> float:
        """Sum of the two-set move costs (inf if one is out of reach): the search's objective."""
        return self.cost_of(len(self.moves))

    @property
    def optimal_cost(self) -> float:
        """The total optimal cost: the sequence up to the top optimised whole in one go (inf: out of reach)."""
        return float("inf") if self.to_top is None else self.to_top.cost

    def cost_of(self, n_moves: int) -> float:
        """Sum of the costs of the first ``n_moves`` moves (inf if one is out of reach)."""
        head = self.moves[:n_moves]
        return float("inf") if None in head else float(sum(m.cost for m in head))

    def moves_to(self, top: tuple[str, str]) -> int | None:
        """Moves until both hands are first on ``top`` (None: never): a route's own beta may go on
        after it (feet back on), where the search stops."""
        return next((k for k, s in enumerate(self.states) if goal_reached(s, top)), None)


@dataclass(frozen=True)
class Comparison:
    found: SequenceCost
    given: SequenceCost
    part_at: int | None  # first move (0-based) where the two sequences differ; None: identical

    def rows(self) -> list[dict]:
        """One row per move index: each sequence's move label, cost and time (None past its end)."""
        out = []
        for k in range(max(len(self.found.moves), len(self.given.moves))):
            row = {"move": k + 1}
            for key, seq in (("found", self.found), ("given", self.given)):
                have = k < len(seq.moves)
                m = seq.moves[k] if have else None
                row[f"{key}_move"] = move_label(seq.states[k], seq.states[k + 1]) if have else None
                row[f"{key}_cost"] = m.cost if m else None
                row[f"{key}_T_s"] = m.T if m else None
            out.append(row)
        return out


def move_label(a: BetaState, b: BetaState) -> str:
    """What changes between two sets, e.g. ``RH h1->h4``, ``RF f1->air`` or, for a dyno (a crouch and a
    flight on the way), ``dyno: RF f3->air, LF f2->air, RH h1->top, LH h2->top``."""
    parts = []
    for limb, x, y in zip(LIMBS, a.holds, b.holds, strict=True):
        if x != y:
            hook = " (hook)" if limb in b.hooks and limb not in a.hooks else ""
            parts.append(f"{limb} {x or 'air'}->{y or 'air'}{hook}")
    return ("dyno: " if b.via else "") + (", ".join(parts) or "hooks only")


def sequence_cost(states: tuple[BetaState, ...], ev: MoveEvaluator, *, whole: bool = True,
                  top: tuple[str, str] | None = None) -> SequenceCost:  # fmt: skip
    """Each move's optimal cost (cached in ``ev``) and, if ``whole``, the whole sequence optimised at once
    with the route's own timing settings and the default path (as ``climbtime optimize`` does), and the
    same up to the first set with both hands on ``top`` when the sequence goes on after it."""
    moves = tuple(ev.move(a, b) for a, b in itertools.pairwise(states))
    if not whole:
        return SequenceCost(tuple(states), moves, None, None)
    total = ev.whole(states)
    upto = None if top is None else SequenceCost(tuple(states), moves, None).moves_to(top)
    to_top = ev.whole(states[: upto + 1]) if upto is not None and 0 < upto < len(states) - 1 else total
    return SequenceCost(tuple(states), moves, total, to_top)


def rerank(candidates: Sequence[Candidate], ev: MoveEvaluator) -> list[tuple[Candidate, MoveCost | None]]:
    """The candidates with their whole-route optimal cost, cheapest first (out of reach last; ties keep
    the search's order): the search's sum of moves priced apart is a proxy, this is what is compared."""
    priced = [(c, ev.whole(c.states)) for c in candidates]
    return sorted(priced, key=lambda cw: math.inf if cw[1] is None else cw[1].cost)  # a stable sort keeps ties


def compare(found: tuple[BetaState, ...], given: tuple[BetaState, ...], ev: MoveEvaluator,
            top: tuple[str, str] | None = None) -> Comparison:  # fmt: skip
    """Both sequences priced with the same evaluator (the same cost function)."""
    part = next((k for k, (a, b) in enumerate(zip(found[1:], given[1:], strict=False)) if a != b), None)
    if part is None and len(found) != len(given):
        part = min(len(found), len(given)) - 1
    return Comparison(sequence_cost(found, ev, top=top), sequence_cost(given, ev, top=top), part)
