"""A MEASUREMENT, not a pipeline feature: does a full-body physics correction (PhysCap's last stage,
Shimada et al. 2020) carry the real clips' swings (issue #16), and what does it cost in agreement with
the video? Prints JSON.

    .venv/bin/python scripts/bench_body_fit_fullbody.py [--work DIR] [--clips gym_bouldering cypher ...]
        [--contacts stage labels] [--torque-scale 1 2] [--bandwidth 10] [--w-tau 0.1] [--w-f 0.01] [--w-contact 100]

Per clip and contacts source (``stage``: the contacts stage's; ``labels``: the HAND LABELS, an oracle, as
``bench_body_fit.py --contacts labels``; clips without labels are run with ``stage`` only):

1. the kinematic fit (the ``bodyfit`` stage, its defaults: physics re-fit off) and its motion for the
   dynamics (``trajectory.npz``: the climb proper at the regular step);
2. the correction, frame by frame at that step, from the kinematic fit's first pose at rest: one dense
   QP (proxsuite) in the joint accelerations a (nv), the joint torques tau (nv - 6) and the contact
   forces f of the limbs the dynamics stage has available in that frame (its eq. 3.8 availabilities,
   its feet's cones and heel hooks: ``pipeline.dynamics``' ``configured_contacts``):

       min |a - a_ref|^2 + w_contact sum_i |J_i a + Jdot_i v - p''_i,ref|^2
           + w_tau sum (tau / tau_max)^2 + w_f sum (f / body weight)^2
       s.t. M(q) a + h(q, v) = S^T tau + J^T f   (the 6 root rows have no torque),
            a foot's f in its cone, |tau| <= c tau_max  (tau_max: the dynamics' torque_bounds, table 3.1)
       a_ref = a_kin + k_p (q_kin - q) + k_d (v_kin - v),  k_p = omega^2, k_d = 2 omega (critical damping)

   (p''_i,ref: the same PD on limb i's contact point toward the kinematic fit's, for each limb with
   force available, so that a hand on a hold does not slide with the body: without it, ``--w-contact
   0``, the body falls along with its "holds" when the torques bind) with q_kin, v_kin, a_kin the
   kinematic fit's, differenced as the dynamics stage does
   (``finite_differences``); then v += a dt, q = integrate(q, v dt) (so the dynamics stage's own
   finite differences of the corrected q give back exactly these v and a);
3. scores of the corrected motion: ``reprojection_rel`` (the median landmark error over fitted frames,
   % of the torso: the stage's own ``fit_quality`` with its evidence and calibrated landmarks, the
   corrected q interpolated to the video frames of the climb proper, the kinematic fit elsewhere;
   ``reprojection_rel_climb`` the same over the climb proper only), ``mpjpe_cm`` on the synthetic
   scenes (``bench_body_fit.truth_scores``), the drift from the kinematic fit (centre of mass, m;
   joints: per frame the RMS of the actuated joints' tangent difference, deg; median / p90 / max),
   the QP's torques (per frame the largest |tau| / tau_max: median, p95, share of frames above 1);
4. the dynamics stage's own kernel (``bench_body_fit.dynamics_scores``) on the kinematic and on the
   corrected motion: unsupported share, peak force all / quiet, Newton-Euler residual; the dynamics'
   torques over their limits and the force its QP puts on free limbs (median over its unsupported
   frames); ``dynamics_accel_vs_qp_max_abs``: its finite-difference accelerations of the corrected q
   against the QP's (the same motion, to rounding);
5. ``cpu_s``: CPU seconds of the correction alone (``time.process_time``), with the 1-minute load.

The kinematic fit's reprojection recomputed here is checked against the stage's own (bodyfit.npz).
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
import proxsuite
import quadprog

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "scripts"))

from bench_body_fit import clip_config, dynamics_scores, truth_scores, upstream  # noqa: E402
from bench_body_fit_labels import has_labels, labelled_contacts  # noqa: E402

from pipeline.body import body_data, build_body_model, com  # noqa: E402
from pipeline.bodyfit import BodyFitConfig, load_bodyfit  # noqa: E402
from pipeline.bodyfit import run_stage as run_bodyfit  # noqa: E402
from pipeline.bodyfit._evidence import frame_evidence, torso_scale  # noqa: E402
from pipeline.bodyfit._quality import fit_quality  # noqa: E402
from pipeline.bodyfit._stage import _wall_offset  # noqa: E402
from pipeline.bodyfit._terms import make_fit_model  # noqa: E402
from pipeline.cache import Artefact  # noqa: E402
from pipeline.contacts import load_contacts  # noqa: E402
from pipeline.dynamics import DynamicsConfig, finite_differences  # noqa: E402
from pipeline.dynamics._io import hook_frames, read_intervals  # noqa: E402
from pipeline.dynamics._trajectory import configured_contacts, regular_dt, torque_bounds  # noqa: E402
from pipeline.dynamics._weights import analysis_availability  # noqa: E402
from pipeline.pose2d import load_pose2d  # noqa: E402
from pipeline.wall import load_wall  # noqa: E402
from pipeline.wall._camera import wall_cameras  # noqa: E402

N_ROOT = 6


def _contact_jacobians(body, data, q: np.ndarray) -> np.ndarray:
    """(nc, 3, nv) linear Jacobians of the contact points, world-aligned (as ``dynamics_terms``)."""
    pin.computeJointJacobians(body.model, data, q)
    return np.array([pin.getFrameJacobian(body.model, data, f, pin.LOCAL_WORLD_ALIGNED)[:3]
                     for f in body.contact_frame_ids])  # fmt: skip


def _contact_points(body, data, q: np.ndarray) -> np.ndarray:
    """(4, 3) the contact points in W."""
    pin.framesForwardKinematics(body.model, data, q)
    return np.array([data.oMf[f].translation for f in body.contact_frame_ids])


def _point_motion(body, data, q: np.ndarray, v: np.ndarray, limbs: np.ndarray):
    """Positions (n, 3), velocities (n, 3) and J-dot v (3 n,) of the contact points ``limbs``, world-aligned."""
    pin.forwardKinematics(body.model, data, q, v, np.zeros(body.nv))
    pin.updateFramePlacements(body.model, data)
    ids = [body.contact_frame_ids[i] for i in limbs]
    world = pin.LOCAL_WORLD_ALIGNED
    p = np.array([data.oMf[f].translation for f in ids])
    pv = np.array([pin.getFrameVelocity(body.model, data, f, world).linear for f in ids])
    jdv = np.concatenate([pin.getFrameClassicalAcceleration(body.model, data, f, world).linear for f in ids])
    return p, pv, jdv


def _solve_frame(H, g, A, b, cones, nv: int, nt: int, c: float) -> np.ndarray | None:
    """min 1/2 x'Hx + g'x, A x = b, cones x <= 0, |x[nv:nv+nt]| <= c: proxsuite, quadprog where it fails."""
    nx = len(g)
    box = np.zeros((nt, nx))
    box[:, nv : nv + nt] = np.eye(nt)
    C = np.concatenate([cones, box])
    lower = np.r_[np.full(len(cones), -1e20), np.full(nt, -c)]
    upper = np.r_[np.zeros(len(cones)), np.full(nt, c)]
    res = proxsuite.proxqp.dense.solve(H, g, A, b, C, lower, upper, eps_abs=1e-9, eps_rel=0.0, max_iter=100000)
    if res.info.status == proxsuite.proxqp.QPSolverOutput.PROXQP_SOLVED:
        return res.x.copy()
    try:
        G = np.concatenate([A, -cones, box, -box])
        rhs = np.r_[b, np.zeros(len(cones)), np.full(2 * nt, -c)]
        return quadprog.solve_qp(H, -g, G.T, rhs, len(b))[0]
    except ValueError:
        return None


def correct_motion(body, t: np.ndarray, q_kin: np.ndarray, contacts, tau_max: np.ndarray, *, torque_scale: float,
                   omega: float, w_tau: float, w_f: float, w_contact: float) -> dict:  # fmt: skip
    """The corrected motion q (N, nq) and the QP's torques (N, nv - 6) (module docstring, step 2)."""
    model, data = body.model, body_data(body)
    dt = regular_dt(t)
    v_kin, a_kin = finite_differences(body, q_kin, dt)
    n, nv = len(t), body.nv
    nt = nv - N_ROOT
    kp, kd = omega**2, 2.0 * omega
    weight = body.mass * 9.81
    facets = contacts.cone_rows(n)  # (N, n_unilateral, n_facets, 3), the unilateral limbs in order
    unilateral = list(np.flatnonzero(contacts.unilateral))
    p_kin = np.array([_contact_points(body, data, qk) for qk in q_kin])  # (N, 4, 3) the fit's limb points
    pv_kin = np.zeros_like(p_kin)
    pv_kin[1:] = np.diff(p_kin, axis=0) / dt
    pa_kin = np.zeros_like(p_kin)
    pa_kin[:-1] = np.diff(pv_kin, axis=0) / dt
    q, v = q_kin[0].copy(), np.zeros(nv)  # the dynamics' first velocity is 0
    out_q, out_tau, out_a = np.empty_like(q_kin), np.full((n, nt), np.nan), np.zeros((n, nv))
    out_q[0] = q
    failures: list[str] = []
    for k in range(n - 1):
        a_ref = a_kin[k] + kp * pin.difference(model, q, q_kin[k]) + kd * (v_kin[k] - v)
        M = pin.crba(model, data, q)
        M = np.triu(M) + np.triu(M, 1).T
        h = pin.nonLinearEffects(model, data, q, v)
        limbs = np.flatnonzero(contacts.available[k])
        J = _contact_jacobians(body, data, q)[limbs].reshape(-1, nv)
        m = J.shape[0]
        nx = nv + nt + m
        # unknowns scaled to O(1): a, tau / tau_max, f / body weight (proxsuite reported feasible problems
        # primal infeasible in N and N m with weights of 1e-5 and 1e-8 on their diagonal)
        H = np.diag(np.r_[np.ones(nv), np.full(nt, w_tau), np.full(m, w_f)])
        g = np.r_[-a_ref, np.zeros(nt + m)]
        if m and w_contact > 0:  # a limb on its hold stays where the fit has it (soft: the hold does not slide)
            p, pv, jdv = _point_motion(body, data, q, v, limbs)
            pa_ref = (pa_kin[k, limbs] + kp * (p_kin[k, limbs] - p) + kd * (pv_kin[k, limbs] - pv)).ravel()
            H[:nv, :nv] += w_contact * J.T @ J
            g[:nv] += w_contact * J.T @ (jdv - pa_ref)
        A = np.zeros((nv, nx))
        A[:, :nv] = M
        A[N_ROOT:, nv : nv + nt] = -np.diag(tau_max)
        A[:, nv + nt :] = -J.T * weight
        rows = []
        for j, limb in enumerate(limbs):
            if limb in unilateral:
                row = np.zeros((facets.shape[2], nx))
                row[:, nv + nt + 3 * j : nv + nt + 3 * j + 3] = facets[k, unilateral.index(limb)]
                rows.append(row)
        cones = np.concatenate(rows) if rows else np.zeros((0, nx))
        x = _solve_frame(H, g, A, -h, cones, nv, nt, torque_scale)
        if x is None:
            failures.append(str(k))  # neither solver: the reference's acceleration kept, reported
            a = a_ref
        else:
            a, out_tau[k] = x[:nv], x[nv : nv + nt] * tau_max
        out_a[k] = a
        v = v + a * dt
        q = pin.integrate(model, q, v * dt)
        out_q[k + 1] = q
    return {"q": out_q, "tau": out_tau, "a": out_a, "qp_failures": failures}


