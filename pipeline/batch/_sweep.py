"""``run_sweep``: the timing optimisation of a route at every point of a grid of its settings
(the thesis's sampling study, tab. 4.9-4.10), as tasks on Dask distributed.

``OUT/points/<NNN>/`` holds each point's ``route.yaml`` and what ``climbtime optimize`` writes
(keyposes/, trajectory/, timing/); ``OUT/sweep.csv`` one row per point; ``OUT/sweep.png`` and
``.svg`` the cost, T and wall time over a 1-D or 2-D grid.
"""

from __future__ import annotations

import csv
import math
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from pipeline.batch._cluster import TaskOutcome, open_client, run_tasks, thread_budgets
from pipeline.batch._grid import GridPoint, grid_points
from pipeline.batch._plot import plot_sweep
from pipeline.batch._task import thread_budget, worker_address
from pipeline.errors import EXIT_BAD_INPUT, ClimbTimeError

__all__ = ["SweepResult", "run_sweep", "run_sweep_point"]


@dataclass(frozen=True)
class SweepResult:
    """The rows (grid order), the table and the plots (none for a grid of more than 2 keys)."""

    rows: list[dict[str, Any]]
    table: Path
    plots: list[Path]

    @property
    def failed(self) -> list[dict[str, Any]]:
        return [r for r in self.rows if r["status"] != "ok"]


def run_sweep(
    route_file: Path,
    grid: dict[str, list[Any]],
    out: Path,
    *,
    scheduler: str | None = None,
    workers: int | None = None,
    retries: int = 2,
    on_row: Callable[[dict[str, Any]], None] | None = None,
) -> SweepResult:
    """Optimise the timing of ``route_file`` at every point of ``grid`` (``parse_grid``) into
    ``out``. A point the route's validation refuses, or whose optimisation fails, is a row with its
    error; the other points go on."""
    from pipeline.route import load_route
    from pipeline.runner import output_folder

    route = load_route(route_file)
    out = output_folder(Path(out)).resolve()
    points = grid_points(route, grid, source=str(route_file))
    rows: dict[int, dict[str, Any]] = {p.index: _failed_row(p, p.error, EXIT_BAD_INPUT) for p in points if p.error}
    todo = [p for p in points if not p.error]
    for row in rows.values():
        if on_row is not None:
            on_row(row)

    def row_of(outcome: TaskOutcome) -> dict[str, Any]:
        point = todo[outcome.index]
        return outcome.value if outcome.value is not None else _failed_row(point, outcome.error, outcome.exit_code)

    if todo:
        with open_client(scheduler, workers=workers, tasks=len(todo)) as client:
            budgets = thread_budgets(client)
            report = (lambda o: on_row(row_of(o))) if on_row is not None else None
            outcomes = run_tasks(client, run_sweep_point, todo, retries=retries, name="sweep", on_outcome=report,
                                 out=out, budgets=budgets)  # fmt: skip
        rows.update({todo[o.index].index: row_of(o) for o in outcomes})
    ordered = [rows[p.index] for p in points]
    table = _write_table(ordered, list(grid), out / "sweep.csv")
    return SweepResult(ordered, table, plot_sweep(ordered, grid, out / "sweep"))


def run_sweep_point(point: GridPoint, out: Path, budgets: Mapping[str, int]) -> dict[str, Any]:
    """One grid point on a worker: its route into ``points/<NNN>/route.yaml``, then what
    ``climbtime optimize`` does on it. A deliberate failure is a failed row; anything else raises
    (Dask retries it)."""
    from pipeline.cli._optimize import optimize_route

    folder = Path(out) / "points" / f"{point.index:03d}"
    folder.mkdir(parents=True, exist_ok=True)
    route_file = folder / "route.yaml"
    route_file.write_text(yaml.safe_dump(point.route.model_dump(mode="json"), sort_keys=False))
    start = time.perf_counter()
    try:
        with thread_budget(budgets.get(worker_address(), 1)):
            summary = optimize_route(route_file, folder)
    except ClimbTimeError as exc:
        return _failed_row(point, str(exc), exc.exit_code, wall_s=time.perf_counter() - start)
    cost = summary["cost"]
    return {
        "point": point.index,
        **point.values,
        "n_x": summary["n_x"],
        "n_id": summary["n_id"],
        "T_s": summary["T_s"],
        "cost": cost["total"],
        **{f"cost_{k}": v for k, v in cost.items() if k != "total"},
        "solver_wall_s": summary["wall_s"],
        "wall_s": time.perf_counter() - start,
        "status": "ok",
        "exit_code": 0,
        "error": "",
        "folder": str(folder),
    }


def _failed_row(point: GridPoint, error: str, exit_code: int, wall_s: float = math.nan) -> dict[str, Any]:
    return {"point": point.index, **point.values, "n_x": "", "n_id": "", "T_s": math.nan, "cost": math.nan,
            "solver_wall_s": math.nan, "wall_s": wall_s, "status": "failed", "exit_code": exit_code, "error": error,
            "folder": ""}  # fmt: skip


def _write_table(rows: list[dict[str, Any]], keys: list[str], path: Path) -> Path:
    terms = sorted({k for r in rows for k in r if k.startswith("cost_")})
    columns = ["point", *keys, "n_x", "n_id", "T_s", "cost", *terms, "solver_wall_s", "wall_s", "status",
               "exit_code", "error", "folder"]  # fmt: skip
    with open(path, "w", newline="", encoding="utf-8") as handle:
        writer = csv.DictWriter(handle, fieldnames=columns)
        writer.writeheader()
        for row in rows:
            writer.writerow({c: _cell(row.get(c, "")) for c in columns})
    return path


def _cell(value: Any) -> Any:
    if isinstance(value, float):
        return "" if math.isnan(value) else f"{value:.6g}"
    return value
