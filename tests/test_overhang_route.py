"""A route on a 30° overhang through every stage (issue 17): the synthetic ``overhang_route`` clip
(the deadpoint boulder turned onto the board, rendered with its truth) from video to report."""

from __future__ import annotations

import csv
import json
import sys
from pathlib import Path

import numpy as np
import pytest

from pipeline.body import ClimberConfig, body_data, build_body_model, com
from pipeline.cache import Artefact
from pipeline.config import PipelineConfig
from pipeline.contacts import LIMBS, load_contacts, name_holds
from pipeline.runner import create_run_folder, run_stages
from pipeline.wall import wall_normal

ROOT = Path(__file__).resolve().parents[1]
SCENE = ROOT / "fixtures" / "scenes" / "overhang_route"
sys.path.insert(0, str(ROOT / "scripts"))
from score_contacts import scene_wall_config  # noqa: E402


@pytest.fixture(scope="module")
def run(tmp_path_factory) -> dict:
    run_dir = tmp_path_factory.mktemp("overhang") / "run"
    folder = create_run_folder(run_dir, PipelineConfig(wall=scene_wall_config(SCENE)), {"clip": SCENE / "clip.mp4"})
    outcomes, blocked = run_stages(folder)
    assert not blocked
    return {o.name: Artefact(o.name, o.key, run_dir / o.name) for o in outcomes}


def test_every_stage_runs_and_the_holds_are_found_on_the_board(run):
    assert {"contacts", "keyposes", "trajectory", "bodyfit", "dynamics", "timing", "report"} <= set(run)
    meta = json.loads((SCENE / "truth.json").read_text())
    ids = [h["id"] for h in meta["holds"]]
    truth = np.array([h["point_W"] for h in meta["holds"]])  # the grip points, as the route gives them
    found = load_contacts(run["contacts"])
    names = name_holds(found.holds, ids, truth, radius_m=0.15)
    used = sorted({h for s in meta["contact_sets"] for h in s["holds"] if h})
    assert set(used) <= set(names), names  # every hold the route uses, found
    # measured: f1 0.4, f2 0.5, h2 0.1, h4 1.9, h3 3.0, f3 6.9, h1 6.9, f4 9.6 cm; on the vertical demo
    # wall every hold is within 3 cm (tests/contacts/test_on_clips.py): the overhang's limb points
    # off the board are where the contacts stage is weakest (issue 17 closing note)
    errors = {h: float(np.linalg.norm(found.holds[names.index(h)] - truth[ids.index(h)])) for h in used}
    assert max(errors.values()) <= 0.10 and np.median(list(errors.values())) <= 0.05, errors
    with open(found.contact_sets_csv, newline="") as f:
        seen = [tuple(names[int(r[k]) - 1] if r[k] else None for k in LIMBS) for r in csv.DictReader(f)]
    sets = [tuple(s["holds"]) for s in meta["contact_sets"]]
    order = [sets.index(s) for s in seen]  # every set found is a truth set, in the truth's order
    assert order == sorted(order) and len(order) >= 5, (seen, sets)


def test_the_keyposes_and_the_physics_are_on_the_board(run):
    kp = json.loads(run["keyposes"].file("keyposes.json").read_text())
    assert kp["all_reached"] and kp["max_distance_m"] <= 0.02
    body = build_body_model(ClimberConfig())
    q = np.load(run["keyposes"].file("keyposes.npz"), allow_pickle=False)["q"]
    assert (com(body, body_data(body), q) @ wall_normal(30.0)).min() >= 0.15  # in front of the board
    dyn = json.loads(run["dynamics"].file("summary.json").read_text())
    np.testing.assert_allclose(dyn["wall_normal"], wall_normal(30.0), atol=1e-9)
    assert dyn["max_residual"] < 1e-6 and dyn["max_friction_violation_N"] < 1e-6
