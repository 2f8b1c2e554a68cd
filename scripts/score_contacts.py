"""Score the contacts stage (video -> wall -> pose2d -> contacts, through the stage framework).

Usage::

    python scripts/score_contacts.py [--work /tmp/score_contacts] [--out score.json]
                                     [--scenes static_vertical pan_tall ...] [--no-moonboard]
                                     [--contacts configs/my_contacts.yaml]

Prints one JSON object (and writes it to ``--out``):

- ``moonboard``: the real clip ``../shared/data/clips/moonboard_bluebird.mp4`` with
  ``fixtures/walls/moonboard_bluebird.yaml``, against the hand labels
  ``fixtures/labels/moonboard_bluebird_contacts.csv``: per labelled frame and limb, the detected
  hold (named after the nearest grid hole within ``--hole-radius``; none when the limb has no
  contact or its hold is off the grid, e.g. on the kicker board) equals the label.
- ``real``: every real clip of ``../shared/data/clips/`` with labels made by eye in
  ``fixtures/labels/<clip>_intervals.csv``, scored per limb (``pipeline.contacts._events``):
  landing / release precision, recall and F1 within ±3 frames (one-to-one matching), the median
  timing error of the matched events (frames) and the support agreement (share of labelled frames
  whose on/off state the stage gets right). These score the stage as shipped, whose contact
  model was fitted on these clips too (``in_sample``): the held-out scores come from
  ``scripts/fit_contact_model.py``.
- ``scenes``: every synthetic fixture scene with route motion (``fixtures/scenes/*/truth.json``
  ``motion == "route"``): contact-set sequence edit distance (sets compared whole, detected holds
  named after the nearest truth hold within ``--hold-radius``), fraction of truth sets exactly
  right, hold position errors (cm, in the wall plane, against the hold's foot point on the wall),
  set start/end time errors (frames). The wall.yaml of a scene is written from its truth: the
  plywood panel corners (the thesis's references) at their exact pixels, on frame 0 (static
  camera) or every second (moving camera), plus the scene's markers.
"""

from __future__ import annotations

import argparse
import csv
import json
from pathlib import Path

import numpy as np
import yaml

from pipeline.cache import Artefact
from pipeline.config import PipelineConfig, load_pipeline_config, load_yaml
from pipeline.contacts import (
    LIMBS,
    ContactsConfig,
    label_agreement,
    load_contact_model,
    load_contacts,
    name_holds,
    score_sets,
)
from pipeline.contacts._events import score_limbs
from pipeline.contacts._labels import read_interval_labels
from pipeline.runner import create_run_folder, run_stages
from pipeline.wall import WallConfig, load_wall, plane_to_world, world_to_plane

ROOT = Path(__file__).resolve().parents[1]
MOONBOARD_CLIP = ROOT.parent / "shared" / "data" / "clips" / "moonboard_bluebird.mp4"
MOONBOARD_WALL = ROOT / "fixtures" / "walls" / "moonboard_bluebird.yaml"
MOONBOARD_LABELS = ROOT / "fixtures" / "labels" / "moonboard_bluebird_contacts.csv"
CLIPS = ROOT.parent / "shared" / "data" / "clips"
LABELS = ROOT / "fixtures" / "labels"
WALLS = {"moonboard_bluebird": MOONBOARD_WALL}
SCENES = ROOT / "fixtures" / "scenes"
FRONT_END = {"video", "wall", "pose2d", "contacts"}


def run_front_end(clip: Path, config: PipelineConfig, run_dir: Path) -> dict[str, Artefact]:
    """Run video -> wall -> pose2d -> contacts on ``clip`` in ``run_dir`` (cached); the artefacts by stage."""
    run = create_run_folder(run_dir, config, {"clip": clip})
    outcomes, _ = run_stages(run, only=FRONT_END, force=frozenset({"contacts"}))  # contacts: always this code
    return {o.name: Artefact(o.name, o.key, run_dir / o.name) for o in outcomes}


