"""``climbtime beta``: the cheapest sequence of moves found on a route's holds, against the route's own."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from pipeline.cli._console import console

__all__ = ["beta"]


def beta(
    route: Annotated[
        Path,
        typer.Argument(
            help="route.yaml, or a run folder (its climb: keyposes/route.json): the first set is the start, "
            "the last set's hands the top."
        ),
    ],
    out: Annotated[Path, typer.Option("--out", help="Output folder: beta.yaml, beta.json.")],
    top: Annotated[
        Optional[str], typer.Option("--top", help="Top hold id for both hands (default: last set's hands).")
    ] = None,
    budget_s: Annotated[float, typer.Option("--budget", help="Search time budget, s.")] = 55.0,
) -> None:
    """Search the cheapest beta of ROUTE (A* over contact sets, each move priced by its optimal timing) and
    compare it with ROUTE's own (a run's: the beta observed in its video)."""
    from pipeline.beta import BetaConfig, BetaState, MoveEvaluator, search_beta, start_state, top_holds
    from pipeline.beta._compare import compare
    from pipeline.beta._io import load_beta_route, write_beta
    from pipeline.errors import InputError
    from pipeline.keyposes import KeyposesConfig
    from pipeline.runner import output_folder

    if budget_s <= 0:
        raise InputError(f"--budget must be positive seconds, got {budget_s}")
    r, from_video = load_beta_route(route)
    config = BetaConfig(budget_s=budget_s)
    keyposes = KeyposesConfig()
    # Holds found in video carry the contacts stage's error: a hold counts as reached as the keyposes
    # stage counts it for video sets (video_reach_tol_m), or the observed beta itself is "out of reach".
    ev = MoveEvaluator(r, config, keyposes=keyposes.model_copy(update={"reach_tol_m": keyposes.video_reach_tol_m})
                       if from_video else keyposes)  # fmt: skip
    goal = top_holds(r, top)
    with console.status(f"searching ({budget_s:.0f} s budget)..."):
        result = search_beta(r, start_state(r), goal, config, ev)
    given = tuple(BetaState.of(cs) for cs in r.contact_sets)
    with console.status("pricing the route's own sequence and both routes whole..."):
        comparison = compare(result.states, given, ev)
    summary = write_beta(r, result, comparison, goal, output_folder(out))
    _print(summary)
    console.print(f"-> {out / 'beta.yaml'}, {out / 'beta.json'}")


def _print(summary: dict) -> None:
    from rich.table import Table

    s = summary["search"]
    table = Table(title=f"{summary['route']}: cheapest beta found vs the route's own")
    for col in ("move", "found", "cost", "T s", "route's own", "cost", "T s"):
        table.add_column(col)
    fmt = lambda v, spec: "" if v is None else format(v, spec)  # noqa: E731
    for row in summary["moves"]:
        part = " <- part" if summary["part_at_move"] == row["move"] else ""
        table.add_row(f"{row['move']}{part}", row["found_move"] or "", fmt(row["found_cost"], ".4g"),
                      fmt(row["found_T_s"], ".3f"), row["given_move"] or "", fmt(row["given_cost"], ".4g"),
                      fmt(row["given_T_s"], ".3f"))  # fmt: skip
    console.print(table)
    for key, label in (("found", "found"), ("given", "route's own")):
        seq = summary[key]
        total = fmt(seq["sum_of_move_costs"], ".4g") or "n/a (a move out of reach)"
        if seq["moves_to_top"] is not None and seq["moves_to_top"] < len(seq["sets"]) - 1:
            total += f" ({fmt(seq['sum_of_move_costs_to_top'], '.4g')} in its {seq['moves_to_top']} moves to the top)"
        console.print(f"{label}: {len(seq['sets']) - 1} moves, sum of move costs {total}; "
                      f"whole route optimised: cost {fmt(seq['whole_route_cost'], '.4g')}, "
                      f"T {fmt(seq['whole_route_T_s'], '.2f')} s")  # fmt: skip
    console.print(f"search: {s['wall_s']:.1f} s (the top first reached at {s['first_goal_s']:.1f} s, this beta "
                  f"at {s['best_goal_s']:.1f} s), {s['moves_priced']} moves priced, {s['sets_checked']} sets checked"
                  f"{'' if s['complete'] else ' (budget spent before the search finished)'}")  # fmt: skip
