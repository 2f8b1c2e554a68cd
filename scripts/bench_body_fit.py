"""Benchmark the ``bodyfit`` stage: speed, accuracy against the renderer's truth, and what it gives
the observed dynamics on real clips. Prints JSON.

    .venv/bin/python scripts/bench_body_fit.py [--work DIR] [--clips static_vertical pan_tall gym_bouldering ...]
        [--bodyfit '{"pin_sigma_m": 0.02}'] [--dynamics '{"foot_mu": 1.0}']   # settings other than the defaults, JSON
        [--contacts labels [--label-pins labels|limbs|stage|labels+stage]]   # an oracle: the HAND LABELS
        [--fronto-parallel]   # synthetic scenes through the wall's fronto-parallel fallback, not their references
        [--climber-height-px H]   # a fronto-parallel wall's scale given (wall.yaml's climber_height_px)

Each clip runs video -> wall -> pose2d -> contacts -> keyposes through the stage framework (cached in
``--work``); then the body fit is timed alone (a fresh output folder) and the dynamics kernel runs on
its motion. Per clip:

- ``frames``, ``wall_s``, ``frames_per_s`` of the fit (one process; the machine's 1-minute load is
  ``load_1min``);
- synthetic scenes: ``mpjpe_cm`` (mean distance of the 18 joint origins from the truth body's over
  every frame), ``contact_error_cm`` (median distance of a limb the truth has in contact from its
  truth contact point);
- every clip: ``reprojection_px`` and ``reprojection_rel`` (median landmark error over fitted frames,
  px and over the torso length in px), ``reprojection_rel_by_landmark`` (the same per BlazePose
  landmark: which ones the fit does not follow), ``pin_error_cm`` (median), ``status_counts``,
  ``physics`` (the physics re-fit's summary from ``bodyfit.json``: how far its centroidal fit moved
  the centre of mass, median and p90, m; null with ``--bodyfit '{"physics": false}'``),
  ``com_off_wall_m`` (median over fitted frames of the fitted centre of mass's distance out of the
  wall plane; synthetic scenes also ``truth_com_off_wall_m``, the truth body's) and, on a
  fronto-parallel wall, ``wall_px_per_m`` (the scale the wall stage took from the 2D pose);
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

``--fronto-parallel`` maps the synthetic scenes as a clip without references (``wall.yaml`` type
``fronto_parallel``, its scale from the 2D pose, as ``gym_bouldering`` and ``cypher`` are): how far
that fallback's depth is off where the truth is known (``com_off_wall_m`` against the truth's; the
MPJPE then also holds the fallback's frame error). ``--climber-height-px`` gives such a wall its scale
instead (``wall.yaml``'s ``fronto_parallel.climber_height_px``: how the depth of the wall behind the
body changes what the fit and the dynamics find).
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

from pipeline.body import POSE_LANDMARK_NAMES, ClimberConfig, body_data, build_body_model, com  # noqa: E402
from pipeline.bodyfit import BodyFitConfig, load_bodyfit  # noqa: E402
from pipeline.bodyfit import run_stage as run_bodyfit  # noqa: E402
from pipeline.bodyfit._stage import BodyFitArtefact  # noqa: E402
from pipeline.cache import Artefact  # noqa: E402
from pipeline.config import PipelineConfig, load_pipeline_config  # noqa: E402
from pipeline.dynamics import DynamicsConfig, torque_bounds  # noqa: E402
from pipeline.dynamics._stage import run_files  # noqa: E402
from pipeline.runner import create_run_folder, run_stages  # noqa: E402
from pipeline.wall import WallConfig, load_wall  # noqa: E402
from pipeline.wall._geometry import wall_normal  # noqa: E402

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


def landmark_errors(fit: BodyFitArtefact) -> dict[str, float]:
    """Per fitted BlazePose landmark, its median reprojection error over the fitted frames, over the
    clip's torso length in px (the fit's ``reprojection_rel`` is the median of these per frame)."""
    ok = fit.fitted
    torso = np.nanmedian(fit.quality["reprojection_px"][ok] / fit.quality["reprojection_rel"][ok])
    error = np.nanmedian(fit.quality["landmark_error_px"][ok], axis=0) / torso
    return {POSE_LANDMARK_NAMES[int(i)]: round(float(e), 4) for i, e in zip(fit.landmark_index, error, strict=True)}


def wall_depth(fit: BodyFitArtefact, wall: Artefact, climber: ClimberConfig, scene: Path | None) -> dict:
    """How far out of the wall the fit puts the centre of mass (median over fitted frames, m), the
    truth body's on a synthetic scene, and a fronto-parallel wall's scale (px/m) from the 2D pose."""
    body, model = build_body_model(climber), load_wall(wall)
    c = com(body, body_data(body), fit.q[fit.fitted])
    out = {"com_off_wall_m": round(float(np.median((c - model.point) @ model.normal)), 3)}
    scale = json.loads(wall.file("wall.json").read_text()).get("scale")
    if scale:
        out["wall_px_per_m"] = round(float(scale["px_per_m"]), 1)
    if scene is not None:
        meta = json.loads((scene / "truth.json").read_text())
        truth = np.load(scene / "truth.npz")["com_W"] @ wall_normal(meta["wall"].get("tilt_deg", 0.0))
        out["truth_com_off_wall_m"] = round(float(np.median(truth)), 3)
    return out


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
            "reprojection_rel_by_landmark": landmark_errors(fit),
            "pin_error_cm": round(100 * float(np.nanmedian(fit.quality["pin_error_m"])), 2),
            "physics": summary["physics"],
        }  # fmt: skip
        result |= wall_depth(fit, arts["wall"], config.climber, scene)
        if scene is not None:
            result |= truth_scores(scene, fit.q, config.climber)
        result |= dynamics_scores(out, arts["contacts"], config.climber, load_wall(arts["wall"]).normal,
                                  config.dynamics)  # fmt: skip
    return result


def clip_config(name: str, fronto_parallel: bool = False) -> tuple[PipelineConfig, Path, Path | None]:
    """A clip's configuration, video and truth folder (None: a real clip); ``fronto_parallel``: a
    synthetic scene mapped as a clip without references (the wall's fallback)."""
    if (SCENES / name / "truth.npz").is_file():
        scene = SCENES / name
        meta = json.loads((scene / "truth.json").read_text())
        climber = ClimberConfig(**{k: meta["climber"][k] for k in ("mass_kg", "height_m", "sex")})
        wall = scene_wall_config(scene)
        if fronto_parallel:
            wall = WallConfig(type="fronto_parallel", tracking=wall.tracking)
        return PipelineConfig(wall=wall, climber=climber), scene / "clip.mp4", scene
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
    parser.add_argument("--fronto-parallel", action="store_true",
                        help="synthetic scenes by the wall's fronto-parallel fallback (module docstring)")  # fmt: skip
    parser.add_argument("--climber-height-px", type=float, default=None,
                        help="fronto-parallel walls: their scale, the climber's standing height in px")  # fmt: skip
    args = parser.parse_args()
    settings, dynamics = BodyFitConfig(**args.bodyfit), DynamicsConfig(**args.dynamics)
    work = args.work / "fronto_parallel" if args.fronto_parallel else args.work  # its own cached front ends
    if args.climber_height_px is not None:
        work = work / f"climber_height_px_{args.climber_height_px:g}"
    results = {}
    for name in args.clips:
        config, clip, scene = clip_config(name, args.fronto_parallel)
        config = config.model_copy(update={"bodyfit": settings, "dynamics": dynamics})
        if args.climber_height_px is not None and config.wall.type == "fronto_parallel":
            scale = config.wall.fronto_parallel.model_copy(update={"climber_height_px": args.climber_height_px})
            config = config.model_copy(update={"wall": config.wall.model_copy(update={"fronto_parallel": scale})})
        if not clip.is_file():
            results[name] = {"skipped": f"{clip} not found"}
            continue
        results[name] = bench(name, work, config, clip, scene, args.contacts, args.label_pins)
    fitted = [r for r in results.values() if "frames" in r]
    total_frames = sum(r["frames"] for r in fitted)
    total_s = sum(r["wall_s"] for r in fitted)
    print(json.dumps({"clips": results, "frames_per_s": round(total_frames / total_s, 1) if total_s else None,
                      "config": settings.model_dump(mode="json"), "dynamics": dynamics.model_dump(mode="json"),
                      "load_1min": os.getloadavg()[0]},
                     indent=1))  # fmt: skip


if __name__ == "__main__":
    main()
