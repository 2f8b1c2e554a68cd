"""The ``keyposes`` stage kernel and its loader.

Files written:

- ``route.json`` — the route the keyposes were solved for (``pipeline.route.Route``, JSON);
- ``keyposes.npz`` — ``q`` (N_keys, nq), ``targets`` (N_keys, 4, 3) m (NaN = free limb),
  ``distance`` (N_keys, 4) m, ``com_target`` and ``com`` (N_keys, 3) m, ``success`` (N_keys,) bool;
- ``keyposes.json`` — summary: per set and limb the remaining distance to the hold, m;
- ``climb.json`` — only from video: which of the contacts stage's sets are the climb proper
  (``first``, ``last``, 1-based) and why each other set was left out (:mod:`pipeline.keyposes._climb`).
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from pipeline.body import ClimberConfig, build_body_model
from pipeline.cache import Artefact
from pipeline.keyposes._climb import select_climb
from pipeline.keyposes._config import KeyposesConfig
from pipeline.keyposes._solve import Keyposes, solve_keyposes
from pipeline.route import LIMBS, Route, route_from_tables, wall_faces
from pipeline.timing._config import TimingConfig

__all__ = ["load_climb", "load_keyposes", "run_stage", "write_keyposes"]


def run_stage(keyposes: KeyposesConfig, climber: ClimberConfig, *, inputs: Mapping[str, Artefact], out: Path) -> None:
    """Keyposes of the climb proper (``keyposes.climb``) of the ``contacts`` artefact's contact sets."""
    from pipeline.contacts import load_contacts
    from pipeline.wall import load_wall

    c = load_contacts(inputs["contacts"])
    plane = {}
    if "wall" in inputs:  # the wall the holds are on: a tilted board is no vertical wall
        wall = load_wall(inputs["wall"])
        plane = {"wall_normal": tuple(wall.normal), "wall_point": tuple(wall.point), "faces": wall_faces(wall)}
    route = route_from_tables(c.contact_sets_csv, c.holds_csv, climber=climber, timing=TimingConfig(),
                              intervals_csv=c.intervals_csv, **plane)  # fmt: skip
    climb = select_climb(route, keyposes.climb)
    write_keyposes(climb.route, for_video(keyposes), out)
    (Path(out) / "climb.json").write_text(json.dumps(climb.to_json(), indent=1) + "\n")


def for_video(config: KeyposesConfig) -> KeyposesConfig:
    """The settings for contact sets seen in video: the reach tolerance widened to ``video_reach_tol_m``
    and an unreachable hold reported (``keyposes.json``, the report's cautions) instead of fatal: the
    climber was seen on it, so the body model's size or the hold's position is what is off."""
    return config.model_copy(update={"reach_tol_m": max(config.reach_tol_m, config.video_reach_tol_m), "strict": False})


def write_keyposes(route: Route, config: KeyposesConfig, out: Path) -> Keyposes:
    """Solve and write the keyposes of ``route`` (its ``climber``) into ``out``."""
    kp = solve_keyposes(route, build_body_model(route.climber), config)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "route.json").write_text(route.model_dump_json(indent=1) + "\n")
    np.savez(
        out / "keyposes.npz",
        **{k: getattr(kp, k) for k in ("q", "targets", "distance", "com_target", "com", "success")},
    )
    rows = [
        {
            "set": k + 1,
            "name": cs.name,
            "success": bool(kp.success[k]),
            "distance_m": {limb: _num(kp.distance[k, i]) for i, limb in enumerate(LIMBS)},
        }
        for k, cs in enumerate(route.contact_sets)
    ]
    summary = {
        "format": "climbtime.keyposes/1",
        "n_keys": route.n_keys,
        "all_reached": bool(kp.success.all()),
        "max_distance_m": _num(np.nanmax(kp.distance)),
        "sets": rows,
    }
    (out / "keyposes.json").write_text(json.dumps(summary, indent=1) + "\n")
    return kp


def load_keyposes(artefact: Artefact) -> tuple[Route, Keyposes]:
    """The route and keyposes of a ``keyposes`` artefact."""
    route = Route.model_validate_json(artefact.file("route.json").read_text())
    with np.load(artefact.file("keyposes.npz"), allow_pickle=False) as z:
        kp = Keyposes(*(z[k] for k in ("q", "targets", "distance", "com_target", "com", "success")))
    return route, kp


def load_climb(artefact: Artefact) -> dict | None:
    """``climb.json`` of a ``keyposes`` artefact (None: the route did not come from video)."""
    path = Path(artefact.path) / "climb.json"
    return json.loads(path.read_text()) if path.is_file() else None


def _num(x: float) -> float | None:
    return None if np.isnan(x) else round(float(x), 5)
