"""Fit the contact model on the labelled clips, cross-validated clip by clip, and ship it.

Usage::

    python scripts/fit_contact_model.py [--work /tmp/fit_contacts] [--out cv.json] [--write-model]

Clips: every synthetic scene with route motion (labels: the renderer's ``in_contact`` truth) and
every real clip of ``../shared/data/clips/`` with labels made by eye in
``fixtures/labels/<clip>_intervals.csv`` (skipped when the clip is absent). For each clip the
front end (video, wall, pose2d) runs through the stage framework (cached in ``--work``) and the
contacts stage's own evidence (``limb_evidence``) is computed.

Leave-one-clip-out: for each clip, the model is fitted on the other clips, the clip decoded with
it (``detect_contacts``, the stage's kernel) and scored against its labels (``_events.score_limbs``:
event F1 within ±3 frames, median timing error, support agreement). The feature set and the
emission scale are chosen on the mean held-out event F1 of the real clips (a grid of a few
values: the only hyper-parameters). ``--write-model`` refits on every clip with the chosen ones
and writes ``pipeline/contacts/contact_model.json``. Prints one JSON object (and writes ``--out``).
"""

from __future__ import annotations

import argparse
import hashlib
import itertools
import json
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from score_contacts import route_scenes, scene_wall_config

from pipeline.cache import Artefact
from pipeline.config import PipelineConfig, load_pipeline_config
from pipeline.contacts import (
    FEATURES,
    LIMBS,
    ContactModel,
    ContactsConfig,
    LabelledLimb,
    detect_contacts,
    fit_contact_model,
    limb_evidence,
    limb_features,
)
from pipeline.contacts._events import score_limbs
from pipeline.contacts._labels import read_interval_labels
from pipeline.contacts._model import DEFAULT_MODEL_PATH
from pipeline.pose2d import load_pose2d
from pipeline.runner import create_run_folder, run_stages
from pipeline.video import load_video
from pipeline.wall import load_wall

ROOT = Path(__file__).resolve().parents[1]
CLIPS = ROOT.parent / "shared" / "data" / "clips"
LABELS = ROOT / "fixtures" / "labels"
WALLS = {"moonboard_bluebird": ROOT / "fixtures" / "walls" / "moonboard_bluebird.yaml"}
FEATURE_SETS = (
    ("point_speed", "joint_speed", "flow_speed"),
    ("joint_speed", "flow_speed", "shift_speed"),
    ("point_speed", "joint_speed", "flow_speed", "shift_speed"),
)
EMISSION_SCALES = (0.4, 0.6, 0.9)
ADAPT_PRIOR_FRAMES = (0.0, 100.0)
SYNTHETIC_WEIGHTS = (0.0, 0.3)
VISIBILITY_POWERS = (1.0,)
HYPER = ("features", "emission_scale", "adapt_prior_frames", "synthetic_weight", "visibility_power")


def _evidence_code_digest() -> str:
    """Hash of the code that computes the evidence, so that a change to it recomputes the cache."""
    files = ("_stage.py", "_features.py", "_flow.py", "_parallax.py")
    text = b"".join((ROOT / "pipeline" / "contacts" / f).read_bytes() for f in files)
    return hashlib.sha256(text).hexdigest()[:12]


def clip_data(name: str, clip: Path, config: PipelineConfig, work: Path) -> dict:
    """The front end's artefacts of ``clip``, and its contact evidence (cached in ``work``)."""
    run_dir = work / name
    cache = run_dir / "evidence.npz"
    run = create_run_folder(run_dir, config, {"clip": clip})
    outcomes, _ = run_stages(run, only={"video", "wall", "pose2d"})
    art = {o.name: Artefact(o.name, o.key, run_dir / o.name) for o in outcomes}
    pose = load_pose2d(art["pose2d"])
    key = "".join(a.key for a in art.values()) + _evidence_code_digest()
    if cache.is_file():
        z = np.load(cache, allow_pickle=False)
        if str(z["key"]) == key:
            return {"t": pose.t, **{k: z[k] for k in ("xyz", "joints", "confidence", "flow")}}
    ev = limb_evidence(pose, load_wall(art["wall"]), load_video(art["video"]), config.contacts)
    flow = ev.flow_speed if ev.flow_speed is not None else np.full(ev.confidence.shape, np.nan)
    np.savez(cache, key=key, xyz=ev.xyz, joints=ev.joints, confidence=ev.confidence, flow=flow)
    return {"t": pose.t, "xyz": ev.xyz, "joints": ev.joints, "confidence": ev.confidence, "flow": flow}


def labelled_clips(work: Path, only: list[str] | None = None) -> list[dict]:
    """Every labelled clip (or those named in ``only``): its evidence and labels (N, 4) (1 on, 0 off, −1 unscored)."""
    out = []
    for scene in route_scenes(only):
        d = clip_data(scene.name, scene / "clip.mp4", PipelineConfig(wall=scene_wall_config(scene)), work)
        truth = np.load(scene / "truth.npz", allow_pickle=False)
        out.append({"name": scene.name, "real": False, "labels": truth["in_contact"].astype(int), **d})
    for labels in sorted(LABELS.glob("*_intervals.csv")):
        name = labels.name.removesuffix("_intervals.csv")
        clip = CLIPS / f"{name}.mp4"
        if not clip.is_file() or (only is not None and name not in only):
            continue
        d = clip_data(name, clip, load_pipeline_config(wall=WALLS.get(name)), work)
        out.append({"name": name, "real": True, "labels": read_interval_labels(labels, len(d["t"])), **d})
    return out