def read_sets(contact_sets_csv: Path, holds: np.ndarray) -> list[tuple[list[np.ndarray | None], float, float]]:
    """contact_sets.csv rows as (hold position (3,) or None per limb, t_start, t_end)."""
    rows = []
    with open(contact_sets_csv, newline="") as f:
        for r in csv.DictReader(f):
            where = [holds[int(r[limb]) - 1] if r[limb] else None for limb in LIMBS]
            rows.append((where, float(r["t_start"]), float(r["t_end"])))
    return rows


def read_labels(path: Path) -> dict[int, list[str | None]]:
    """The hand labels: frame -> one hole name per limb, "" for none, None for unknown."""
    with open(path, newline="") as f:
        return {int(r["frame"]): [None if r[k] == "unknown" else r[k] for k in LIMBS] for r in csv.DictReader(f)}


def score_moonboard(work: Path, contacts: ContactsConfig, hole_radius: float) -> dict:
    config = load_pipeline_config(wall=MOONBOARD_WALL).model_copy(update={"contacts": contacts})
    art = run_front_end(MOONBOARD_CLIP, config, work / "moonboard")
    wall, found = load_wall(art["wall"]), load_contacts(art["contacts"])
    names = list(wall.holds)
    hold_names = name_holds(found.holds, names, np.array([wall.holds[n] for n in names]), radius_m=hole_radius)
    labels = read_labels(MOONBOARD_LABELS)
    detected = {k: [hold_names[h] if h >= 0 else "" for h in found.hold_per_frame[k]] for k in labels}
    score = label_agreement(detected, labels, LIMBS)
    score["disagreements"] = [
        f"{k} {limb}: label {labels[k][j] or 'none'}, detected {detected[k][j] or 'none'}"
        for k in sorted(labels) for j, limb in enumerate(LIMBS)
        if labels[k][j] is not None and (detected[k][j] or "") != labels[k][j]
    ]  # fmt: skip
    score["hole_radius_m"] = hole_radius
    return score


def score_real(work: Path, contacts: ContactsConfig) -> dict:
    """Every labelled real clip present: per-limb event and support scores of the stage's contacts."""
    out = {}
    for labels in sorted(LABELS.glob("*_intervals.csv")):
        name = labels.name.removesuffix("_intervals.csv")
        clip = CLIPS / f"{name}.mp4"
        if not clip.is_file():
            continue
        config = load_pipeline_config(wall=WALLS.get(name)).model_copy(update={"contacts": contacts})
        found = load_contacts(run_front_end(clip, config, work / name)["contacts"])
        truth = read_interval_labels(labels, len(found.t))
        out[name] = {"in_sample": name in load_contact_model(contacts.model).fitted_on,
                     **score_limbs(found.hold_per_frame >= 0, truth, LIMBS)}  # fmt: skip
    return out


def scene_wall_config(scene: Path) -> WallConfig:
    """wall.yaml of a synthetic scene from its truth: panel corners at exact pixels, plus its markers."""
    truth = np.load(scene / "truth.npz", allow_pickle=False)
    meta = json.loads((scene / "truth.json").read_text())
    size = np.array([meta["width"] - 1, meta["height"] - 1])
    static = meta["camera_motion"] == "static"
    frames = [0] if static else list(range(0, meta["n_frames"], max(1, round(meta["fps"]))))
    points = []
    for c, uv in enumerate(truth["panel_corners_uv"]):
        seen = {
            k: truth["panel_corners_px"][k, c].tolist()
            for k in frames
            if np.all((truth["panel_corners_px"][k, c] >= 0) & (truth["panel_corners_px"][k, c] <= size))
        }
        if seen:
            points.append({"name": f"panel corner {c}", "wall_uv_m": uv.tolist(), "pixels": seen})
    scene_yaml = SCENES / f"{meta['scene']}.yaml"
    markers = yaml.safe_load(scene_yaml.read_text()).get("wall", {}).get("markers") if scene_yaml.is_file() else None
    return WallConfig(type="planar", plane={"tilt_deg": meta["wall"].get("tilt_deg", 0.0)},
                      references={"points": points, **({"markers": markers} if markers else {})},
                      tracking={"camera": "static" if static else "moving"})  # fmt: skip