def _stats(x: np.ndarray, scale: float = 1.0, digits: int = 3) -> dict:
    x = x[np.isfinite(x)] * scale
    return {"median": round(float(np.median(x)), digits), "p90": round(float(np.percentile(x, 90)), digits),
            "max": round(float(x.max()), digits)}  # fmt: skip


def to_video_frames(body, t_video: np.ndarray, q_video: np.ndarray, t_reg: np.ndarray, q_reg: np.ndarray
                    ) -> np.ndarray:  # fmt: skip
    """The video's q with the frames inside the regular motion's span replaced by it, interpolated."""
    q = q_video.copy()
    dt = t_reg[1] - t_reg[0]
    inside = np.flatnonzero((t_video >= t_reg[0] - 1e-9) & (t_video <= t_reg[-1] + 1e-9))
    for k in inside:
        u = (t_video[k] - t_reg[0]) / dt
        j = min(int(np.floor(u + 1e-9)), len(t_reg) - 2)
        q[k] = pin.interpolate(body.model, q_reg[j], q_reg[j + 1], float(np.clip(u - j, 0.0, 1.0)))
    return q


def quality_of(config, arts: dict, fit_dir: Path):
    """A function q (N_video, nq) -> per-frame reprojection_rel, with the stage's evidence and landmarks."""
    bodyfit: BodyFitConfig = config.bodyfit
    pose, wall, contacts = load_pose2d(arts["pose2d"]), load_wall(arts["wall"]), load_contacts(arts["contacts"])
    body = build_body_model(config.climber)
    with np.load(fit_dir / "bodyfit.npz") as z:
        offsets = z["landmark_offsets_m"]
    fm = make_fit_model(body, bodyfit, offsets)
    cameras = wall_cameras(wall, (pose.width, pose.height), bodyfit.camera_hfov_deg)
    pins = np.full((pose.frames, 4, 3), np.nan)
    on = contacts.hold_per_frame >= 0
    pins[on] = contacts.holds[contacts.hold_per_frame[on]]
    landmarks = pose.landmarks if bodyfit.smoothed_landmarks else pose.landmarks_raw
    evidence, _ = frame_evidence(fm, landmarks, pose.world_landmarks, cameras, pins, wall.normal, _wall_offset(wall),
                                 bodyfit)  # fmt: skip
    torso = torso_scale(landmarks, bodyfit.min_visibility)
    return lambda q: fit_quality(fm, q, evidence, torso)["reprojection_rel"]


