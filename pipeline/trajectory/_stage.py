"""The ``trajectory`` stage kernel and its loader.

Files written:

- ``route.json`` — the route (copied from the keyposes artefact);
- ``path.npz`` — ``s`` (n_f,), ``q`` (n_f, nq) the fine samples of q(s), ``s_keys`` (N_keys,),
  ``targets`` (n_f, 4, 3) m, ``distance`` (n_f, 4) m (NaN = no target);
- ``trajectory.json`` — summary: samples, worst contact distance, longest-path segments per cone joint;
- ``trajectory.npz`` — only when every contact set has observed times (a route from video): the
  observed motion, ``t`` (N,) s (video time), ``s`` (N,), ``q`` (N, nq) at ``observed_fps``: the path
  retimed as the climber did it (:mod:`pipeline.trajectory._observed`), for the dynamics stage.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path as FsPath

import numpy as np

from pipeline.body import ClimberConfig, build_body_model
from pipeline.cache import Artefact
from pipeline.keyposes import Keyposes
from pipeline.route import Route
from pipeline.trajectory._config import TrajectoryConfig
from pipeline.trajectory._observed import observed_motion
from pipeline.trajectory._path import Path
from pipeline.trajectory._solve import Trajectory, build_trajectory

__all__ = ["load_trajectory", "run_stage", "write_trajectory"]


def run_stage(
    trajectory: TrajectoryConfig, climber: ClimberConfig, *, inputs: Mapping[str, Artefact], out: FsPath
) -> None:
    """q(s) from the ``keyposes`` artefact."""
    from pipeline.keyposes._stage import load_keyposes

    route, kp = load_keyposes(inputs["keyposes"])
    write_trajectory(route, kp, trajectory, out)


def write_trajectory(route: Route, keyposes: Keyposes, config: TrajectoryConfig, out: FsPath) -> Trajectory:
    """Build and write the trajectory of ``route`` into ``out``."""
    body = build_body_model(route.climber)
    tr = build_trajectory(route, keyposes, body, config)
    out = FsPath(out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "route.json").write_text(route.model_dump_json(indent=1) + "\n")
    np.savez(
        out / "path.npz", s=tr.path.s, q=tr.path.q, s_keys=tr.path.s_keys, targets=tr.targets, distance=tr.distance
    )
    summary = {
        "format": "climbtime.trajectory/1",
        "samples": int(tr.path.s.size),
        "max_contact_distance_m": float(np.nanmax(tr.distance)),
        "longest_path_segments": {j: np.flatnonzero(f).tolist() for j, f in tr.longest.items()},
    }
    if all(cs.t_start is not None and cs.t_end is not None for cs in route.contact_sets):
        t, s, q = observed_motion(route, tr.path, fps=config.observed_fps)
        np.savez(out / "trajectory.npz", t=t, s=s, q=q)
        summary["observed_motion"] = {"frames": int(t.size), "t_start": float(t[0]), "t_end": float(t[-1])}
    (out / "trajectory.json").write_text(json.dumps(summary, indent=1) + "\n")
    return tr


def load_trajectory(artefact: Artefact) -> tuple[Route, Path]:
    """The route and the path q(s) of a ``trajectory`` artefact."""
    route = Route.model_validate_json(artefact.file("route.json").read_text())
    body = build_body_model(route.climber)
    with np.load(artefact.file("path.npz"), allow_pickle=False) as z:
        return route, Path.from_samples(body, z["s"], z["q"], z["s_keys"])
