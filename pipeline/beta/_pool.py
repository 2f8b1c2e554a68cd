"""Pricing the search's moves on Dask workers (the batch cluster of ``pipeline.batch._cluster``).

The search pops a batch of unpriced moves off its queue at once (the most promising ones, in queue
order) and :meth:`PricingPool.prefetch` prices them side by side on the workers: each checks the new
set and optimises the move's timing with an evaluator of its own for the route (built once per
worker process and kept), and the answers fill the search's evaluator's caches, so the search then
goes on exactly as if it had priced them itself. Which moves are priced differs from a serial
search only in that a batch's later moves are priced before its first is seen.
"""

from __future__ import annotations

import hashlib
from collections.abc import Sequence
from dataclasses import dataclass

from pipeline.beta._moves import BetaState
from pipeline.beta._physics import MoveCost, MoveEvaluator

__all__ = ["PricingPool", "price_on_worker"]

#: One evaluator per route and settings in each worker process: its caches outlive a task.
_EVALUATORS: dict[str, MoveEvaluator] = {}


def price_on_worker(
    pairs: Sequence[tuple[BetaState, BetaState]], route_json: str, config_json: str, keyposes_json: str
) -> list[tuple[bool, MoveCost | None]]:
    """For each move (a, b): whether b is feasible and, if it is, the move's optimal cost (a Dask task)."""
    from pipeline.beta._config import BetaConfig
    from pipeline.keyposes import KeyposesConfig
    from pipeline.route import Route

    key = hashlib.sha256("\n".join((route_json, config_json, keyposes_json)).encode()).hexdigest()
    ev = _EVALUATORS.get(key)
    if ev is None:
        ev = MoveEvaluator(Route.model_validate_json(route_json), BetaConfig.model_validate_json(config_json),
                           keyposes=KeyposesConfig.model_validate_json(keyposes_json))  # fmt: skip
        _EVALUATORS[key] = ev
    out = []
    for a, b in pairs:
        ok = ev.feasible(b)
        out.append((ok, ev.move(a, b) if ok else None))
    return out


@dataclass
class PricingPool:
    """A Dask client pricing batches of moves into ``ev``'s caches; ``size`` moves at a time."""

    client: object
    ev: MoveEvaluator
    size: int

    def __post_init__(self) -> None:
        self._args = (
            self.ev.route.model_dump_json(),
            self.ev.config.model_dump_json(),
            self.ev.keyposes.model_dump_json(),
        )

    def prefetch(self, pairs: Sequence[tuple[BetaState, BetaState]]) -> None:
        """Price the moves of ``pairs`` not priced yet, one task each, and keep the answers in ``ev``."""
        todo = [(a, b) for a, b in dict.fromkeys(pairs) if not self.ev.has_priced(a, b)]
        if len(todo) < 2:
            return  # one move is priced where it is needed, without a round trip
        futures = [self.client.submit(price_on_worker, [p], *self._args, pure=False) for p in todo]
        for (a, b), answer in zip(todo, self.client.gather(futures), strict=True):
            ok, cost = answer[0]
            self.ev.learn(a, b, ok, cost)
