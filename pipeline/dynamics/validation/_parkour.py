"""LAAS Parkour dataset (Li et al. 2019): vaults with measured foot and hand forces.

Per sequence: 16 joint centres (z up) -> our world (y up) -> 6 Hz low-pass -> model scaled to the
measured limb lengths (height from the leg length, de Leva's proportions) -> joint-centre IK ->
coordinates low-passed at 6 Hz -> the core's QP with three unilateral sole points per foot and one
unilateral point per hand (level ground / level vault box: vertical normals, mu 0.8), contact
states detected from the motion (a contact point slower than 0.6 m/s for >= 3 frames), eq. 3.8
weights with short ramps -> the dataset's metric: mean norm of the linear-force error per contact
over the captured frames among the first ``frames - 3``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin

from pipeline.body import (
    BodyModel,
    ClimberConfig,
    MarkerSet,
    SegmentLengths,
    body_data,
    build_body_model,
    contact_points,
    fit_markers,
    with_contact_points,
)
from pipeline.body._skeleton import ANKLE_HEIGHT, segment_lengths
from pipeline.dynamics import analysis_availability, dynamics_terms, torque_weights
from pipeline.dynamics.validation._signal import (
    boundary_differences,
    intervals_from_states,
    lowpass,
    lowpass_configurations,
)
from pipeline.dynamics.validation._solve import com_wrench, point_contacts, solve_with_fallback
from pipeline.errors import InputError

__all__ = ["contact_states_from_motion", "parkour_folder", "parkour_sequence", "to_y_up"]

CUTOFF_HZ = 6.0
TRANSITION_S = 0.08
STILL_M_S = 0.6
MIN_FRAMES = 3
LEG_FRACTION = (422.2 + 434.0) / 1741.0  # de Leva male thigh + shank / stature
TOE_BELOW_ANKLE_M = 0.04
BALL_HALF_WIDTH_M = 0.04
#: dataset contact order: left ankle, right ankle, left fingers, right fingers
LIMBS = ("l_foot", "r_foot", "l_hand", "r_hand")
#: joint centre -> (our body, which point: "origin" or a named distal point)
_TARGETS = {
    "hip": ("thigh", "origin"),
    "knee": ("shank", "origin"),
    "ankle": ("foot", "origin"),
    "toes": ("foot", "toes"),
    "shoulder": ("upper_arm", "origin"),
    "elbow": ("forearm", "origin"),
    "wrist": ("hand", "origin"),
    "fingers": ("hand", "fingers"),
}
POSTURE = {"neck": 1e-1, "r_sc": 1e-3, "l_sc": 1e-3, "lumbar": 1e-3, "thoracic": 1e-3}
_Y_UP = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])


def to_y_up(x: np.ndarray) -> np.ndarray:
    """Dataset (z up) vectors (..., 3) in our world frame (y up): (x, y, z) -> (x, z, -y)."""
    return np.asarray(x, dtype=float) @ _Y_UP.T


def _load(path: Path) -> dict:
    with np.load(path, allow_pickle=False) as d:
        need = {"joint_3d_positions", "joint_names", "contact_forces", "mask_uncaptured_forces", "fps"}
        if not need <= set(d.files):
            raise InputError(f"{path}: missing arrays {sorted(need - set(d.files))} (LAAS Parkour NPZ format)")
        return {k: d[k] for k in d.files}


def _lengths(J: dict[str, np.ndarray]) -> dict[str, float]:
    def seg(a: str, b: str) -> float:
        return float(np.mean([np.median(np.linalg.norm(J[f"{s}_{a}"] - J[f"{s}_{b}"], axis=1)) for s in "lr"]))

    return {
        "thigh": seg("hip", "knee"),
        "shank": seg("knee", "ankle"),
        "upper_arm": seg("shoulder", "elbow"),
        "forearm": seg("elbow", "wrist"),
        "toes": seg("ankle", "toes"),
        "fingers": seg("wrist", "fingers"),
    }


def _model(L: dict[str, float], mass_kg: float) -> tuple[BodyModel, dict]:
    height = (L["thigh"] + L["shank"]) / LEG_FRACTION
    lengths = SegmentLengths(thigh=L["thigh"], shank=L["shank"], upper_arm=L["upper_arm"], forearm=L["forearm"])
    body = build_body_model(ClimberConfig(mass_kg=mass_kg, height_m=height, segment_lengths=lengths))
    sole = ANKLE_HEIGHT * height
    ball_z = -np.sqrt(max(L["toes"] ** 2 - TOE_BELOW_ANKLE_M**2, 1e-4))
    points = {"toes": np.array([0.0, -TOE_BELOW_ANKLE_M, ball_z]), "fingers": np.array([0.0, -L["fingers"], 0.0])}
    contacts = {}
    for s in "lr":
        heel = np.array([0.0, -sole, 0.2 * _foot_length(body)])
        contacts[f"{s}_heel"] = (f"{s}_foot", heel)
        for tag, dx in (("ball_m", BALL_HALF_WIDTH_M), ("ball_l", -BALL_HALF_WIDTH_M)):
            contacts[f"{s}_{tag}"] = (f"{s}_foot", np.array([dx, -sole, ball_z]))
    for s in "lr":
        contacts[f"{s}_hand"] = (f"{s}_hand", points["fingers"])
    return body, {"targets": points, "contacts": contacts}


def _foot_length(body: BodyModel) -> float:
    """Heel-to-toe length of the model's foot, m."""
    return segment_lengths(body.climber)["foot"]


