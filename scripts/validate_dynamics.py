"""Validate the inverse dynamics against measured contact forces; prints one JSON object.

OpenSim Gait2354 walking (``--opensim-dir``): markers (TRC) -> low-pass 6 Hz -> our body model
(de Leva, 72.6 kg, height from the static trial) is fitted to the markers by damped Gauss-Newton
IK (marker offsets calibrated on the static trial in the neutral pose) -> inverse dynamics with three
unilateral contact points per foot (heel, 1st and 5th metatarsal heads on the sole), contact
intervals from the plates' vertical force (> 20 N) with the 250 ms transition of eq. 3.8 -> compare
each foot's force with its plate over 0.4-1.6 s. ``floor_mean_pct_bw`` is the data's own
inconsistency, mean |sum of plate forces - m (a_CoM - g)| (eq. 3.9), with our CoM.

The OpenSim data are y-up already (our wall frame is y-up); only mm -> m is converted.
"""

from __future__ import annotations

import argparse
import itertools
import json
from pathlib import Path

import numpy as np
import pinocchio as pin
from scipy.signal import butter, filtfilt

from pipeline.body import ClimberConfig, body_data, build_body_model, with_contact_points
from pipeline.dynamics import (
    ContactSpec,
    DynamicsConfig,
    analysis_availability,
    dynamics_terms,
    finite_differences,
    solve_configured,
)

G = 9.81
MU = 0.8  # floor friction
SEGMENT_OF = {
    "ASIS": "lower_trunk",
    "V.Sacral": "lower_trunk",
    "Thigh": "thigh",
    "Shank": "shank",
    "Heel": "foot",
    "Midfoot": "foot",
    "Toe": "foot",
    "Sternum": "upper_trunk",
    "Acromium": "upper_trunk",
    "Bicep": "upper_arm",
    "Elbow": "upper_arm",
    "Wrist": "forearm",
    "Temple": "head",
    "Top.Head": "head",
}


def read_trc(path: Path) -> tuple[list[str], np.ndarray, np.ndarray]:
    """(marker names, t (N,), X (N, M, 3) in m) of a TRC file."""
    lines = path.read_text().splitlines()
    names = [n for n in lines[3].split("\t")[2:] if n]
    rows = [[float(x) for x in ln.split("\t")[: 2 + 3 * len(names)]] for ln in lines[6:] if ln.strip()]
    arr = np.array(rows)
    return names, arr[:, 1], arr[:, 2:].reshape(len(arr), len(names), 3) / 1000.0


def lowpass(x: np.ndarray, rate: float, cutoff: float = 6.0) -> np.ndarray:
    b, a = butter(4, cutoff / (rate / 2))
    return filtfilt(b, a, x, axis=0)


def segment_of(marker: str) -> str:
    side = "r_" if marker.startswith("R.") else "l_" if marker.startswith("L.") else ""
    for key, seg in SEGMENT_OF.items():
        if key in marker:
            return seg if seg in ("lower_trunk", "upper_trunk", "head") else side + seg
    raise KeyError(marker)


def pelvis_pose(X: dict[str, np.ndarray]) -> pin.SE3:
    """Pelvis frame (x right, y up, z back) at the mid hip joint centres (Bell et al. 1990)."""
    r, lft, s = X["R.ASIS"], X["L.ASIS"], X["V.Sacral"]
    x = (r - lft) / np.linalg.norm(r - lft)
    back = s - (r + lft) / 2
    z = back - x * (back @ x)
    z /= np.linalg.norm(z)
    y = np.cross(z, x)
    width = np.linalg.norm(r - lft)
    origin = (r + lft) / 2 - 0.30 * width * y + 0.19 * width * z
    return pin.SE3(np.column_stack([x, y, z]), origin)


def calibrate(body, names, static: dict):
    """Marker and foot-sole contact frames from the static trial in the neutral pose.

    Returns (marker model, contact model, static q); both models share the kinematics of ``body``.
    """
    X = static
    q = pin.neutral(body.model)
    q[:7] = pin.SE3ToXYZQUAT(pelvis_pose(X))
    data = body_data(body)
    pin.framesForwardKinematics(body.model, data, q)
    points, feet = {}, {}
    for name in names:
        seg = segment_of(name)
        oMf = data.oMf[body.frame_id(seg)]
        points[f"m_{name}"] = (seg, oMf.actInv(X[name]))
    for side, s in (("r", "R."), ("l", "L.")):
        oMf = data.oMf[body.frame_id(f"{side}_foot")]
        for label, marker in (("heel", "Heel"), ("met1", "Toe.Med"), ("met5", "Toe.Lat")):
            on_floor = X[s + marker] * [1, 0, 1]
            feet[f"{side}_{label}"] = (f"{side}_foot", oMf.actInv(on_floor))
    return with_contact_points(body, points), with_contact_points(body, feet), q