def samples(clip: dict, contacts: ContactsConfig, synthetic_weight: float = 1.0) -> list[LabelledLimb]:
    """The clip's four limbs as training samples; every clip weighs the same in the fit (its frames
    count 1 / its labelled frames), a synthetic one ``synthetic_weight`` times that."""
    if "features" not in clip:
        clip["features"], clip["weights"] = limb_features(clip["t"], clip["xyz"], clip["joints"], clip["confidence"],
                                                          flow_speed=clip["flow"],
                                                          min_confidence=contacts.min_confidence)  # fmt: skip
    dt = float(np.median(np.diff(clip["t"])))
    states = np.where(clip["labels"] == 1, 0, np.where(clip["labels"] == 0, 1, -1))  # label on -> state ON (0)
    weight = (1.0 if clip["real"] else synthetic_weight) / max(1, int((states >= 0).sum()))
    return [LabelledLimb(clip["name"], j, clip["features"][:, j], clip["weights"][:, j], states[:, j], dt, weight)
            for j in range(4)]  # fmt: skip


def fitted(train: list[LabelledLimb], hyper: dict) -> ContactModel:
    """The model fitted on ``train`` with the hyper-parameters ``hyper`` (features, emission_scale,
    adapt_prior_frames)."""
    return fit_contact_model(train, hyper["features"], emission_scale=hyper["emission_scale"],
                             adapt_prior_frames=hyper["adapt_prior_frames"],
                             visibility_power=hyper["visibility_power"],
                             feature_index={f: i for i, f in enumerate(FEATURES)})  # fmt: skip


def held_out(clips: list[dict], k: int, hyper: dict, contacts: ContactsConfig) -> dict:
    """Scores of clip ``k`` decoded with the model fitted on every other clip."""
    train = [s for i, c in enumerate(clips) if i != k for s in samples(c, contacts, hyper["synthetic_weight"])]
    model = fitted(train, hyper)
    c = clips[k]
    found = detect_contacts(c["t"], c["xyz"], c["confidence"], contacts, joints=c["joints"], flow_speed=c["flow"],
                            model=model)  # fmt: skip
    return score_limbs(found.hold_per_frame >= 0, c["labels"], LIMBS)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--work", type=Path, default=Path("/tmp/fit_contacts"))
    p.add_argument("--out", type=Path, default=None)
    p.add_argument("--write-model", action="store_true")
    p.add_argument("--clips", nargs="*", default=None, help="only these clips (scene or real clip names)")
    args = p.parse_args()
    contacts = ContactsConfig()
    clips = labelled_clips(args.work, args.clips)
    real = [k for k, c in enumerate(clips) if c["real"]] or list(range(len(clips)))
    values = (FEATURE_SETS, EMISSION_SCALES, ADAPT_PRIOR_FRAMES, SYNTHETIC_WEIGHTS, VISIBILITY_POWERS)
    grid = [dict(zip(HYPER, v, strict=True)) for v in itertools.product(*values)]
    runs = []
    for hyper in grid:
        scores = {c["name"]: held_out(clips, k, hyper, contacts) for k, c in enumerate(clips)}
        f1 = float(np.mean([scores[clips[k]["name"]]["all"]["f1"] for k in real]))
        runs.append({**hyper, "mean_real_f1": f1, "scores": scores})
    best = max(runs, key=lambda r: r["mean_real_f1"])
    hyper = {k: best[k] for k in HYPER}
    result = {
        "clips": [c["name"] for c in clips],
        "chosen": {**hyper, "mean_real_f1": best["mean_real_f1"]},
        "grid": [{**{k: r[k] for k in (*HYPER, "mean_real_f1")},
                  "per_clip_f1": {n: v["all"]["f1"] for n, v in r["scores"].items()},
                  "per_clip_support": {n: v["all"]["support_agreement"] for n, v in r["scores"].items()}}
                 for r in runs],
        "held_out": best["scores"],
    }  # fmt: skip
    if args.write_model:
        model = fitted([s for c in clips for s in samples(c, contacts, hyper["synthetic_weight"])], hyper)
        notes = {"chosen_by": "scripts/fit_contact_model.py (leave-one-clip-out, mean held-out real-clip event F1)",
                 "mean_held_out_real_f1": round(best["mean_real_f1"], 4)}  # fmt: skip
        model = replace(model, notes=notes)
        DEFAULT_MODEL_PATH.write_text(model.to_json())
        result["model"] = json.loads(model.to_json())
    text = json.dumps(result, indent=1)
    print(text)
    if args.out:
        args.out.write_text(text + "\n")


if __name__ == "__main__":
    main()
