"""Is eq. 3.8's weight on a free limb (10^4) what makes the observed dynamics call a frame unsupported?

    .venv/bin/python scripts/bench_body_fit_off_hold.py [--work DIR] [--clips gym_bouldering cypher ...]

Per clip (the body fit with its defaults; the contacts stage's intervals, then the hand labels'), each
frame the dynamics kernel reports unsupported is solved again with only the limbs in contact as
unknowns (a free limb's force held at zero): without torque bounds, and with |tau| at most 1x and 2x
the table 3.1 limits (``torque_bounds``). Prints the unsupported share each way, and for the frames
that the unbounded re-solve carries, the largest joint torque over its limit (median over those
frames) before and after. If the limbs in contact carried those frames within human torques, the
weight would be what is wrong; a share that falls only without bounds means the frames need
torques no climber has.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "scripts"))

from bench_body_fit import clip_config, upstream  # noqa: E402
from bench_body_fit_support import LABELS, UNSUPPORTED, contact_spec, labelled_intervals  # noqa: E402

from pipeline.body import BodyModel, body_data, build_body_model  # noqa: E402
from pipeline.bodyfit import BodyFitConfig  # noqa: E402
from pipeline.bodyfit import run_stage as run_bodyfit  # noqa: E402
from pipeline.contacts._labels import read_interval_labels  # noqa: E402
from pipeline.dynamics import ContactSpec, DynamicsConfig, DynamicsTerms, solve_id, torque_weights  # noqa: E402
from pipeline.dynamics._derivatives import finite_differences  # noqa: E402
from pipeline.dynamics._io import read_trajectory  # noqa: E402
from pipeline.dynamics._terms import dynamics_terms  # noqa: E402
from pipeline.dynamics._trajectory import regular_dt, solve_configured, torque_bounds  # noqa: E402
from pipeline.pose2d import load_pose2d  # noqa: E402
from pipeline.wall import load_wall  # noqa: E402


def in_contact_only(terms: DynamicsTerms, spec: ContactSpec, frames: np.ndarray, w_tau: np.ndarray,
                    tau_max: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """Joint torques (K, nv - 6) and status (K,) of ``frames`` solved with the available limbs only."""
    tau = np.full((len(frames), terms.h.shape[1] - 6), np.nan)
    status = np.full(len(frames), UNSUPPORTED, np.int8)
    n = len(spec.weights)
    normals = np.broadcast_to(spec.normals, (n, *np.shape(spec.normals)[-2:]))
    mu = np.broadcast_to(spec.mu, (n, np.shape(spec.mu)[-1]))
    for pattern in np.unique(spec.available[frames], axis=0):
        cols = np.flatnonzero(pattern)
        rows = np.flatnonzero((spec.available[frames] == pattern).all(axis=1))
        if not cols.size:
            continue
        k = frames[rows]
        sub = ContactSpec(spec.weights[k][:, cols], spec.available[k][:, cols], normals[k][:, cols], mu[k][:, cols],
                          spec.unilateral[cols], spec.n_facets)  # fmt: skip
        res = solve_id(DynamicsTerms(terms.h[k], terms.J[k][:, cols]), sub, w_tau, tau_max=tau_max)
        tau[rows], status[rows] = res.tau, res.status
    return tau, status


def measure(body: BodyModel, trajectory: Path, intervals: Path, normal: np.ndarray) -> str:
    config = DynamicsConfig()
    t, q = read_trajectory(trajectory, body.nq)
    v, a = finite_differences(body, q, regular_dt(t))
    terms = dynamics_terms(body, body_data(body), q, v, a)
    spec = contact_spec(body, trajectory, intervals, normal, config)
    weighted = solve_configured(body, terms, spec, config)
    frames = np.flatnonzero(weighted.status == UNSUPPORTED)
    limits, w_tau = torque_bounds(body, config.torque_limits), torque_weights(body, config.torque_weighting)
    parts = [f"unsupported {frames.size / len(t):.1%}"]
    carried = np.zeros(frames.size, bool)
    for label, bound in (("in contact only", None), ("within 1x limits", 1.0), ("within 2x", 2.0)):
        tau, status = in_contact_only(terms, spec, frames, w_tau, None if bound is None else bound * limits)
        parts.append(f"{label} {(frames.size - (status == 0).sum()) / len(t):.1%}")
        if bound is None:
            carried, tau_carried = status == 0, tau
    if carried.any():
        before = np.abs(weighted.tau[frames[carried]]) / limits
        after = np.abs(tau_carried[carried]) / limits
        parts.append(f"max |tau|/limit of the {int(carried.sum())} frames carried: median "
                     f"{np.median(before.max(1)):.1f} -> {np.median(after.max(1)):.1f}")  # fmt: skip
    return ", ".join(parts)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--work", type=Path, default=Path(tempfile.gettempdir()) / "climbtime_bench_body_fit")
    parser.add_argument("--clips", nargs="*", default=["gym_bouldering", "cypher", "moonboard_bluebird"])
    args = parser.parse_args()
    for name in args.clips:
        config, clip, _ = clip_config(name)
        arts = upstream(clip, config, args.work / name)
        body, normal = build_body_model(config.climber), load_wall(arts["wall"]).normal
        with tempfile.TemporaryDirectory() as tmp:
            run_bodyfit(BodyFitConfig(), inputs=arts, out=Path(tmp) / "bodyfit")
            trajectory = Path(tmp) / "bodyfit" / "trajectory.npz"
            print(f"{name} [contacts]: {measure(body, trajectory, arts['contacts'].file('intervals.csv'), normal)}")
            label_file = LABELS / f"{name}_intervals.csv"
            if label_file.is_file():
                video_t = load_pose2d(arts["pose2d"]).t
                labelled = Path(tmp) / "labels.csv"
                labelled_intervals(read_interval_labels(label_file, len(video_t)), video_t, labelled)
                print(f"{name} [labels]:   {measure(body, trajectory, labelled, normal)}", flush=True)


if __name__ == "__main__":
    main()