def ik(body, names, X, q0, iters: int = 8, reg: float = 1e-3):
    """Damped Gauss-Newton marker IK, warm-started frame to frame. Returns q (N, nq)."""
    data = body_data(body)
    fids = list(body.contact_frame_ids)
    q, out = q0.copy(), []
    for frame in X:
        for _ in range(iters):
            pin.computeJointJacobians(body.model, data, q)
            pin.updateFramePlacements(body.model, data)
            r = np.concatenate([data.oMf[f].translation - p for f, p in zip(fids, frame, strict=True)])
            J = np.vstack([pin.getFrameJacobian(body.model, data, f, pin.LOCAL_WORLD_ALIGNED)[:3] for f in fids])
            dq = -np.linalg.solve(
                J.T @ J + reg * np.eye(body.nv),
                J.T @ r
                + reg
                * pin.difference(body.model, pin.neutral(body.model), q)
                * np.r_[np.zeros(6), np.ones(body.nv - 6)],
            )
            q = pin.integrate(body.model, q, dq)
        out.append(q.copy())
    return np.array(out)


def read_grf(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """(t (N,), forces (N, 2, 3) [right, left]) from the OpenSim .mot plate file."""
    lines = path.read_text().splitlines()
    start = next(i for i, ln in enumerate(lines) if ln.strip() == "endheader") + 1
    cols = lines[start].split()
    data = np.array([[float(x) for x in ln.split()] for ln in lines[start + 1 :] if ln.strip()])
    idx = {c: i for i, c in enumerate(cols)}
    right = data[:, [idx[f"ground_force_v{c}"] for c in "xyz"]]
    left = data[:, [idx[f"1_ground_force_v{c}"] for c in "xyz"]]
    return data[:, 0], np.stack([right, left], axis=1)


def stance_intervals(t: np.ndarray, fy: np.ndarray, threshold: float = 20.0) -> list[tuple[float, float]]:
    on = fy > threshold
    edges = np.flatnonzero(np.diff(on.astype(int)))
    bounds = np.r_[0, edges + 1, on.size]
    return [(t[a], t[min(b, on.size - 1)]) for a, b in itertools.pairwise(bounds) if on[a]]


def com_acceleration(body, data, q, v, a) -> np.ndarray:
    pin.centerOfMass(body.model, data, q, v, a)
    return data.acom[0].copy()


def opensim_walk(folder: Path) -> dict:
    names, t, X = read_trc(folder / "subject01_walk1.trc")
    static_names, _, S = read_trc(folder / "subject01_static.trc")
    static = dict(zip(static_names, np.nanmean(S, axis=0), strict=True))
    names = [n for n in names if n in static]
    X = X[:, [read_trc(folder / "subject01_walk1.trc")[0].index(n) for n in names]]
    height = float(static["Top.Head"][1]) + 0.01
    body = build_body_model(ClimberConfig(mass_kg=72.6, height_m=height, sex="male"))
    markers, model, q_static = calibrate(body, names, static)
    rate = 1.0 / np.mean(np.diff(t))
    q = ik(markers, names, lowpass(X, rate), q_static)
    t_grf, grf_raw = read_grf(folder / "subject01_walk1_grf.mot")
    feet = [stance_intervals(t_grf, grf_raw[:, i, 1]) for i in range(2)]
    smooth = lowpass(grf_raw, 1.0 / np.mean(np.diff(t_grf)))
    grf = np.stack([[np.interp(t, t_grf, smooth[:, i, c]) for c in range(3)] for i in range(2)]).transpose(2, 0, 1)
    alpha_feet = analysis_availability(t, feet)
    alpha = np.repeat(alpha_feet, 3, axis=1)  # r_heel r_met1 r_met5 l_heel l_met1 l_met5
    spec = ContactSpec(
        10.0 ** (4 * (1 - 2 * alpha)), alpha > 0, np.tile([0.0, 1.0, 0.0], (6, 1)), np.full(6, MU), np.ones(6, bool)
    )
    data = body_data(model)
    v, a = finite_differences(model, q, 1.0 / rate)
    result = solve_configured(model, dynamics_terms(model, data, q, v, a), spec, DynamicsConfig())
    pred = result.f.reshape(len(t), 2, 3, 3).sum(axis=2)
    window = (t >= 0.4) & (t <= 1.6)
    bw = model.mass * G
    ok = window & (result.status != 1)  # every solved frame (ok or 'unsupported'), not the infeasible ones
    err = np.linalg.norm(pred - grf, axis=2)[ok] / bw * 100
    acom = np.array([com_acceleration(model, data, q[k], v[k], a[k]) for k in range(len(t))])
    floor = np.linalg.norm(grf.sum(1) - model.mass * (acom - model.model.gravity.linear), axis=1)[window] / bw * 100
    return {
        "rms_force_error_pct_bw": float(np.sqrt(np.mean(err**2))),
        "mean_force_error_pct_bw": float(err.mean()),
        "floor_mean_pct_bw": float(floor.mean()),
        "frames": int(window.sum()),
        "solved_frames": int(ok.sum()),
        "ok_frames": int((window & result.success).sum()),
        "infeasible_frames": int((window & (result.status == 1)).sum()),
        "height_m": height,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--opensim-dir", type=Path, default=Path("../shared/data/opensim-gait2354"))
    parser.add_argument("--parkour-dir", type=Path, default=None)
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args()
    report = {}
    if args.opensim_dir and args.opensim_dir.is_dir():
        report["opensim_walk"] = opensim_walk(args.opensim_dir)
    if args.parkour_dir is not None:
        report["parkour"] = {"error": "not implemented yet"}
    text = json.dumps(report, indent=1)
    print(text)
    if args.out:
        args.out.write_text(text + "\n")


if __name__ == "__main__":
    main()