def _marker_set(names: list[str], points: dict[str, np.ndarray]) -> MarkerSet:
    bodies, offsets = [], []
    for name in names:
        side, joint = name.split("_", 1)
        seg, where = _TARGETS[joint]
        bodies.append(f"{side}_{seg}")
        offsets.append(np.zeros(3) if where == "origin" else points[where])
    return MarkerSet(tuple(names), tuple(bodies), np.array(offsets))


def contact_states_from_motion(points: np.ndarray, rate_hz: float) -> np.ndarray:
    """(N, nc) contact states: the point is slower than 0.6 m/s for at least 3 consecutive frames."""
    speed = np.zeros(points.shape[:2])
    speed[1:-1] = np.linalg.norm(points[2:] - points[:-2], axis=-1) * rate_hz / 2.0
    speed[0], speed[-1] = speed[1], speed[-2]
    still = speed < STILL_M_S
    out = np.zeros_like(still)
    for i in range(still.shape[1]):
        t = np.arange(len(still))
        for a, b in intervals_from_states(t, still[:, i]):
            if b - a + 1 >= MIN_FRAMES:
                out[int(a) : int(b) + 1, i] = True
    return out


def parkour_sequence(path: Path) -> dict:
    """Fit, solve and score one sequence; returns the JSON-ready statistics."""
    d = _load(path)
    rate = float(d["fps"])
    model, q, ik = _fit(d, rate)
    pts = contact_points(model, body_data(model), q)
    limb_points = np.stack([pts[:, 0:3].mean(1), pts[:, 3:6].mean(1), pts[:, 6], pts[:, 7]], axis=1)
    states = contact_states_from_motion(limb_points, rate)
    t = np.arange(len(q)) / rate
    alpha = analysis_availability(t, [intervals_from_states(t, s) for s in states.T], TRANSITION_S)
    alpha_pts = np.concatenate([np.repeat(alpha[:, :2], 3, axis=1), alpha[:, 2:]], axis=1)
    v, a = boundary_differences(model, q, 1.0 / rate)
    spec = point_contacts(alpha_pts, np.ones(8, bool))
    sol = solve_with_fallback(dynamics_terms(model, body_data(model), q, v, a), spec, torque_weights(model, "limb"))
    f = sol.f  # (N, 8, 3): 3 sole points per foot (l, r), then l_hand, r_hand
    pred = np.stack([f[:, 0:3].sum(1), f[:, 3:6].sum(1), f[:, 6], f[:, 7]], axis=1)
    return _score(d, pred, states, sol, ik, model, com_wrench(model, q, v, a))


def _fit(d: dict, rate: float):
    """(contact model, filtered q (N, nq), IK result) of one sequence."""
    names = [str(n) for n in d["joint_names"]]
    X = lowpass(to_y_up(d["joint_3d_positions"]), rate, CUTOFF_HZ)
    J = {n: X[:, i] for i, n in enumerate(names)}
    body, extra = _model(_lengths(J), float(d["subject_mass_kg_estimate"]))
    q0 = pin.neutral(body.model)
    q0[:3] = (J["l_hip"][0] + J["r_hip"][0]) / 2
    q0[3:7] = pin.Quaternion(pin.exp3(_heading(J))).coeffs()
    ik = fit_markers(body, _marker_set(names, extra["targets"]), X, q0, posture_weights=POSTURE, max_iter=60)
    q = lowpass_configurations(body, ik.q, rate, CUTOFF_HZ)
    return with_contact_points(body, extra["contacts"]), q, ik


def _heading(J: dict[str, np.ndarray]) -> np.ndarray:
    """Root rotation vector turning our model (facing -z, right +x) to face the running direction."""
    right = J["r_hip"][0] - J["l_hip"][0]
    yaw = np.arctan2(-right[2], right[0])
    return np.array([0.0, yaw, 0.0])


def _score(d: dict, pred: np.ndarray, states: np.ndarray, sol, ik, model: BodyModel, m_acc: np.ndarray) -> dict:
    n = pred.shape[0] - 3
    measured = to_y_up(d["contact_forces"][:n, :, :3])
    captured = ~d["mask_uncaptured_forces"][:n].astype(bool)
    err = np.linalg.norm(pred[:n] - measured, axis=-1)
    per = [float(err[captured[:, i], i].mean()) if captured[:, i].any() else float("nan") for i in range(4)]
    bw = model.mass * 9.81
    truth_states = np.linalg.norm(measured, axis=-1) > 20.0
    all_captured = captured.all(axis=1)
    floor = np.linalg.norm(measured.sum(axis=1) - m_acc[:n], axis=1)[all_captured]
    return {
        "mean_linear_force_error_N": per,
        "mean_linear_force_error_pct_bw": [p / bw * 100.0 for p in per],
        "floor_mean_N": float(floor.mean()) if floor.size else float("nan"),
        "frames_scored": n,
        "contact_states": f"motion: contact point slower than {STILL_M_S} m/s for >= {MIN_FRAMES} frames",
        "infeasible_frames": int((sol.status[:n] == 1).sum()),
        "contact_state_agreement_with_forces": float((states[:n] == truth_states)[captured].mean()),
        "ik_rms_joint_error_m": float(ik.rms.mean()),
        "mass_kg": model.mass,
        "height_m": model.climber.height_m,
    }


def parkour_folder(folder: Path) -> dict:
    """``parkour_sequence`` for every ``*.npz`` of ``folder``, by file stem."""
    files = sorted(Path(folder).glob("*.npz"))
    if not files:
        raise InputError(f"{folder}: no .npz sequences (LAAS Parkour format, see ../shared/data/README.md)")
    return {f.stem: parkour_sequence(f) for f in files}
