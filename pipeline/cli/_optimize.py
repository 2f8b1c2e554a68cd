"""``climbtime optimize``: keyposes -> trajectory -> optimal timing of a route file, without video."""

from __future__ import annotations

import json
import os
import shutil
import uuid
from pathlib import Path
from typing import Annotated

import typer

from pipeline.cli._console import console

__all__ = ["optimize", "optimize_route"]


def optimize(
    route: Annotated[Path, typer.Argument(help="route.yaml: holds, contact sets, climber, timing.")],
    out: Annotated[Path, typer.Option("--out", help="Output folder: keyposes/, trajectory/, timing/.")],
) -> None:
    """Optimal timing of ROUTE (keyposes by IK, q(s), timing optimisation) into OUT."""
    summary = optimize_route(route, out)
    moves = summary["move_durations_s"]
    console.print(
        f"{len(moves)} moves, optimal total time {summary['T_s']:.2f} s, "
        f"cost {summary['cost']['total']:.4g} ({summary['wall_s']:.1f} s) -> {out}"
    )


def optimize_route(route_file: Path, out: Path) -> dict:
    """Run the three stages on ``route_file`` and return the timing summary (``timing/timing.json``).

    The three folders are written into a temporary folder in ``out`` and moved into place only
    when all three are done: a failure leaves an earlier run's results whole, never new keyposes
    beside old timing.
    """
    from pipeline.dynamics import DynamicsConfig
    from pipeline.keyposes import KeyposesConfig, write_keyposes
    from pipeline.route import load_route
    from pipeline.runner import output_folder
    from pipeline.timing import write_timing
    from pipeline.trajectory import TrajectoryConfig, write_trajectory

    route = load_route(route_file)
    out = output_folder(out)
    tmp = out / f".partial-{os.getpid()}-{uuid.uuid4().hex[:8]}"
    names = ("keyposes", "trajectory", "timing")
    try:
        with console.status("keyposes (IK)..."):
            kp = write_keyposes(route, KeyposesConfig(), tmp / "keyposes")
        with console.status("trajectory q(s)..."):
            tr = write_trajectory(route, kp, TrajectoryConfig(), tmp / "trajectory")
        with console.status(f"timing ({route.timing.solver}, x0 = {list(route.timing.x0_s)} s)..."):
            write_timing(route, tr.path, route.timing, DynamicsConfig(), tmp / "timing")
        for name in names:  # the old results go only once the new ones are complete
            if (out / name).exists():
                shutil.rmtree(out / name)
            os.rename(tmp / name, out / name)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return json.loads((out / "timing" / "timing.json").read_text())