def one(name: str, work: Path, source: str, scales: list[float], omega: float, w_tau: float, w_f: float,
        w_contact: float) -> dict:  # fmt: skip
    config, clip, scene = clip_config(name)
    config = config.model_copy(update={"bodyfit": BodyFitConfig(), "dynamics": DynamicsConfig()})
    arts = upstream(clip, config, work / name)
    body = build_body_model(config.climber)
    wall_normal = load_wall(arts["wall"]).normal
    results: dict = {"contacts": source}
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        if source == "labels":
            arts = arts | {"contacts": labelled_contacts(name, arts, out / "contacts_labels", config.contacts)}
        run_bodyfit(config.bodyfit, config.dynamics, inputs=arts, out=out / "bodyfit")
        fit = load_bodyfit(Artefact("bodyfit", "bench", out / "bodyfit"))
        ok = fit.fitted
        reproj = quality_of(config, arts, out / "bodyfit")
        rel_kin = reproj(fit.q)
        stage_rel = fit.quality["reprojection_rel"]
        both = np.isfinite(rel_kin) & np.isfinite(stage_rel)
        results["reprojection_check_max_abs_diff"] = float(np.abs(rel_kin[both] - stage_rel[both]).max())
        climb = (fit.t >= fit.motion_t[0] - 1e-9) & (fit.t <= fit.motion_t[-1] + 1e-9)
        intervals = arts["contacts"].file("intervals.csv")
        t, q_kin = fit.motion_t, fit.motion_q
        alpha = analysis_availability(t, read_intervals(intervals), config.dynamics.transition_s)
        contacts = configured_contacts(alpha, config.dynamics, wall_normal, hook_frames(intervals, t))
        c_kin = com(body, body_data(body), q_kin)
        kinematic = {"reprojection_rel": round(float(np.nanmedian(rel_kin[ok])), 4),
                     "reprojection_rel_climb": round(float(np.nanmedian(rel_kin[ok & climb])), 4)}  # fmt: skip
        kinematic |= dynamics_scores(out, arts["contacts"], config.climber, wall_normal, config.dynamics)
        if scene is not None:
            kinematic |= truth_scores(scene, fit.q, config.climber)
        results["frames_climb"] = len(t)
        results["kinematic"] = kinematic
        base = torque_bounds(body, config.dynamics.torque_limits)
        for c in scales:
            t_cpu = time.process_time()
            corr = correct_motion(
                body, t, q_kin, contacts, base, torque_scale=c, omega=omega, w_tau=w_tau, w_f=w_f, w_contact=w_contact
            )
            cpu_s = time.process_time() - t_cpu
            q_new = corr["q"]
            d = out / f"corrected_{c}"
            (d / "bodyfit").mkdir(parents=True)
            np.savez(d / "bodyfit" / "trajectory.npz", t=t, q=q_new, observed=fit.motion_observed)
            q_video = to_video_frames(body, fit.t, fit.q, t, q_new)
            rel = reproj(q_video)
            joint = np.array([pin.difference(body.model, a, b)[N_ROOT:] for a, b in zip(q_kin, q_new, strict=True)])
            worst = (np.abs(corr["tau"][:-1]) / base).max(axis=1)  # the last frame has no QP (no next state)
            above = float(np.nanmean(worst > 1.0 + 1e-6))
            row = {"torque_scale": c, "cpu_s": round(cpu_s, 2), "load_1min": round(os.getloadavg()[0], 2),
                   "qp_failures": len(corr["qp_failures"]), "qp_failed": corr["qp_failures"][:10],
                   "reprojection_rel": round(float(np.nanmedian(rel[ok])), 4),
                   "reprojection_rel_climb": round(float(np.nanmedian(rel[ok & climb])), 4),
                   "com_drift_m": _stats(np.linalg.norm(com(body, body_data(body), q_new) - c_kin, axis=1)),
                   "joint_drift_deg_rms": _stats(np.sqrt((joint**2).mean(1)), np.degrees(1.0), 2),
                   "qp_torque_over_limit": {"median": round(float(np.nanmedian(worst)), 3),
                                            "p95": round(float(np.nanpercentile(worst, 95)), 3),
                                            "share_above_1": round(above, 4)}}  # fmt: skip
            row |= dynamics_scores(d, arts["contacts"], config.climber, wall_normal, config.dynamics)
            z = np.load(d / "dynamics" / "dynamics.npz")
            dyn_worst = np.nanmax(np.abs(z["tau"]) / base, axis=1)
            row["dynamics_torque_over_limit_median"] = round(float(np.nanmedian(dyn_worst)), 3)
            unsupported = z["status"] == 2
            # the dynamics' own finite differences of the corrected q against the QP's accelerations
            row["dynamics_accel_vs_qp_max_abs"] = float(np.abs(z["a"][:-1] - corr["a"][:-1]).max())
            free_n = (np.linalg.norm(np.nan_to_num(z["f"]).reshape(len(z["t"]), 4, 3), axis=2) * (z["alpha"] <= 0)).sum(
                1
            )
            row["dynamics_free_limb_force_n_median"] = (
                round(float(np.median(free_n[unsupported])), 1) if unsupported.any() else None
            )
            row["unsupported_frames"] = np.flatnonzero(unsupported).tolist()[:40]
            if scene is not None:
                row |= truth_scores(scene, q_video, config.climber)
            results[f"corrected_c{c:g}"] = row
    return results


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--work", type=Path, default=Path(tempfile.gettempdir()) / "climbtime_bench_body_fit")
    parser.add_argument("--clips", nargs="*", default=["static_vertical", "pan_tall", "gym_bouldering", "cypher",
                                                         "moonboard_bluebird"])  # fmt: skip
    parser.add_argument("--contacts", nargs="*", choices=("stage", "labels"), default=["stage", "labels"])
    parser.add_argument("--torque-scale", nargs="*", type=float, default=[1.0, 2.0], help="c in |tau| <= c tau_max")
    parser.add_argument("--bandwidth", type=float, default=10.0, help="omega of the PD, rad/s (k_p = omega^2)")
    parser.add_argument("--w-tau", type=float, default=0.1, help="weight of sum (tau / tau_max)^2")
    parser.add_argument("--w-f", type=float, default=0.01, help="weight of sum (f / body weight)^2")
    parser.add_argument("--w-contact", type=float, default=100.0,
                        help="weight of a limb in contact's point acceleration error (m/s^2); 0: off")  # fmt: skip
    args = parser.parse_args()
    results = {}
    for name in args.clips:
        for source in args.contacts:
            if source == "labels" and not has_labels(name):
                continue
            results[f"{name}/{source}"] = one(name, args.work, source, args.torque_scale, args.bandwidth, args.w_tau,
                                              args.w_f, args.w_contact)  # fmt: skip
            print(json.dumps({name + "/" + source: results[f"{name}/{source}"]}), file=sys.stderr, flush=True)
    settings = {"bandwidth_rad_s": args.bandwidth, "w_tau": args.w_tau, "w_f": args.w_f, "w_contact": args.w_contact}
    print(json.dumps({"clips": results, **settings, "load_1min": os.getloadavg()[0]}, indent=1))


if __name__ == "__main__":
    main()
