"""Every boulder fixture route through ``climbtime optimize`` (keyposes, trajectory, timing): its holds
reached and its wall (tilt, faces, hooks) carried through every stage's ``route.json`` (issue 17)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from pipeline.cli._optimize import optimize_route
from pipeline.route import Route, load_route

ROUTES = Path(__file__).resolve().parent.parent / "fixtures" / "routes"


@pytest.mark.parametrize("name", sorted(p.stem for p in ROUTES.glob("boulder_*.yaml")))
def test_a_fixture_route_runs_through_every_stage_with_its_holds_reached(name, tmp_path):
    route = load_route(ROUTES / f"{name}.yaml")
    summary = optimize_route(ROUTES / f"{name}.yaml", tmp_path)
    assert np.isfinite(summary["cost"]["total"]) and summary["T_s"] > 0
    keyposes = json.loads((tmp_path / "keyposes" / "keyposes.json").read_text())
    assert keyposes["all_reached"] and keyposes["max_distance_m"] <= 0.02, keyposes["max_distance_m"]
    for stage in ("keyposes", "trajectory"):
        carried = Route.model_validate_json((tmp_path / stage / "route.json").read_text())
        assert carried.faces == route.faces and carried.wall_normal == route.wall_normal
        assert [cs.hooks for cs in carried.contact_sets] == [cs.hooks for cs in route.contact_sets]


def test_the_wall_shape_fixtures_exist():
    names = {p.stem for p in ROUTES.glob("*.yaml")}
    assert {"boulder_deadpoint_overhang30", "boulder_dihedral", "boulder_heel_hook"} <= names
