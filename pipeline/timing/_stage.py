"""The ``timing`` stage kernel and its loader.

Files written:

- ``timing.json`` — total time ``T_s``, per-move durations, the cost breakdown (eq. 4.28, faithful),
  N_x, N_id, solver, wall time and one log entry per initialisation / window;
- ``t_of_s.csv`` — ``s, t`` at the sub-keyposes (the timing function);
- ``moves.csv`` — ``move, from_set, to_set, t_start, t_end, duration`` (s);
- ``timed_trajectory.npz`` — ``t`` (N,) s, ``s`` (N,), ``q`` (N, nq) at ``timing.fps``.
"""

from __future__ import annotations

import csv
import json
from collections.abc import Mapping
from pathlib import Path as FsPath
from typing import TYPE_CHECKING

import numpy as np

from pipeline.body import ClimberConfig, build_body_model
from pipeline.cache import Artefact
from pipeline.dynamics import DynamicsConfig
from pipeline.timing._config import TimingConfig
from pipeline.timing._optimize import TimingResult, optimize_timing
from pipeline.timing._output import resample_at_fps
from pipeline.timing._physics import PathPhysics

if TYPE_CHECKING:  # the route package imports this package's config: no import cycle at run time
    from pipeline.route import Route

__all__ = ["load_timing", "run_stage", "write_timing"]


def run_stage(
    timing: TimingConfig,
    dynamics: DynamicsConfig,
    climber: ClimberConfig,
    *,
    inputs: Mapping[str, Artefact],
    out: FsPath,
) -> None:
    """Optimal timing of the path of the ``trajectory`` artefact."""
    from pipeline.trajectory._stage import load_trajectory

    route, path = load_trajectory(inputs["trajectory"])
    write_timing(route, path, timing, dynamics, out)


def write_timing(route: Route, path, timing: TimingConfig, dynamics: DynamicsConfig, out: FsPath) -> TimingResult:
    """Optimise the timing of ``path`` and write the stage files into ``out``."""
    body = build_body_model(route.climber)
    from pipeline.route import route_contact_model

    model = route_contact_model(route, dynamics)
    physics = PathPhysics(body, path, route.hold_positions(), dynamics, contact_model=model)
    res = optimize_timing(physics, route.n_keys, timing)
    out = FsPath(out)
    out.mkdir(parents=True, exist_ok=True)
    t, s, q = resample_at_fps(res.t_subkeys, res.s_subkeys, path, timing.fps)
    np.savez(out / "timed_trajectory.npz", t=t, s=s, q=q)
    _write_csv(out / "t_of_s.csv", ("s", "t"), zip(res.s_subkeys, res.t_subkeys, strict=True))
    t_keys = np.concatenate([[0.0], np.cumsum(res.move_durations)])
    _write_csv(
        out / "moves.csv",
        ("move", "from_set", "to_set", "t_start", "t_end", "duration"),
        [(m + 1, m + 1, m + 2, t_keys[m], t_keys[m + 1], d) for m, d in enumerate(res.move_durations)],
    )
    (out / "timing.json").write_text(json.dumps(_summary(res, timing), indent=1) + "\n")
    return res


def _summary(res: TimingResult, timing: TimingConfig) -> dict:
    return {
        "format": "climbtime.timing/1",
        "T_s": res.T,
        "move_durations_s": res.move_durations.tolist(),
        "cost": res.cost.as_dict(),
        "n_x": res.n_x,
        "n_id": res.n_id,
        "solver": timing.solver,
        "segmented": timing.segmented,
        "wall_s": res.wall_s,
        "x_s": res.x.tolist(),
        "runs": res.runs,
    }


def _write_csv(path: FsPath, header, rows) -> None:
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        w.writerows([[f"{v:.6g}" if isinstance(v, float | np.floating) else v for v in row] for row in rows])


def load_timing(artefact: Artefact) -> dict:
    """``timing.json`` plus the timed trajectory arrays (``t``, ``s``, ``q``) of a ``timing`` artefact."""
    summary = json.loads(artefact.file("timing.json").read_text())
    with np.load(artefact.file("timed_trajectory.npz"), allow_pickle=False) as z:
        summary.update({k: z[k] for k in ("t", "s", "q")})
    return summary
