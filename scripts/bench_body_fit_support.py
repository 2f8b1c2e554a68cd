"""Why the observed dynamics call a frame unsupported: per clip, each unsupported frame of the body
fit's motion (the bodyfit stage with the given settings, the dynamics kernel with its defaults)
put in one class, by the limb carrying most of the force it should not. Prints text.

    .venv/bin/python scripts/bench_body_fit_support.py [--work DIR] [--clips gym_bouldering cypher ...]
        [--bodyfit '{"calibration_passes": 0}'] [--dynamics '{"foot_mu": 1.0}'] [--contacts labels]

Classes, tried in this order:

- ``contacts``: that limb is off in the contacts stage's intervals but on in the hand labels
  (``fixtures/labels/<clip>_intervals.csv``, a hold, the floor or "unknown": any touch);
- ``accelerations``: the same poses held still (velocities and accelerations zero) are supported,
  so it is the fitted motion's second differences that need the limb;
- ``static pose``: even held still, the pose needs force at a limb the labels also have off, split by
  ``pipeline.dynamics._moment.moment_needed``: ``no forces`` (no contact forces in the cones of the limbs in
  contact hold the still pose: the extra moment it lacks, median, and that moment as a shift of the
  centre of mass along the wall's normal) or ``torques`` (such forces exist: the QP puts force at the
  free limb rather than pay the joint torques they need). "moving as fitted": the moment lacking with
  the fitted motion's centroidal momentum rate instead of a still pose.

Also: how many of the unsupported frames meet the centroidal balance with the limbs in contact (the
physics re-fit's test, ``pipeline/bodyfit/_refine.py``: the centre of mass as fitted, forces in the
cones, within 3 sigmas; there the QP still puts force at a free limb rather than pay the joint
torques), and the share with the hand labels as contacts (moving and held still).

``--contacts labels`` (an oracle, ``bench_body_fit_labels.py``): the body fit and the dynamics take the
HAND LABELS as the contacts (pins where a label names a hold of known position, every labelled touch
available), so the ``contacts`` class is empty and what is left is the fit's motion and pose.
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "scripts"))

from bench_body_fit import clip_config, upstream  # noqa: E402
from bench_body_fit_labels import labelled_contacts  # noqa: E402

from pipeline.body import LIMBS, BodyModel, body_data, build_body_model  # noqa: E402
from pipeline.bodyfit import BodyFitConfig  # noqa: E402
from pipeline.bodyfit import run_stage as run_bodyfit  # noqa: E402
from pipeline.bodyfit._physics import centroidal_fit  # noqa: E402
from pipeline.contacts._labels import read_interval_labels  # noqa: E402
from pipeline.dynamics import DynamicsConfig  # noqa: E402
from pipeline.dynamics._derivatives import finite_differences  # noqa: E402
from pipeline.dynamics._inverse import ContactSpec, IDResult  # noqa: E402
from pipeline.dynamics._io import hook_frames, read_intervals, read_trajectory  # noqa: E402
from pipeline.dynamics._moment import moment_needed  # noqa: E402
from pipeline.dynamics._terms import dynamics_terms  # noqa: E402
from pipeline.dynamics._trajectory import configured_contacts, regular_dt, solve_configured  # noqa: E402
from pipeline.dynamics._weights import analysis_availability  # noqa: E402
from pipeline.pose2d import load_pose2d  # noqa: E402
from pipeline.wall import load_wall  # noqa: E402

LABELS = ROOT / "fixtures" / "labels"
UNSUPPORTED = 2


def labelled_intervals(states: np.ndarray, t: np.ndarray, out: Path) -> None:
    """Write the labels' touches (any state but off) as a dynamics intervals CSV (limb, t_start, t_end)."""
    with open(out, "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["limb", "t_start", "t_end"])
        for j, limb in enumerate(LIMBS):
            on = np.r_[False, states[:, j] != 0, False]
            starts, ends = np.flatnonzero(np.diff(on.astype(int)) == 1), np.flatnonzero(np.diff(on.astype(int)) == -1)
            for a, b in zip(starts, ends - 1, strict=True):
                writer.writerow([limb, f"{t[a]:.4f}", f"{t[b]:.4f}"])


def dynamics(body: BodyModel, trajectory: Path, intervals: Path, normal: np.ndarray, still: bool,
             config: DynamicsConfig) -> IDResult:  # fmt: skip
    """The dynamics kernel's result on ``trajectory``; ``still``: velocities and accelerations set to zero."""
    t, q = read_trajectory(trajectory, body.nq)
    contacts = contact_spec(body, trajectory, intervals, normal, config)
    v, a = finite_differences(body, q, regular_dt(t))
    if still:
        v, a = np.zeros_like(v), np.zeros_like(a)
    return solve_configured(body, dynamics_terms(body, body_data(body), q, v, a), contacts, config)


def contact_spec(body: BodyModel, trajectory: Path, intervals: Path, normal: np.ndarray,
                 config: DynamicsConfig) -> ContactSpec:  # fmt: skip
    """The contacts the dynamics kernel uses on ``trajectory`` with ``intervals``."""
    t, _ = read_trajectory(trajectory, body.nq)
    alpha = analysis_availability(t, read_intervals(intervals), config.transition_s)
    return configured_contacts(alpha, config, normal, hook_frames(intervals, t))


def breakdown(name: str, work: Path, settings: BodyFitConfig, dyn: DynamicsConfig, contacts: str = "stage") -> str:
    config, clip, _ = clip_config(name)
    config = config.model_copy(update={"bodyfit": settings})
    arts = upstream(clip, config, work / name)
    body, normal = build_body_model(config.climber), load_wall(arts["wall"]).normal
    video_t = load_pose2d(arts["pose2d"]).t
    with tempfile.TemporaryDirectory() as tmp:
        if contacts == "labels":
            arts = arts | {"contacts": labelled_contacts(name, arts, Path(tmp) / "contacts_labels", config.contacts)}
        run_bodyfit(settings, dyn, inputs=arts, out=Path(tmp) / "bodyfit")
        trajectory, intervals = Path(tmp) / "bodyfit" / "trajectory.npz", arts["contacts"].file("intervals.csv")
        t, q = read_trajectory(trajectory, body.nq)
        spec = contact_spec(body, trajectory, intervals, normal, dyn)
        moving, still = (dynamics(body, trajectory, intervals, normal, s, dyn) for s in (False, True))
        label_file = LABELS / f"{name}_intervals.csv"
        states = read_interval_labels(label_file, len(video_t)) if label_file.is_file() else None
        if states is not None:
            labelled = Path(tmp) / "labels.csv"
            labelled_intervals(states, video_t, labelled)
            by_labels = [dynamics(body, trajectory, labelled, normal, s, dyn) for s in (False, True)]
        alpha = analysis_availability(t, read_intervals(intervals), dyn.transition_s)
    frames = np.clip(np.searchsorted(video_t, t - 1e-6), 0, len(video_t) - 1)
    off_force = np.linalg.norm(np.nan_to_num(moving.f), axis=2) * (alpha <= 0)
    unsupported = np.flatnonzero(moving.status == UNSUPPORTED)
    classes: dict[str, list[str]] = {"contacts": [], "accelerations": [], "static pose": []}
    static = []
    for k in unsupported:
        limb = int(off_force[k].argmax())
        if states is not None and states[frames[k], limb] != 0:
            classes["contacts"].append(LIMBS[limb])
        elif still.status[k] != UNSUPPORTED:
            classes["accelerations"].append(LIMBS[limb])
        else:
            classes["static pose"].append(LIMBS[limb])
            static.append(k)
    static = np.array(static, int)
    moment = moment_needed(body, q[static], _take(spec, static))
    v, a = finite_differences(body, q, regular_dt(t))
    moving_moment = moment_needed(body, q[static], _take(spec, static), v[static], a[static])
    n = len(t)
    lines = [f"{name}: {n} frames of the climb proper, unsupported {len(unsupported) / n:.1%} "
             f"(held still: {(still.status == UNSUPPORTED).mean():.1%})"]  # fmt: skip
    for label, limbs in classes.items():
        per_limb = ", ".join(f"{limb} {limbs.count(limb)}" for limb in LIMBS if limbs.count(limb))
        lines.append(f"  {label:14s} {len(limbs):4d} frames ({len(limbs) / n:5.1%})  {per_limb}")
    none = ~np.isfinite(moment).all(axis=1)  # no limb in contact
    lacking = (np.linalg.norm(np.nan_to_num(moment), axis=1) > 1.0) & ~none  # N m
    line = f"    no forces {int(lacking.sum() + none.sum()):4d} frames ({int(none.sum())} with no limb in contact), "
    line += f"torques {int((~lacking & ~none).sum()):4d}"
    if lacking.any():
        shift = 100 * np.nanmedian(moment[lacking, 0]) / (body.mass * 9.81 * normal[2])
        moving_median = np.nanmedian(np.linalg.norm(moving_moment[lacking], axis=1))
        line += (f"; moment lacking median {np.nanmedian(np.linalg.norm(moment[lacking], axis=1)):.0f} N m "
                 f"(moving as fitted: {moving_median:.0f} N m), as a shift of the centre of mass along the normal "
                 f"{shift:+.1f} cm")  # fmt: skip
    lines.append(line)
    available = (alpha > 0).sum(axis=1)[unsupported]
    lines.append("  limbs in contact in the unsupported frames: "
                 + ", ".join(f"{c}: {int((available == c).sum())}" for c in range(5)))  # fmt: skip
    met = balance_met(body, t, q, spec, normal, settings)[unsupported]
    free_force = moving.unsupported_force[unsupported]
    lines.append(f"  centroidal balance met (the physics re-fit's measure) in {met.mean() * len(unsupported) / n:.1%} "
                 f"(free limbs' force median {np.median(free_force[met]) if met.any() else np.nan:.0f} N), "
                 f"not met in {(~met).mean() * len(unsupported) / n:.1%}")  # fmt: skip
    if states is not None:
        share = [float((r.status == UNSUPPORTED).mean()) for r in by_labels]
        lines.append(f"  with the hand labels as contacts: unsupported {share[0]:.1%} (held still: {share[1]:.1%})")
    return "\n".join(lines)


def balance_met(body: BodyModel, t: np.ndarray, q: np.ndarray, spec: ContactSpec, normal: np.ndarray,
                settings: BodyFitConfig) -> np.ndarray:  # fmt: skip
    """(N,) bool: frames whose centroidal balance forces of the limbs in contact (in their cones) meet within
    3 sigmas with the centre of mass as fitted: the physics re-fit's test of a frame (``_refine.py``)."""
    held = settings.model_copy(update={"physics_com_sigma_m": 1e-5, "physics_depth_sigma_m": 1e-5,
                                       "physics_robust_scale": 1e6})  # fmt: skip
    rays = np.tile(np.asarray(normal, float), (len(t), 1))  # c is held in every direction: any ray will do
    fit = centroidal_fit(body, q, regular_dt(t), spec, rays, (normal, 0.0), held)
    return fit.carried(settings.physics_force_balance_sigma_n, settings.physics_moment_sigma_nm)


def _take(spec: ContactSpec, frames: np.ndarray) -> ContactSpec:
    """``spec`` of ``frames`` only."""
    n = len(spec.weights)
    normals = np.broadcast_to(spec.normals, (n, *np.shape(spec.normals)[-2:]))[frames]
    mu = np.broadcast_to(spec.mu, (n, np.shape(spec.mu)[-1]))[frames]
    return ContactSpec(spec.weights[frames], spec.available[frames], normals, mu, spec.unilateral, spec.n_facets)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--work", type=Path, default=Path(tempfile.gettempdir()) / "climbtime_bench_body_fit")
    parser.add_argument("--clips", nargs="*", default=["gym_bouldering", "cypher", "moonboard_bluebird"])
    parser.add_argument("--bodyfit", type=json.loads, default={}, help="BodyFitConfig fields to override, JSON")
    parser.add_argument("--dynamics", type=json.loads, default={}, help="DynamicsConfig fields to override, JSON")
    parser.add_argument("--contacts", choices=("stage", "labels"), default="stage",
                        help="labels: the hand labels as the contacts (an oracle; module docstring)")  # fmt: skip
    args = parser.parse_args()
    settings, dyn = BodyFitConfig(**args.bodyfit), DynamicsConfig(**args.dynamics)
    for name in args.clips:
        print(breakdown(name, args.work, settings, dyn, args.contacts), flush=True)


if __name__ == "__main__":
    main()
