"""Benchmark the ``bodyfit`` stage: speed, accuracy against the renderer's truth, and what it gives
the observed dynamics on real clips. Prints JSON.

    .venv/bin/python scripts/bench_body_fit.py [--work DIR] [--clips static_vertical pan_tall gym_bouldering ...]
        [--bodyfit '{"pin_sigma_m": 0.02}'] [--dynamics '{"foot_mu": 1.0}']   # settings other than the defaults, JSON
        [--contacts labels [--label-pins labels|limbs|stage|labels+stage]]   # an oracle: the HAND LABELS

Each clip runs video -> wall -> pose2d -> contacts -> keyposes through the stage framework (cached in
``--work``); then the body fit is timed alone (a fresh output folder) and the dynamics kernel runs on
its motion. Per clip:

- ``frames``, ``wall_s``, ``frames_per_s`` of the fit (one process; the machine's 1-minute load is
  ``load_1min``);
- synthetic scenes: ``mpjpe_cm`` (mean distance of the 18 joint origins from the truth body's over
  every frame), ``contact_error_cm`` (median distance of a limb the truth has in contact from its
  truth contact point);
- every clip: ``reprojection_px`` and ``reprojection_rel`` (median landmark error over fitted frames,
  px and over the torso length in px), ``pin_error_cm`` (median), ``status_counts``, ``physics`` (the
  physics re-fit's summary from ``bodyfit.json``: how far its centroidal fit moved the centre of mass,
  median and p90, m; null with ``--bodyfit '{"physics": false}'``);
- the observed dynamics over the climb proper: ``unsupported_share`` (frames whose contacts cannot
  carry the motion), ``peak_force_bw`` (largest total contact force over body weight), and the same
  over the quiet frames only (``peak_force_bw_quiet``: centre-of-mass acceleration <= 2 m/s², i.e.
  outside dynamic moves), ``max_residual``; ``tau_ratio_median`` / ``tau_ratio_p95``: per frame the
  largest joint torque the dynamics stage's QP chose over its table 3.1 bound (``torque_bounds``),
  median and p95 over the climb proper.

``--contacts labels`` is an oracle measurement, not the pipeline: it replaces the contacts stage's
output, for the body fit (its pins, the physics re-fit's availabilities) and for the dynamics, by
the HAND LABELS of ``fixtures/labels/<clip>_intervals.csv`` (``bench_body_fit_labels.py``: every
labelled touch is available; a limb is pinned where its label names a hold whose position is
known; ``--label-pins`` other pins, for how much the pins alone matter). It says how far the fit
and the observed dynamics get with the right contacts. Clips
without labels (the synthetic ones) keep the contacts stage's; each result says which it used
(``contacts``).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pinocchio as pin

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "scripts"))

from bench_body_fit_labels import has_labels, labelled_contacts  # noqa: E402
from score_contacts import CLIPS, SCENES, WALLS, scene_wall_config  # noqa: E402

from pipeline.body import ClimberConfig, body_data, build_body_model, com  # noqa: E402
from pipeline.bodyfit import BodyFitConfig, load_bodyfit  # noqa: E402
from pipeline.bodyfit import run_stage as run_bodyfit  # noqa: E402
from pipeline.cache import Artefact  # noqa: E402
from pipeline.config import PipelineConfig, load_pipeline_config  # noqa: E402
from pipeline.dynamics import DynamicsConfig, torque_bounds  # noqa: E402
from pipeline.dynamics._stage import run_files  # noqa: E402
from pipeline.runner import create_run_folder, run_stages  # noqa: E402
from pipeline.wall import load_wall  # noqa: E402

UPSTREAM = {"video", "wall", "pose2d", "contacts", "keyposes"}
#: Frames whose centre-of-mass acceleration is at most this are "quiet" (outside dynamic moves), m/s².
QUIET_ACCEL = 2.0


def upstream(clip: Path, config: PipelineConfig, run_dir: Path) -> dict[str, Artefact]:
    run = create_run_folder(run_dir, config, {"clip": clip})
    outcomes, _ = run_stages(run, only=UPSTREAM)
    return {o.name: Artefact(o.name, o.key, run_dir / o.name) for o in outcomes}


def truth_scores(scene: Path, q_fit: np.ndarray, climber: ClimberConfig) -> dict:
    z = np.load(scene / "truth.npz")
    meta = json.loads((scene / "truth.json").read_text())
    body = build_body_model(climber)
    data, names = body.model.createData(), meta["landmarks"]
    joints = [n for n in names if n in body.joint_names]
    rows = [names.index(n) for n in joints]
    errors, contact = [], []
    for k, q in enumerate(q_fit):
        pin.framesForwardKinematics(body.model, data, q)
        P = np.array([data.oMi[body.model.getJointId(n)].translation for n in joints])
        errors.append(np.linalg.norm(P - z["landmarks_W"][k, rows], axis=1).mean())
        C = np.array([data.oMf[f].translation for f in body.contact_frame_ids])
        on = z["in_contact"][k]
        contact += list(np.linalg.norm(C[on] - z["contacts_W"][k, on], axis=1))
    return {"mpjpe_cm": round(100 * float(np.mean(errors)), 2),
            "contact_error_cm": round(100 * float(np.median(contact)), 2) if contact else None}  # fmt: skip


def dynamics_scores(out: Path, contacts: Artefact, climber: ClimberConfig, wall_normal: np.ndarray,
                    settings: DynamicsConfig) -> dict:  # fmt: skip
    dyn = out / "dynamics"
    summary = run_files(settings, climber, out / "bodyfit" / "trajectory.npz",
                        contacts.file("intervals.csv"), dyn, wall_normal=wall_normal)  # fmt: skip
    z = np.load(dyn / "dynamics.npz")
    body = build_body_model(climber)
    weight = body.mass * 9.81
    force = np.linalg.norm(np.nan_to_num(z["f"]).reshape(len(z["t"]), 4, 3).sum(1), axis=1) / weight
    c = com(body, body_data(body), z["q"])
    dt = float(np.median(np.diff(z["t"])))
    accel = np.zeros(len(c))
    accel[1:-1] = np.linalg.norm(c[2:] - 2 * c[1:-1] + c[:-2], axis=1) / dt**2
    quiet = accel <= QUIET_ACCEL
    # the torques the dynamics stage's own QP chose: per frame the largest |tau| over its table 3.1 bound
    ratio = np.max(np.abs(z["tau"]) / torque_bounds(body, settings.torque_limits), axis=1)
    return {
        "unsupported_share": round(float((z["status"] == 2).mean()), 4),
        "peak_force_bw": round(float(force.max()), 2),
        "peak_force_bw_quiet": round(float(force[quiet].max()), 2) if quiet.any() else None,
        "quiet_share": round(float(quiet.mean()), 3),
        "max_residual": summary["max_residual"],
        "tau_ratio_median": round(float(np.nanmedian(ratio)), 2),
        "tau_ratio_p95": round(float(np.nanpercentile(ratio, 95)), 2),
    }


def bench(name: str, work: Path, config: PipelineConfig, clip: Path, scene: Path | None,
          contacts: str = "stage", label_pins: str = "labels") -> dict:  # fmt: skip
    """One clip's numbers (module docstring); ``config.dynamics`` is the observed dynamics' setting;
    ``contacts`` "labels": the hand labels as the contacts where the clip has them (an oracle), the
    pins from ``label_pins`` (``bench_body_fit_labels.labelled_contacts``' ``holds_from``)."""
    arts = upstream(clip, config, work / name)
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        used = "labels" if contacts == "labels" and has_labels(name) else "stage"
        if used == "labels":
            arts = arts | {"contacts": labelled_contacts(name, arts, out / "contacts_labels", config.contacts,
                                                             label_pins)}  # fmt: skip
        t_cpu = time.process_time()
        t0 = time.perf_counter()
        run_bodyfit(config.bodyfit, config.dynamics, inputs=arts, out=out / "bodyfit")
        wall_s, cpu_s = time.perf_counter() - t0, time.process_time() - t_cpu
        summary = json.loads((out / "bodyfit" / "bodyfit.json").read_text())
        fit = load_bodyfit(Artefact("bodyfit", "bench", out / "bodyfit"))
        ok = fit.fitted
        result = {
            "contacts": used if used == "stage" else f"labels, {label_pins} pins", "frames": summary["frames"],
            "wall_s": round(wall_s, 2), "cpu_s": round(cpu_s, 2),
            "frames_per_s": round(summary["frames"] / wall_s, 1),
            "status_counts": summary["status_counts"], "camera_approximate": summary["camera"]["approximate"],
            "reprojection_px": round(float(np.nanmedian(fit.quality["reprojection_px"][ok])), 2),
            "reprojection_rel": round(float(np.nanmedian(fit.quality["reprojection_rel"][ok])), 4),
            "pin_error_cm": round(100 * float(np.nanmedian(fit.quality["pin_error_m"])), 2),
            "physics": summary["physics"],
        }  # fmt: skip
        if scene is not None:
            result |= truth_scores(scene, fit.q, config.climber)
        result |= dynamics_scores(out, arts["contacts"], config.climber, load_wall(arts["wall"]).normal,
                                  config.dynamics)  # fmt: skip
    return result


def clip_config(name: str) -> tuple[PipelineConfig, Path, Path | None]:
    if (SCENES / name / "truth.npz").is_file():
        scene = SCENES / name
        meta = json.loads((scene / "truth.json").read_text())
        climber = ClimberConfig(**{k: meta["climber"][k] for k in ("mass_kg", "height_m", "sex")})
        return PipelineConfig(wall=scene_wall_config(scene), climber=climber), scene / "clip.mp4", scene
    return load_pipeline_config(wall=WALLS.get(name)), CLIPS / f"{name}.mp4", None


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--work", type=Path, default=Path(tempfile.gettempdir()) / "climbtime_bench_body_fit")
    parser.add_argument("--clips", nargs="*", default=["static_vertical", "pan_tall", "gym_bouldering", "cypher",
                                                         "moonboard_bluebird"])  # fmt: skip
    parser.add_argument("--bodyfit", type=json.loads, default={}, help="BodyFitConfig fields to override, JSON")
    parser.add_argument("--dynamics", type=json.loads, default={}, help="DynamicsConfig fields to override, JSON")
    parser.add_argument("--contacts", choices=("stage", "labels"), default="stage",
                        help="labels: the hand labels as the contacts where a clip has them (an oracle, not the "
                             "pipeline; module docstring)")  # fmt: skip
    parser.add_argument("--label-pins", choices=("labels", "limbs", "stage", "labels+stage"), default="labels",
                        help="with --contacts labels, where the pins come from (bench_body_fit_labels.py)")  # fmt: skip
    args = parser.parse_args()
    settings, dynamics = BodyFitConfig(**args.bodyfit), DynamicsConfig(**args.dynamics)
    results = {}
    for name in args.clips:
        config, clip, scene = clip_config(name)
        config = config.model_copy(update={"bodyfit": settings, "dynamics": dynamics})
        if not clip.is_file():
            results[name] = {"skipped": f"{clip} not found"}
            continue
        results[name] = bench(name, args.work, config, clip, scene, args.contacts, args.label_pins)
    fitted = [r for r in results.values() if "frames" in r]
    total_frames = sum(r["frames"] for r in fitted)
    total_s = sum(r["wall_s"] for r in fitted)
    print(json.dumps({"clips": results, "frames_per_s": round(total_frames / total_s, 1) if total_s else None,
                      "config": settings.model_dump(mode="json"), "dynamics": dynamics.model_dump(mode="json"),
                      "load_1min": os.getloadavg()[0]},
                     indent=1))  # fmt: skip


if __name__ == "__main__":
    main()
