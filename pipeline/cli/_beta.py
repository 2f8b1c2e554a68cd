"""``climbtime beta``: the cheapest sequence of moves found on a route's holds, against the route's own."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Annotated, Optional

import typer

from pipeline.cli._console import console

__all__ = ["beta"]


def beta(
    route: Annotated[
        Path,
        typer.Argument(
            help="route.yaml (the first set is the start, the last set's hands the top), or a run folder: its "
            "climb as seen in the video, the top the hands of its last set with both hands on holds.",
        ),
    ],
    out: Annotated[
        Optional[Path],
        typer.Option("--out", help="Output folder: beta.yaml, beta.json (a run folder: RUN/beta, copied here)."),
    ] = None,
    top: Annotated[
        Optional[str], typer.Option("--top", help="Top hold id for both hands (default: last set's hands).")
    ] = None,
    budget_s: Annotated[float, typer.Option("--budget", help="Search budget, CPU s.")] = 240.0,  # BetaConfig.budget_s
    workers: Annotated[
        int,
        typer.Option("--workers", help="Price the moves on a Dask LocalCluster of this many processes (0: here)."),
    ] = 0,
    through_own: Annotated[
        int,
        typer.Option(
            "--through-own",
            help="Search through every N-th of the route's own sets (segments between them), not from the start.",
        ),
    ] = 0,
) -> None:
    """Search the cheapest beta of ROUTE (A* over contact sets, each move priced by its optimal timing, the
    candidates re-ranked by the whole route's) and compare it with ROUTE's own. On a run folder the search is
    the run's ``beta`` stage (cached) and the report is built again with "Your beta and the cheapest found"."""
    from pipeline.beta import BetaConfig
    from pipeline.errors import InputError

    if budget_s <= 0:
        raise InputError(f"--budget must be positive seconds, got {budget_s}")
    config = BetaConfig(budget_s=budget_s)
    if workers < 0 or through_own < 0:
        raise InputError(f"--workers and --through-own must be 0 or more, got {workers} and {through_own}")
    if (route / "run.json").is_file():
        if top is not None or workers or through_own:
            raise InputError("--top, --workers and --through-own are for a route.yaml; a run's top is the last set "
                             "with both hands on holds, and its beta stage prices its moves itself")  # fmt: skip
        summary = _on_run(route, config)
        where = route / "beta"
        if out is not None:
            _copy_into(where, out)
            where = out
    else:
        if out is None:
            raise InputError(f"{route}: give --out DIR for the beta of a route.yaml (a run folder writes RUN/beta)")
        summary = _on_route(route, config, top, out, workers, through_own)
        where = out
    _print(summary)
    console.print(f"-> {where / 'beta.yaml'}, {where / 'beta.json'}")
    if (route / "run.json").is_file():
        console.print(f"-> {route / 'report' / 'index.html'} (section: Your beta and the cheapest found)")


def _on_route(route: Path, config, top: str | None, out: Path, workers: int, through_own: int) -> dict:
    from pipeline.beta import MoveEvaluator, top_holds
    from pipeline.beta._find import find_beta
    from pipeline.beta._io import load_beta_route, write_beta
    from pipeline.keyposes import KeyposesConfig
    from pipeline.runner import output_folder

    r, from_video = load_beta_route(route)
    keyposes = KeyposesConfig()
    # Holds found in video carry the contacts stage's error: a hold counts as reached as the keyposes
    # stage counts it for video sets (video_reach_tol_m), or the observed beta itself is "out of reach".
    ev = MoveEvaluator(r, config, keyposes=keyposes.model_copy(update={"reach_tol_m": keyposes.video_reach_tol_m})
                       if from_video else keyposes)  # fmt: skip
    goal = top_holds(r, top)
    with (
        _pool(ev, workers) as pool,
        console.status(f"searching ({config.budget_s:.0f} CPU s budget), then re-ranking by the whole route..."),
    ):
        found = find_beta(r, goal, config, ev, through_given=from_video, pool=pool, through_stride=through_own)
    return write_beta(r, found, goal, output_folder(out))


@contextmanager
def _pool(ev, workers: int) -> Iterator:
    """A Dask LocalCluster of ``workers`` processes pricing the search's moves (None: 0 workers)."""
    if not workers:
        yield None
        return
    from pipeline.batch._cluster import open_client
    from pipeline.beta._pool import PricingPool

    with open_client(workers=workers) as client:
        yield PricingPool(client, ev, size=workers)


def _on_run(run_dir: Path, config) -> dict:
    """The run's stages with ``beta`` and the report reading it (``pipeline.beta.stages_with_beta``)."""
    import json

    from pipeline.beta._stage import stages_with_beta
    from pipeline.cli._pipeline_cmds import _reporter, _wait
    from pipeline.runner import open_run_folder, run_folder_lock, run_stages, upstream_of

    stages = stages_with_beta(config)
    open_run_folder(run_dir, read_only=True)  # a run folder at all, before anything is locked or written
    with run_folder_lock(run_dir, _wait):
        folder = open_run_folder(run_dir)
        run_stages(folder, only=upstream_of("report", stages), stages=stages, on_stage=_reporter(folder.path))
    return json.loads((run_dir / "beta" / "beta.json").read_text())


def _copy_into(folder: Path, out: Path) -> None:
    import shutil

    from pipeline.runner import output_folder

    output_folder(out)
    for name in ("beta.yaml", "beta.json"):
        shutil.copyfile(folder / name, out / name)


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
                      f"optimised whole up to the top: cost {fmt(seq['optimal_cost'], '.4g')}, "
                      f"T {fmt(seq['optimal_T_s'], '.2f')} s")  # fmt: skip
    cands = ", ".join(f"{fmt(c['optimal_cost'], '.4g')} ({fmt(c['sum_of_move_costs'], '.4g')})"
                      for c in summary["candidates"])  # fmt: skip
    console.print(f"candidates, whole-route cost (sum of moves): {cands}")
    through = " between the route's own sets" if s["mode"] == "through given" else ""
    console.print(f"search{through}: {s['cpu_s']:.1f} CPU s ({s['wall_s']:.1f} s wall) in {s['segments']} "
                  f"segment(s) (the top first reached at {s['first_goal_s']:.1f} CPU s, the cheapest by sum at "
                  f"{s['best_goal_s']:.1f}), re-ranking {s['rerank_s']:.1f} CPU s, {s['moves_priced']} moves "
                  f"priced, {s['sets_checked']} sets checked"
                  f"{'' if s['within_budget'] else ' (the budget stopped it)'}")  # fmt: skip
    if s["free_search_failed"]:
        console.print(f"[yellow]the search from the start to the top failed:[/] {s['free_search_failed']}")
