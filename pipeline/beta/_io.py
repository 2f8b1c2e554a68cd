"""The beta as files: ``beta.yaml`` (a route of the chosen sets, loadable by ``climbtime optimize``)
and ``beta.json`` (the search, per-move costs and the comparison)."""

from __future__ import annotations

import json
from pathlib import Path

import yaml

from pipeline.beta._compare import SequenceCost
from pipeline.beta._find import BetaFound
from pipeline.beta._physics import route_of
from pipeline.beta._state import BetaState
from pipeline.route import Route

__all__ = ["load_beta_route", "write_beta"]


def load_beta_route(path: Path) -> tuple[Route, bool]:
    """The route to search: a ``route.yaml``, or a run folder's climb (``RUN/keyposes/route.json``:
    the holds and contact sets found in its video). Also returns whether it came from video."""
    from pipeline.errors import InputError
    from pipeline.route import load_route

    path = Path(path)
    if not path.is_dir():
        return load_route(path), False
    found = path / "keyposes" / "route.json"
    if not found.is_file():
        raise InputError(
            f"{path}: a folder but no keyposes/route.json in it; give a route.yaml or a run folder "
            "whose keyposes stage has run (climbtime run ... or climbtime stage keyposes --run RUN)"
        )
    return Route.model_validate_json(found.read_text()), True


def write_beta(route: Route, found: BetaFound, top: tuple[str, str], out: Path) -> dict:
    """Write ``beta.yaml`` (the cheapest candidate by whole-route cost) and ``beta.json`` into ``out``;
    return the summary written to ``beta.json``."""
    out.mkdir(parents=True, exist_ok=True)
    result, comparison = found.result, found.comparison
    beta = route_of(route, comparison.found.states).model_copy(update={"name": f"{route.name} (cheapest beta found)"})
    data = beta.model_dump(mode="json", exclude_defaults=True)
    data["contact_sets"] = [_set(cs) for cs in data["contact_sets"]]
    (out / "beta.yaml").write_text(yaml.safe_dump(data, sort_keys=False))
    summary = {
        "format": "climbtime.beta/3",
        "route": route.name,
        "search": {
            "clock": "CPU seconds of the search's process (the budget too), but wall_s",
            "cpu_s": result.cpu_s,
            "wall_s": result.wall_s,
            "rerank_s": found.rerank_s,
            "compare_s": found.compare_s,
            "first_goal_s": result.first_goal_s,
            "best_goal_s": result.best_goal_s,
            "moves_priced": result.n_moves_priced,
            "sets_checked": result.n_states_checked,
            "sets_expanded": result.n_expanded,
            "segments": result.segments,
            "within_budget": result.within_budget,
            "mode": found.mode,
            "free_search_failed": found.free_failed or None,
        },
        "objective": "optimal_cost: the sequence up to the first set with both hands on the top, optimised whole "
        "in one go (the route's timing settings, the default path); the search ranks by the sum of its moves "
        "priced apart and its candidates are re-ranked by optimal_cost",
        "top": list(top),
        "candidates": [
            {"moves": len(c.moves), "sum_of_move_costs": c.total_cost, "optimal_cost": None if w is None else w.cost}
            for c, w in found.ranked
        ],
        "found": _seq(comparison.found, top),
        "given": _seq(comparison.given, top),
        "part_at_move": None if comparison.part_at is None else comparison.part_at + 1,
        "moves": comparison.rows(),
    }
    (out / "beta.json").write_text(json.dumps(summary, indent=1) + "\n")
    return summary


def _set(cs: dict) -> dict:
    """A contact set as route.yaml writes it: all four limbs (null = free), hooks and a CoM hint (a dyno's
    flight) only when any."""
    return {limb: cs.get(limb) for limb in ("RF", "LF", "RH", "LH")} | {k: cs[k] for k in ("hooks", "com") if cs.get(k)}


def _finite(x: float) -> float | None:
    return x if x < float("inf") else None  # None: a move out of reach


def _flight(state: BetaState) -> list[float] | None:
    """The CoM hint (x, y, z, m) of the flight a dyno reaches ``state`` by (its ``via``), else None."""
    hints = [s.com for s in state.via if s.n_contacts == 0 and s.com is not None]
    return [float(x) for x in hints[-1]] if hints else None


def _seq(seq: SequenceCost, top: tuple[str, str]) -> dict:
    whole, to_top = seq.whole, seq.to_top
    n_top = seq.moves_to(top)
    return {
        "sets": [s.describe() for s in seq.states],
        "holds": [list(s.holds) for s in seq.states],
        "hooks": [list(s.hooks) for s in seq.states],
        "flights": [_flight(s) for s in seq.states],
        "sum_of_move_costs": _finite(seq.total_cost),
        "moves_to_top": n_top,
        "sum_of_move_costs_to_top": None if n_top is None else _finite(seq.cost_of(n_top)),
        "optimal_cost": to_top.cost if to_top else None,
        "optimal_T_s": to_top.T if to_top else None,
        "whole_route_cost": whole.cost if whole else None,
        "whole_route_T_s": whole.T if whole else None,
        "whole_route_move_durations_s": list(whole.durations) if whole else None,
    }
