"""``climbtime dynamics``: inverse dynamics of any timed trajectory (parses, then delegates)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from pipeline.cli._console import console

__all__ = ["dynamics"]


def dynamics(
    traj: Annotated[Path, typer.Argument(help="Trajectory NPZ: t (N,) s, q (N, nq).")],
    climber: Annotated[Path, typer.Option("--climber", help="climber.yaml: mass_kg, height_m, sex.")],
    contacts: Annotated[Path, typer.Option("--contacts", help="Contact intervals CSV: limb, t_start, t_end.")],
    out: Annotated[Path, typer.Option("--out", help="Output folder (created if needed).")],
    config: Annotated[Optional[Path], typer.Option(help="YAML with DynamicsConfig keys.")] = None,
) -> None:
    """Contact forces and joint torques of TRAJ (per-frame NPZ/CSV + summary.json into OUT)."""
    from pipeline.config import load_climber_file
    from pipeline.config._load import load_yaml
    from pipeline.dynamics import DynamicsConfig, run_files

    cfg = load_yaml(config, DynamicsConfig) if config else DynamicsConfig()
    out.mkdir(parents=True, exist_ok=True)
    summary = run_files(cfg, load_climber_file(climber), traj, contacts, out)
    counts = summary["status_counts"]
    console.print(
        f"{summary['frames']} frames: {counts['ok']} ok, {counts['infeasible']} infeasible, "
        f"{counts['unsupported']} unsupported; max residual {summary['max_residual']:.2e}, "
        f"max friction violation {summary['max_friction_violation_N']:.2e} N -> {out}"
    )
