"""OpenSim Gait2354 walking (treadmill, two force plates) against our inverse dynamics.

Markers (TRC, 60 Hz) -> 6 Hz low-pass -> marker IK on our subject-scaled model (offsets calibrated
on the static trial, :mod:`._static`) -> coordinates low-passed at 6 Hz (OpenSim's own ID setting,
``subject01_Setup_InverseDynamics.xml``) -> backward/central differences -> the core's QP with
four unilateral sole points per foot (vertical normals, mu 0.8), eq. 3.8 weights with 250 ms ramps
-> each foot's force against its plate over OpenSim's IK window 0.4-1.6 s.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from pipeline.body import body_data, contact_points, fit_markers, with_contact_points
from pipeline.dynamics import analysis_availability, dynamics_terms, torque_weights
from pipeline.dynamics.validation._osim import read_osim
from pipeline.dynamics.validation._signal import (
    boundary_differences,
    intervals_from_states,
    lowpass,
    lowpass_configurations,
)
from pipeline.dynamics.validation._solve import com_wrench, force_error_stats, point_contacts, solve_with_fallback
from pipeline.dynamics.validation._static import calibrate_static
from pipeline.errors import InputError
from pipeline.formats import read_mot, read_trc

__all__ = ["SUBJECT_MASS_KG", "floor_contact_states", "opensim_walk", "read_plates"]

SUBJECT_MASS_KG = 72.6  # subject01_Setup_Scale.xml
CUTOFF_HZ = 6.0
WINDOW_S = (0.4, 1.6)
PLATE_ON_N = 20.0
FOOT_ON_M = 0.025  # a sole point this close to the floor touches it
#: IK posture pulls (m^2 / rad^2) of joints no marker sees well: wrists, sternoclavicular joints.
POSTURE = {"r_wrist": 1e-2, "l_wrist": 1e-2, "r_sc": 1e-3, "l_sc": 1e-3}
_STATE_TEXT = {
    "kinematics": f"kinematics: a sole point within {FOOT_ON_M} m of the floor",
    "plates": f"plates: vertical force > {PLATE_ON_N} N",
}
FILES = ("subject01_static.trc", "subject01_walk1.trc", "subject01_walk1_grf.mot", "subject01_simbody.osim")


def read_plates(path: Path, t: np.ndarray, cutoff_hz: float | None = CUTOFF_HZ) -> np.ndarray:
    """Plate forces on (right, left) foot at times ``t``: (N, 2, 3), N, low-passed when cutoff is set."""
    grf = read_mot(path)
    col = {c: i for i, c in enumerate(grf.columns)}
    try:
        raw = np.stack([grf.data[:, [col[f"{p}ground_force_v{c}"] for c in "xyz"]] for p in ("", "1_")], axis=1)
    except KeyError as exc:
        raise InputError(f"{path}: no plate column {exc}; expected ground_force_v* and 1_ground_force_v*") from None
    if cutoff_hz is not None:
        raw = lowpass(raw, 1.0 / np.mean(np.diff(grf.time)), cutoff_hz)
    flat = raw.reshape(len(grf.time), -1)
    return np.stack([np.interp(t, grf.time, flat[:, j]) for j in range(flat.shape[1])], axis=1).reshape(-1, 2, 3)


def floor_contact_states(points: np.ndarray, threshold_m: float = FOOT_ON_M) -> np.ndarray:
    """Foot-floor contact from kinematics: any sole point within ``threshold_m`` of the floor.

    Parameters
    ----------
    points : ndarray, shape (N, n_feet, k, 3)
        Sole points, world frame (y up), m; the floor is the lowest sole height over the trial.
    """
    heights = points[..., 1]
    return (heights - heights.min()).min(axis=-1) < threshold_m


def _fit(folder: Path):
    static_trc, walk = read_trc(folder / FILES[0]), read_trc(folder / FILES[1])
    static = dict(zip(static_trc.names, np.nanmean(static_trc.positions, axis=0), strict=True))
    cal = calibrate_static(static, read_osim(folder / FILES[3]), SUBJECT_MASS_KG, walk.names)
    rate = walk.rate_hz
    ik = fit_markers(cal.body, cal.markers, lowpass(walk.positions, rate, CUTOFF_HZ), cal.q, posture_weights=POSTURE)
    q = lowpass_configurations(cal.body, ik.q, rate, CUTOFF_HZ)
    return cal, walk.time, q, ik


def opensim_walk(folder: Path, *, contact_source: str = "kinematics") -> dict:
    """Walking validation; returns the JSON-ready statistics (see ``scripts/validate_dynamics.py``).

    Parameters
    ----------
    contact_source : {"kinematics", "plates"}
        Contact intervals from the sole points' height (``floor_contact_states``) or from the
        plates' vertical force > 20 N.
    """
    if contact_source not in _STATE_TEXT:
        raise InputError(f"contact_source {contact_source!r}; valid: {', '.join(_STATE_TEXT)}")
    missing = [f for f in FILES if not (folder / f).is_file()]
    if missing:
        raise InputError(f"{folder}: missing {missing}; expected OpenSim's Gait2354_Simbody example files")
    cal, t, q, ik = _fit(folder)
    model = with_contact_points(cal.body, cal.sole)
    v, a = boundary_differences(model, q, float(np.mean(np.diff(t))))
    plates, plates_raw = read_plates(folder / FILES[2], t), read_plates(folder / FILES[2], t, None)
    plate_states = plates_raw[:, :, 1].T > PLATE_ON_N
    states = plate_states if contact_source == "plates" else _kinematic_states(model, q)
    alpha = analysis_availability(t, [intervals_from_states(t, s) for s in states])
    n_pts = len(model.contact_names) // 2
    spec = point_contacts(np.repeat(alpha, n_pts, axis=1), np.ones(2 * n_pts, bool))
    sol = solve_with_fallback(dynamics_terms(model, body_data(model), q, v, a), spec, torque_weights(model, "limb"))
    win = (t >= WINDOW_S[0] - 1e-9) & (t <= WINDOW_S[1] + 1e-9)
    report = _scores(model, sol, plates, plates_raw, com_wrench(model, q, v, a), win)
    return report | {
        "contact_states": _STATE_TEXT[contact_source],
        "contact_state_agreement_with_plates": float((states == plate_states)[:, win].mean()),
        "ik_rms_marker_error_m": float(ik.rms.mean()),
        "static_fit_rms_m": cal.rms_m,
        "mass_kg": model.mass,
        "height_m": model.climber.height_m,
        "filter": f"markers and coordinates: 4th-order zero-phase Butterworth {CUTOFF_HZ} Hz; plates too",
    }


def _kinematic_states(model, q: np.ndarray) -> np.ndarray:
    points = contact_points(model, body_data(model), q)
    return floor_contact_states(points.reshape(len(q), 2, -1, 3)).T


def _scores(model, sol, plates, plates_raw, m_acc, win) -> dict:
    pred = sol.f.reshape(len(plates), 2, -1, 3).sum(axis=2)
    bw = model.mass * 9.81
    stats, raw = force_error_stats(pred[win], plates[win], bw), force_error_stats(pred[win], plates_raw[win], bw)
    floor = np.linalg.norm(plates.sum(axis=1) - m_acc, axis=1)[win] / bw * 100.0
    status = sol.status[win]
    return {
        "rms_force_error_pct_bw": stats["rms"],
        "mean_force_error_pct_bw": stats["mean"],
        "floor_mean_pct_bw": float(floor.mean()),
        "frames": int(win.sum()),
        "ok_frames": int((status == 0).sum()),
        "infeasible_frames": int((status == 1).sum()),
        "infeasible_max_root_residual": float(np.max(sol.residual[win][status == 1], initial=0.0)),
        "unsupported_frames": int((status == 2).sum()),
        "vs_unfiltered_plates": {"rms_force_error_pct_bw": raw["rms"], "mean_force_error_pct_bw": raw["mean"]},
    }
