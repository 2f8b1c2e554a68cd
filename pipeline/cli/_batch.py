"""``climbtime batch`` and ``climbtime sweep``: many clips, or a route over a grid of settings, on
Dask distributed (``pipeline.batch``). They parse, show progress and set the exit code."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Annotated, Optional

import typer
from rich.markup import escape

from pipeline.cli._console import console
from pipeline.cli._pipeline_cmds import CACHE_HELP

__all__ = ["batch", "sweep"]

_SCHEDULER_HELP = "An existing Dask scheduler, tcp://HOST:PORT (default: a local cluster, one worker per core)."


def batch(
    out: Annotated[
        Path, typer.Option("--out", help="Folder of the run folders (one per clip), summary.csv, index.html.")
    ],
    clips: Annotated[
        Optional[list[Path]], typer.Argument(help="Clips, each run with --wall/--climber/--config.")
    ] = None,
    clip_list: Annotated[
        Optional[Path],
        typer.Option("--list", help="clips.csv: columns clip, and optionally name, wall, climber, config."),
    ] = None,
    wall: Annotated[Optional[Path], typer.Option(help="wall.yaml of every clip without its own.")] = None,
    climber: Annotated[Optional[Path], typer.Option(help="climber.yaml of every clip without its own.")] = None,
    config: Annotated[Optional[Path], typer.Option(help="Run config of every clip without its own.")] = None,
    scheduler: Annotated[Optional[str], typer.Option(help=_SCHEDULER_HELP)] = None,
    workers: Annotated[Optional[int], typer.Option(min=1, help="Local cluster: worker processes.")] = None,
    threads: Annotated[
        Optional[int], typer.Option(min=1, max=64, help="Threads per run (default: a host's cores / its workers).")
    ] = None,
    retries: Annotated[int, typer.Option(min=0, help="Runs of a task that raised unexpectedly, again.")] = 2,
    cache: Annotated[
        Optional[Path], typer.Option(help=CACHE_HELP + " The same path on every machine.", envvar="CLIMBTIME_CACHE")
    ] = None,
) -> None:
    """Run every clip into its own run folder under OUT, on Dask distributed; then OUT/summary.csv
    and OUT/index.html. Exit code: 0 if every clip ran, else the first failed clip's (its row in
    summary.csv says why)."""
    from pipeline.batch import clip_jobs, run_batch

    jobs = clip_jobs(list(clips or []), clip_list=clip_list, wall=wall, climber=climber, config=config)
    console.print(f"batch of {len(jobs)} clip(s) -> {out} ({scheduler or 'local cluster'})")
    with _progress(len(jobs), "clips") as advance:

        def shown(result) -> None:
            if result.status == "ok":
                line = (f"  [green]ok[/]      {escape(result.job.name)}  ({result.wall_s:.1f} s, "
                        f"{result.computed} computed, {result.cached} cached)")  # fmt: skip
            else:
                line = f"  [red]failed[/]  {escape(result.job.name)}: {escape(result.error)} (exit {result.exit_code})"
            advance(line)

        done = run_batch(jobs, out, scheduler=scheduler, workers=workers, threads=threads, retries=retries,
                         on_result=shown, cache=cache)  # fmt: skip
    failed = done.failed
    console.print(f"{len(jobs) - len(failed)} of {len(jobs)} clip(s) done -> {done.summary_csv}, {done.index_html}")
    if failed:
        raise typer.Exit(failed[0].exit_code or 1)


def sweep(
    route: Annotated[Path, typer.Argument(help="route.yaml (as for climbtime optimize).")],
    grid: Annotated[
        list[str], typer.Option(help="KEY=V1,V2,...[,KEY2=...], e.g. timing.n_x=12,24,timing.n_id=48,96 (repeatable).")
    ],
    out: Annotated[Path, typer.Option("--out", help="Folder of sweep.csv, sweep.png/.svg and points/<NNN>/.")],
    scheduler: Annotated[Optional[str], typer.Option(help=_SCHEDULER_HELP)] = None,
    workers: Annotated[Optional[int], typer.Option(min=1, help="Local cluster: worker processes.")] = None,
    retries: Annotated[int, typer.Option(min=0, help="Runs of a task that raised unexpectedly, again.")] = 2,
) -> None:
    """Optimal timing of ROUTE at every point of the grid, on Dask distributed: OUT/sweep.csv
    (cost, T, wall time per point) and, for 1 or 2 keys, OUT/sweep.png and .svg. Keys: any
    timing.* or climber.* setting of the route, and timing.n_x / timing.n_id (N_x, N_id). Exit
    code: 0 if every point ran, else the first failed point's."""
    from pipeline.batch import parse_grid, run_sweep

    values = parse_grid(grid)
    total = 1
    for v in values.values():
        total *= len(v)
    console.print(f"sweep of {total} point(s) over {' x '.join(values)} -> {out} ({scheduler or 'local cluster'})")
    with _progress(total, "points") as advance:

        def shown(row) -> None:
            label = ", ".join(f"{k}={row[k]}" for k in values)
            if row["status"] == "ok":
                advance(f"  [green]ok[/]      {escape(label)}: T {row['T_s']:.3f} s, cost {row['cost']:.4g} "
                        f"({row['wall_s']:.1f} s)")  # fmt: skip
            else:
                advance(f"  [red]failed[/]  {escape(label)}: {escape(row['error'])} (exit {row['exit_code']})")

        done = run_sweep(route, values, out, scheduler=scheduler, workers=workers, retries=retries, on_row=shown)
    plots = ", ".join(str(p) for p in done.plots) or "no plot for more than 2 keys"
    console.print(f"{total - len(done.failed)} of {total} point(s) done -> {done.table}, {plots}")
    if done.failed:
        raise typer.Exit(done.failed[0]["exit_code"] or 1)


@contextmanager
def _progress(total: int, what: str) -> Iterator:
    """A progress bar while tasks finish (on a terminal); ``advance(line)`` prints a task's line."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    columns = (TextColumn(f"[bold]{what}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn())
    with Progress(*columns, console=console, transient=True, disable=console.quiet) as progress:
        task = progress.add_task(what, total=total)

        def advance(line: str) -> None:
            progress.console.print(line)
            progress.advance(task)

        yield advance
