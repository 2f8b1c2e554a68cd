"""A route on a dihedral through every stage (issue 17): the synthetic ``dihedral_route`` clip (the
``boulder_dihedral`` route stemming an open book, rendered with its truth) from video to report, the
wall reconstructed by SfM from the scene's photo sweep and the static clip registered to it.

The SfM wall has its own frame (gravity from the fold line, its origin near the cloud's foot), so the
truth is compared after the similarity that takes the photos' SfM camera centres onto their true
positions (the holds and the climber play no part in it).
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest
from wall_helpers import similarity

from pipeline.body import LIMBS, ClimberConfig, body_data, build_body_model, com, contact_points
from pipeline.cache import Artefact
from pipeline.config import PipelineConfig
from pipeline.contacts import load_contacts, name_holds, set_edit_distance
from pipeline.runner import create_run_folder, run_stages
from pipeline.synth import load_scene, make_surface
from pipeline.wall import WallConfig

ROOT = Path(__file__).resolve().parents[1]
SCENE = ROOT / "fixtures" / "scenes" / "dihedral_route"
RIGHT_FACE = np.array([-np.sin(np.radians(60.0)), 0.0, 0.5])  # the scene's right face; the left is z = 0


def sfm_wall_config(scene: Path) -> WallConfig:
    """The SfM wall of a scene with a photo sweep: its photos, scale from the distance between the
    first and last photo spots (as a tape measure would give it)."""
    with np.load(scene / "sweep" / "sweep.npz") as sweep:
        centres = [-R.T @ t for R, t in zip(sweep["camera_R_world"], sweep["camera_t_world"], strict=True)]
    last = len(centres) - 1
    known = {"photo_a": "photo_000.jpg", "photo_b": f"photo_{last:03d}.jpg",
             "distance_m": float(np.linalg.norm(centres[0] - centres[last]))}  # fmt: skip
    sfm = {"photos": scene / "sweep", "max_features": 2048, "known_distance": known, "hold_min_views": 4}
    return WallConfig(type="sfm", sfm=sfm)


@pytest.fixture(scope="module")
def run(tmp_path_factory) -> dict:
    run_dir = tmp_path_factory.mktemp("dihedral") / "run"
    config = PipelineConfig(wall=sfm_wall_config(SCENE))
    folder = create_run_folder(run_dir, config, {"clip": SCENE / "clip.mp4"})
    outcomes, blocked = run_stages(folder)
    assert not blocked
    art = {o.name: Artefact(o.name, o.key, run_dir / o.name) for o in outcomes}
    with np.load(art["wall"].file("cameras.npz"), allow_pickle=False) as cams, np.load(SCENE / "sweep/sweep.npz") as sw:
        photos = json.loads((SCENE / "sweep" / "sweep.json").read_text())["photos"]
        truth = np.array([-R.T @ t for R, t in zip(sw["camera_R_world"], sw["camera_t_world"], strict=True)])
        index = [photos.index(str(n)) for n in cams["names"]]
        art["to_truth"] = similarity(cams["world_T_camera"][:, :3, 3], truth[index])
    return art


def _to_truth(run: dict, X: np.ndarray) -> np.ndarray:
    s, R, t = run["to_truth"]
    return s * np.asarray(X, float) @ R.T + t


def _named(run: dict) -> tuple[dict, list[str], np.ndarray, dict[str, str | None], list[dict]]:
    meta = json.loads((SCENE / "truth.json").read_text())
    ids = [h["id"] for h in meta["holds"]]
    truth = np.array([h["point_W"] for h in meta["holds"]])  # the grip points, as the route gives them
    with open(run["contacts"].file("holds.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    found = _to_truth(run, load_contacts(run["contacts"]).holds)
    names = dict(zip([r["id"] for r in rows], name_holds(found, ids, truth, radius_m=0.15), strict=True))
    return meta, ids, truth, names, rows


def test_the_sfm_wall_is_the_open_book_and_every_frame_is_registered(run):
    wall = json.loads(run["wall"].file("wall.json").read_text())
    assert wall["type"] == "sfm" and not wall["approximate"] and len(wall["planes"]) == 2
    assert run["to_truth"][0] == pytest.approx(1.0, abs=0.01)  # metres: the known distance's scale
    _, R, _ = run["to_truth"]
    route = json.loads(run["keyposes"].file("route.json").read_text())
    assert len(route["faces"]) == 1  # the second face reaches the physics (route.concave_faces)
    # measured: both normals within 0.1° of the truth's
    for n, true in ((route["wall_normal"], [0.0, 0.0, 1.0]), (route["faces"][0]["normal"], RIGHT_FACE)):
        assert np.degrees(np.arccos(np.clip(R @ np.asarray(n) @ true, -1, 1))) < 2.0
    # measured: 153 of 153 frames registered, camera centres 1.6 cm (median), 2.7 cm (max) off
    assert wall["clip"] == {"file": "mapping.npz", "frames": 153, "registered": 153}
    truth = np.load(SCENE / "truth.npz", allow_pickle=False)
    with np.load(run["wall"].file("mapping.npz"), allow_pickle=False) as mapping:
        centres = _to_truth(run, mapping["world_T_camera"][:, :3, 3])
    true = np.einsum("nji,nj->ni", truth["camera_R_world"], -truth["camera_t_world"])
    assert np.linalg.norm(centres - true, axis=1).max() < 0.05


def test_every_stage_runs_and_the_route_holds_are_found(run):
    assert {"contacts", "keyposes", "trajectory", "bodyfit", "dynamics", "timing", "report"} <= set(run)
    assert run["report"].file("index.html").stat().st_size > 1000
    meta, ids, truth, names, rows = _named(run)
    used = sorted({h for s in meta["contact_sets"] for h in s["holds"] if h})
    assert set(used) <= set(names.values()), names  # every hold the route uses, found
    # measured, found - truth grip point: f3 4.8, rh2 4.7, h4 4.9, f2 6.4, r1 9.0, r2 12.8, rh1 13.3, h2 13.6 cm;
    # the hold points are where the limb points' rays meet the wall (on the surface, the grip point is
    # 4 cm out), and the right face, seen at 60° from the camera, stretches a limb point's image error
    found = _to_truth(run, load_contacts(run["contacts"]).holds)
    by_name = {names[r["id"]]: found[k] for k, r in enumerate(rows)}
    errors = {h: float(np.linalg.norm(by_name[h] - truth[ids.index(h)])) for h in used}
    assert max(errors.values()) <= 0.16 and np.median(list(errors.values())) <= 0.08, errors
    # the SfM wall's own holds, which the contacts stage names (holds.csv ``name``), are on the true ones:
    # measured 0.2-2.2 cm from each route hold's axis (its foot on the wall -> its grip point)
    sfm_holds = json.loads(run["wall"].file("wall.json").read_text())["holds"]
    wall = {h["name"]: _to_truth(run, h["xyz_m"]) for h in sfm_holds}
    feet = make_surface(load_scene(ROOT / "fixtures" / "scenes" / "dihedral_route.yaml").wall).to_world(
        np.array([h["uv_m"] for h in meta["holds"]])
    )
    for r in rows:
        if names[r["id"]] in used:
            j = ids.index(names[r["id"]])
            axis = truth[j] - feet[j]
            along = np.clip((wall[r["name"]] - feet[j]) @ axis / (axis @ axis), 0.0, 1.0)
            assert np.linalg.norm(wall[r["name"]] - feet[j] - along * axis) < 0.03, (names[r["id"]], r["name"])


def test_the_contacts_follow_the_truths_sets(run):
    """Measured: 6 sets found, 5 of them the truth's, in its order (edit distance 2 to the truth's 7: the
    set with the right hand off the wall is missed, and the right foot, held still in the air beside a
    decoration hold in the set where the truth has it free, is put on that hold as a hook); per frame
    and limb the hold agrees with the truth's in 88.4 % (RF 85.6, LF 94.8, RH 79.7, LH 93.5 %)."""
    meta, _, _, names, _ = _named(run)
    with open(run["contacts"].file("contact_sets.csv"), newline="") as f:
        seen = [tuple(names[r[k]] if r[k] else None for k in LIMBS) for r in csv.DictReader(f)]
    sets = [tuple(s["holds"]) for s in meta["contact_sets"]]
    order = [sets.index(s) for s in seen if s in sets]
    assert len(order) >= 5 and order == sorted(order), (seen, sets)
    assert set_edit_distance(seen, sets)[0] <= 2
    truth = np.load(SCENE / "truth.npz", allow_pickle=False)["contact_hold"]
    found = np.full(truth.shape, "", dtype=object)
    with open(run["contacts"].file("intervals.csv"), newline="") as f:
        for r in csv.DictReader(f):
            found[int(r["first_frame"]) : int(r["last_frame"]) + 1, LIMBS.index(r["limb"])] = names[r["hold"]] or "?"
    agree = found == truth
    assert agree.mean() >= 0.8 and agree.mean(axis=0).min() >= 0.7, agree.mean(axis=0)


