"""The contacts stage end to end (video -> wall -> pose2d -> contacts, through the stage framework)
on a synthetic clip with exact truth and on the real MoonBoard clip against hand labels."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest

from pipeline.cache import Artefact
from pipeline.config import PipelineConfig, load_pipeline_config
from pipeline.contacts import LIMBS, label_agreement, load_contacts, name_holds, score_sets
from pipeline.runner import create_run_folder, run_stages
from pipeline.wall import load_wall, plane_to_world

ROOT = Path(__file__).resolve().parents[2]
SCENE = ROOT / "fixtures" / "scenes" / "static_vertical"
MOONBOARD = ROOT.parent / "shared" / "data" / "clips" / "moonboard_bluebird.mp4"
LABELS = ROOT / "fixtures" / "labels" / "moonboard_bluebird_contacts.csv"


def _front_end(clip: Path, config: PipelineConfig, run_dir: Path) -> dict[str, Artefact]:
    run = create_run_folder(run_dir, config, {"clip": clip})
    outcomes, blocked = run_stages(run, only={"video", "wall", "pose2d", "contacts"})
    assert not blocked
    return {o.name: Artefact(o.name, o.key, run_dir / o.name) for o in outcomes}


def _sets(contact_sets_csv: Path, names: list[str | None]) -> list[tuple[tuple, float, float]]:
    with open(contact_sets_csv, newline="") as f:
        rows = list(csv.DictReader(f))
    return [(tuple(names[int(r[k]) - 1] if r[k] else "" for k in LIMBS), float(r["t_start"]), float(r["t_end"]))
            for r in rows]  # fmt: skip


def test_synthetic_clip_contact_sets_are_right(tmp_path):
    """static_vertical (75 frames, route motion, exact truth): every contact set is found, in order,
    on its holds; set ends within 2.5 frames (median; the hesitation's release 10.75 frames late)."""
    meta = json.loads((SCENE / "truth.json").read_text())
    if meta.get("motion") != "route":
        pytest.skip(f"{SCENE}: fixture has no route motion (re-render with scripts/render_fixtures.py)")
    config = load_pipeline_config(wall=ROOT / "fixtures" / "demo" / "wall.yaml")
    found = load_contacts(_front_end(SCENE / "clip.mp4", config, tmp_path / "run")["contacts"])
    truth_xyz = plane_to_world(np.array([h["uv_m"] for h in meta["holds"]]), 0.0)
    names = name_holds(found.holds, [h["id"] for h in meta["holds"]], truth_xyz, radius_m=0.15)
    truth = [(tuple(s["holds"]), s["t_start"], s["t_end"]) for s in meta["contact_sets"]]
    score = score_sets(_sets(found.contact_sets_csv, names), truth, fps=meta["fps"])
    assert score["exact_fraction"] >= 0.95 and score["edit_distance"] == 0, score
    # the shipped model is fitted on real clips' labels: the renderer's slow-starting moves read as resting
    # for ~2 frames at each end, and the hesitation is kept inside its contact (pipeline/contacts/README.md)
    assert score["time_error_frames_median"] <= 2.5 and score["start_error_frames_max"] <= 3.0, score
    assert score["end_error_frames_max"] <= 11.0, score
    # every hold a truth set uses, within 3 cm in the wall plane (f3 and f4 only from beside the feet)
    used = sorted({h for holds, _, _ in truth for h in holds if h})
    ids = [h["id"] for h in meta["holds"]]
    errors = {h: float(np.min(np.linalg.norm(found.holds[:, :2] - truth_xyz[ids.index(h), :2], axis=1))) for h in used}
    assert len(used) == 8 and max(errors.values()) <= 0.03, errors
    assert (tmp_path / "run" / "contacts" / "holds.csv").is_file()


@pytest.mark.skipif(not MOONBOARD.is_file(), reason="../shared/data/clips/moonboard_bluebird.mp4 is absent")
def test_moonboard_clip_agrees_with_hand_labels(tmp_path):
    """Per labelled frame and limb, the detected hold (nearest grid hole within 15 cm, or none) is the
    label in at least 80 % of the 329 labels (fixtures/labels/README.md)."""
    art = _front_end(MOONBOARD, load_pipeline_config(wall=ROOT / "fixtures" / "walls" / "moonboard_bluebird.yaml"),
                     tmp_path / "run")  # fmt: skip
    wall, found = load_wall(art["wall"]), load_contacts(art["contacts"])
    holes = list(wall.holds)
    names = name_holds(found.holds, holes, np.array([wall.holds[h] for h in holes]), radius_m=0.15)
    with open(LABELS, newline="") as f:
        labels = {int(r["frame"]): [None if r[k] == "unknown" else r[k] for k in LIMBS] for r in csv.DictReader(f)}
    detected = {k: [names[h] if h >= 0 else "" for h in found.hold_per_frame[k]] for k in labels}
    score = label_agreement(detected, labels, LIMBS)
    assert score["labels"] == 329 and score["agreement"] >= 0.80, score
    assert all(v["agreement"] >= 0.5 for v in score["per_limb"].values()), score
    with open(found.holds_csv, newline="") as f:  # holds.csv names the holds after the grid holes
        assert [r["name"] or None for r in csv.DictReader(f)] == names
