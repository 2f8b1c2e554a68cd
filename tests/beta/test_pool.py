"""Moves priced on Dask workers (``pipeline.beta._pool``) cost what they cost priced here."""

from __future__ import annotations

from pathlib import Path

import pytest

from pipeline.beta import BetaConfig, MoveEvaluator, neighbours, start_state
from pipeline.beta._pool import PricingPool, price_on_worker
from pipeline.route import load_route

ROUTES = Path(__file__).parents[2] / "fixtures" / "routes"


@pytest.fixture(scope="module")
def route():
    return load_route(ROUTES / "boulder_deadpoint.yaml")


def _pairs(route, n):
    start = start_state(route)
    return [(start, b) for b in list(neighbours(start, route, BetaConfig()))[:n]]


def test_a_worker_prices_a_move_as_the_search_does(route):
    config = BetaConfig()
    here = MoveEvaluator(route, config)
    args = (route.model_dump_json(), config.model_dump_json(), here.keyposes.model_dump_json())
    for (a, b), (ok, cost) in zip(_pairs(route, 3), price_on_worker(_pairs(route, 3), *args), strict=True):
        assert ok == here.feasible(b)
        assert cost == (here.move(a, b) if ok else None)


def test_prefetch_on_a_local_cluster_fills_the_caches(route):
    from pipeline.batch._cluster import open_client

    config = BetaConfig()
    ev, serial = MoveEvaluator(route, config), MoveEvaluator(route, config)
    pairs = _pairs(route, 4)
    with open_client(workers=2) as client:
        PricingPool(client, ev, size=2).prefetch(pairs)
    assert ev.n_static == len(pairs) and all(ev.has_priced(a, b) for a, b in pairs)
    n = ev.n_moves
    for a, b in pairs:  # answered from the caches, with the costs of the moves priced here
        assert ev.feasible(b) == serial.feasible(b)
        if serial.feasible(b):
            assert ev.move(a, b) == serial.move(a, b)
    assert ev.n_moves == n and ev.n_static == len(pairs)  # nothing priced again


def test_the_search_hands_the_pool_the_next_unpriced_moves_of_its_queue(route):
    from pipeline.beta import goal_reached, search_beta

    class Recorder:  # prices a batch here, in turn, and remembers it
        size = 3

        def __init__(self, ev):
            self.ev, self.batches = ev, []

        def prefetch(self, pairs):
            self.batches.append(list(pairs))
            for a, b in pairs:
                if self.ev.feasible(b):
                    self.ev.move(a, b)

    config = BetaConfig(candidates=1)
    ev = MoveEvaluator(route, config)
    pool = Recorder(ev)
    result = search_beta(route, start_state(route), ("h3", "h4"), config, ev, pool)
    assert goal_reached(result.states[-1], ("h3", "h4"))
    assert pool.batches and all(1 <= len(b) <= 3 for b in pool.batches)
    assert any(len(b) == 3 for b in pool.batches)  # the move popped and the next two in the queue
    assert all(len(set(b)) == len(b) for b in pool.batches)