def test_the_keyposes_reach_their_holds_in_front_of_both_faces_and_the_physics_holds(run):
    kp = json.loads(run["keyposes"].file("keyposes.json").read_text())
    assert kp["all_reached"] and kp["max_distance_m"] <= 0.02  # measured 0.3 mm
    body = build_body_model(ClimberConfig())
    q = np.load(run["keyposes"].file("keyposes.npz"), allow_pickle=False)["q"]
    route = json.loads(run["keyposes"].file("route.json").read_text())
    normals = np.array([route["wall_normal"], *(f["normal"] for f in route["faces"])])
    offsets = np.einsum("ij,ij->i", normals, np.array([route["wall_point"], *(f["point"] for f in route["faces"])]))
    gaps = com(body, body_data(body), q) @ normals.T - offsets
    assert gaps.min() >= 0.2, gaps  # measured 0.29-0.30 m in front of the left face, 0.39-0.49 m of the right
    # the keyposes' limbs on the truth's holds: measured within 13.6 cm (the found holds' error, above)
    _, ids, truth, names, _ = _named(run)
    with open(run["contacts"].file("contact_sets.csv"), newline="") as f:
        held = [[names[r[k]] if r[k] else None for k in LIMBS] for r in csv.DictReader(f)]
    points = _to_truth(run, contact_points(body, body_data(body), q).reshape(-1, 3)).reshape(len(q), 4, 3)
    on = [(k, i, h) for k, s in enumerate(held) for i, h in enumerate(s) if h]
    reach = [np.linalg.norm(points[k, i] - truth[ids.index(h)]) for k, i, h in on]
    assert len(reach) >= 20 and max(reach) <= 0.16 and np.median(reach) <= 0.08, reach
    dyn = json.loads(run["dynamics"].file("summary.json").read_text())
    np.testing.assert_allclose(dyn["wall_normal"], route["wall_normal"], atol=1e-9)
    assert dyn["max_residual"] < 1e-6 and dyn["max_friction_violation_N"] < 1e-6
    assert dyn["status_counts"]["ok"] >= 0.9 * sum(dyn["status_counts"].values())  # measured 151 of 153