def score_scene(scene: Path, work: Path, contacts: ContactsConfig, hold_radius: float) -> dict:
    meta = json.loads((scene / "truth.json").read_text())
    config = PipelineConfig(wall=scene_wall_config(scene), contacts=contacts)
    art = run_front_end(scene / "clip.mp4", config, work / scene.name)
    found = load_contacts(art["contacts"])
    tilt = float(meta["wall"].get("tilt_deg", 0.0))
    ids = [h["id"] for h in meta["holds"]]
    truth_xyz = plane_to_world(np.array([h["uv_m"] for h in meta["holds"]]), tilt)
    names = name_holds(found.holds, ids, truth_xyz, radius_m=hold_radius)
    detected = [(tuple(names[_index(found.holds, p)] if p is not None else "" for p in where), a, b)
                for where, a, b in read_sets(found.contact_sets_csv, found.holds)]  # fmt: skip
    truth = [(tuple(s["holds"]), s["t_start"], s["t_end"]) for s in meta["contact_sets"]]
    score = score_sets(detected, truth, fps=float(meta["fps"]))
    score["holds"] = _hold_errors(found.holds, tilt, {h for s in truth for h in s[0] if h}, ids, truth_xyz)
    score["detected"] = [_row(s) for s in detected]  # RF LF RH LH, "-" none, "?" a hold matching no truth hold
    score["truth"] = [_row(s) for s in truth]
    return score


def _row(s: tuple) -> str:
    return f"{s[1]:.2f}-{s[2]:.2f} s: " + " ".join("?" if h is None else h or "-" for h in s[0])


def _index(holds: np.ndarray, p: np.ndarray) -> int:
    return int(np.flatnonzero(np.all(holds == p, axis=1))[0])


def _hold_errors(holds: np.ndarray, tilt: float, used: set[str], ids: list[str], truth_xyz: np.ndarray) -> dict:
    """In-plane distance (cm) from each contacted truth hold to the nearest detected hold."""
    if not len(holds):
        return {"truth_holds": len(used), "found": 0}
    uv = world_to_plane(holds, tilt)
    err = {h: float(np.min(np.linalg.norm(uv - world_to_plane(truth_xyz[[ids.index(h)]], tilt), axis=1))) * 100
           for h in sorted(used)}  # fmt: skip
    e = np.array(list(err.values()))
    return {"truth_holds": len(used), "detected_holds": len(holds),
            "error_cm": {k: round(v, 2) for k, v in err.items()},
            "error_cm_max": float(e.max()), "error_cm_median": float(np.median(e)),
            "within_3cm": float(np.mean(e <= 3.0))}  # fmt: skip


def route_scenes(names: list[str] | None) -> list[Path]:
    """The route scenes on planar walls (``scene_wall_config`` gives a plane; ``dihedral_route`` needs
    its SfM wall and is scored by tests/test_dihedral_route.py)."""
    metas = [(p.parent, json.loads(p.read_text())) for p in sorted(SCENES.glob("*/truth.json"))]
    found = [s for s, m in metas if m.get("motion") == "route" and m["wall"]["shape"] == "planar"]
    return [s for s in found if names is None or s.name in names]


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--work", type=Path, default=Path("/tmp/score_contacts"))
    p.add_argument("--out", type=Path, default=None)
    p.add_argument("--scenes", nargs="*", default=None)
    p.add_argument("--no-moonboard", action="store_true")
    p.add_argument("--contacts", type=Path, default=None, help="YAML with a contacts: section (or its fields)")
    p.add_argument("--hole-radius", type=float, default=0.15)
    p.add_argument("--hold-radius", type=float, default=0.15)
    args = p.parse_args()
    contacts = ContactsConfig()
    if args.contacts:
        contacts = load_yaml(args.contacts, ContactsConfig)
    result: dict = {"contacts_config": contacts.model_dump(mode="json")}
    if not args.no_moonboard and MOONBOARD_CLIP.is_file():
        result["moonboard"] = score_moonboard(args.work, contacts, args.hole_radius)
    result["real"] = score_real(args.work, contacts)
    scenes = route_scenes(args.scenes)
    result["scenes"] = {s.name: score_scene(s, args.work, contacts, args.hold_radius) for s in scenes}
    text = json.dumps(result, indent=1)
    print(text)
    if args.out:
        args.out.write_text(text + "\n")


if __name__ == "__main__":
    main()
