"""Subject calibration on a static marker trial: joint centres, segment lengths, pose, marker offsets.

Joint centres: hips from the scaled OpenSim pelvis (its markers fitted by Kabsch, plus the hip
joints' offsets), knees and ankles at the middle of the lateral/medial epicondyle and malleolus
markers, shoulders 4.5 cm below the acromion markers, elbows at the elbow marker, wrists between
the two wrist markers. Our model is fitted to these centres plus segment axes (thigh and shank
flexion axes from the knee/ankle marker pairs, foot along heel -> toe, pelvis across the ASIS), and
every tracking marker is then fixed on its body where the static trial shows it.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from pipeline.body import (
    BodyModel,
    ClimberConfig,
    MarkerSet,
    SegmentLengths,
    build_body_model,
    calibrate_markers,
    fit_markers,
)
from pipeline.body._skeleton import ANKLE_HEIGHT
from pipeline.dynamics.validation._osim import OsimMarkers, our_body
from pipeline.errors import InputError

__all__ = ["StaticCalibration", "calibrate_static", "joint_centres", "kabsch"]

UP = np.array([0.0, 1.0, 0.0])
ACROMION_ABOVE_SHOULDER_M = 0.045
MARKER_ABOVE_SKIN_M = 0.01
AXIS_M = 0.1  # length of the virtual axis points of a segment-orientation target
_REQUIRED = ("ASIS", "Knee.Lat", "Knee.Med", "Ankle.Lat", "Ankle.Med", "Heel", "Toe.Tip", "Toe.Med", "Toe.Lat")
_REQUIRED += ("Acromium", "Elbow", "Wrist.Med", "Wrist.Lat")
_SOLE = {"heel": "Heel", "met1": "Toe.Med", "met5": "Toe.Lat", "toe": "Toe.Tip"}


@dataclass(frozen=True)
class StaticCalibration:
    """A subject-scaled model, its static pose, its tracking markers and its foot sole points.

    Attributes
    ----------
    body : BodyModel
    q : ndarray, shape (nq,)   static pose
    markers : MarkerSet        every tracking marker, fixed on its body
    sole : dict[str, tuple[str, ndarray]]
        "r_heel", "r_met1", ... -> (foot body, point on the floor under the marker in the foot frame).
    rms_m : float              RMS of the static pose fit to the joint-centre targets, m
    """

    body: BodyModel
    q: np.ndarray
    markers: MarkerSet
    sole: dict[str, tuple[str, np.ndarray]]
    rms_m: float


def kabsch(local: np.ndarray, world: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rotation R (3, 3) and translation t (3,) with world ~ local @ R.T + t (least squares, K >= 3)."""
    local, world = np.asarray(local, float), np.asarray(world, float)
    if local.shape != world.shape or local.ndim != 2 or local.shape[0] < 3:
        raise InputError(f"kabsch: need matching (K >= 3, 3) point sets, got {local.shape} and {world.shape}")
    cl, cw = local.mean(0), world.mean(0)
    U, _, Vt = np.linalg.svd((world - cw).T @ (local - cl))
    D = np.diag([1.0, 1.0, np.sign(np.linalg.det(U @ Vt))])
    R = U @ D @ Vt
    return R, cw - R @ cl


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def joint_centres(static: Mapping[str, np.ndarray], osim: OsimMarkers) -> dict[str, np.ndarray]:
    """Joint centres (world, m) of a static trial: ``{r,l}_{hip,knee,ankle,shoulder,elbow,wrist}``."""
    pelvis = [n for n, b in osim.body.items() if b == "pelvis" and n in static]
    R, t = kabsch(np.array([osim.location[n] for n in pelvis]), np.array([static[n] for n in pelvis]))
    out = {}
    for s, S in (("r", "R."), ("l", "L.")):
        out[f"{s}_hip"] = R @ osim.hip_centres[s] + t
        out[f"{s}_knee"] = (static[S + "Knee.Lat"] + static[S + "Knee.Med"]) / 2
        out[f"{s}_ankle"] = (static[S + "Ankle.Lat"] + static[S + "Ankle.Med"]) / 2
        out[f"{s}_shoulder"] = static[S + "Acromium"] - ACROMION_ABOVE_SHOULDER_M * UP
        out[f"{s}_elbow"] = static[S + "Elbow"]
        out[f"{s}_wrist"] = (static[S + "Wrist.Med"] + static[S + "Wrist.Lat"]) / 2
    return out


def _lengths(c: dict[str, np.ndarray], static: Mapping[str, np.ndarray]) -> SegmentLengths:
    d = {
        "thigh": ("hip", "knee"),
        "shank": ("knee", "ankle"),
        "upper_arm": ("shoulder", "elbow"),
        "forearm": ("elbow", "wrist"),
    }
    mean = {k: np.mean([np.linalg.norm(c[f"{s}_{a}"] - c[f"{s}_{b}"]) for s in "rl"]) for k, (a, b) in d.items()}
    foot = np.mean([np.linalg.norm((static[S + "Heel"] - static[S + "Toe.Tip"]) * [1, 0, 1]) for S in ("R.", "L.")])
    return SegmentLengths(**{k: float(v) for k, v in mean.items()}, foot=float(foot))


def _frame_targets(name: str, origin, x_dir, y_dir) -> list[tuple[str, str, np.ndarray, np.ndarray]]:
    """Three virtual points (origin, +x, +y) that fix a body's pose; x is made orthogonal to y."""
    y = _unit(y_dir)
    x = _unit(x_dir - y * (x_dir @ y))
    o = np.asarray(origin, float)
    return [
        (f"{name}:o", name, np.zeros(3), o),
        (f"{name}:x", name, np.array([AXIS_M, 0, 0]), o + AXIS_M * x),
        (f"{name}:y", name, np.array([0, AXIS_M, 0]), o + AXIS_M * y),
    ]


def _targets(c: dict[str, np.ndarray], static: Mapping[str, np.ndarray], body: BodyModel) -> list:
    X = static
    horizontal = np.array([1.0, 0.0, 1.0])
    rows = _frame_targets("lower_trunk", (c["r_hip"] + c["l_hip"]) / 2, X["R.ASIS"] - X["L.ASIS"], UP)
    for s, S, sgn in (("r", "R.", 1.0), ("l", "L.", -1.0)):
        knee_x = sgn * (X[S + "Knee.Lat"] - X[S + "Knee.Med"])
        ankle_x = sgn * (X[S + "Ankle.Lat"] - X[S + "Ankle.Med"])
        heel_to_toe = (X[S + "Toe.Tip"] - X[S + "Heel"]) * horizontal
        rows += _frame_targets(f"{s}_thigh", c[f"{s}_hip"], knee_x, c[f"{s}_hip"] - c[f"{s}_knee"])
        rows += _frame_targets(f"{s}_shank", c[f"{s}_knee"], ankle_x, c[f"{s}_knee"] - c[f"{s}_ankle"])
        rows += _frame_targets(f"{s}_foot", c[f"{s}_ankle"], np.cross(UP, -heel_to_toe), UP)
        for joint, seg in (("shoulder", "upper_arm"), ("elbow", "forearm"), ("wrist", "hand")):
            rows.append((f"{s}_{joint}", f"{s}_{seg}", np.zeros(3), c[f"{s}_{joint}"]))
    rows.append(("vertex", "head", _head_marker(body), X["Top.Head"]))
    return rows


def _head_marker(body: BodyModel) -> np.ndarray:
    """Top-of-head marker in the head frame: 1 cm above the vertex (the model is ``height`` tall)."""
    data = body.model.createData()
    pin.framesForwardKinematics(body.model, data, pin.neutral(body.model))
    h = body.climber.height_m
    sole_y = data.oMf[body.frame_id("r_foot")].translation[1] - ANKLE_HEIGHT * h
    return data.oMf[body.frame_id("head")].actInv(np.array([0.0, sole_y + h + MARKER_ABOVE_SKIN_M, 0.0]))


def calibrate_static(
    static: Mapping[str, np.ndarray], osim: OsimMarkers, mass_kg: float, tracking: tuple[str, ...]
) -> StaticCalibration:
    """Scale our model to the static trial, fit its static pose, fix the ``tracking`` markers on it.

    Parameters
    ----------
    static : Mapping[str, ndarray]
        Marker name -> mean static position (3,), world (y up), m.
    tracking : tuple[str, ...]
        Markers to calibrate (those of the dynamic trial).
    """
    required = [S + m for S in ("R.", "L.") for m in _REQUIRED] + ["Top.Head"]
    missing = [m for m in required if m not in static]
    if missing:
        raise InputError(f"static trial: missing markers {missing} (needed for the joint centres and axes)")
    centres = joint_centres(static, osim)
    height = float(static["Top.Head"][1]) - MARKER_ABOVE_SKIN_M
    body = build_body_model(ClimberConfig(mass_kg=mass_kg, height_m=height, segment_lengths=_lengths(centres, static)))
    rows = _targets(centres, static, body)
    targets = MarkerSet(tuple(r[0] for r in rows), tuple(r[1] for r in rows), np.array([r[2] for r in rows]))
    q0 = pin.neutral(body.model)
    q0[:3] = rows[0][3]
    right = static["R.ASIS"] - static["L.ASIS"]
    q0[3:7] = pin.Quaternion(pin.exp3(np.array([0.0, np.arctan2(-right[2], right[0]), 0.0]))).coeffs()
    fit = fit_markers(body, targets, np.array([[r[3] for r in rows]]), q0, posture_default=1e-6, max_iter=100)
    q = fit.q[0]
    markers = calibrate_markers(body, q, {n: our_body(n, osim) for n in tracking}, static)
    return StaticCalibration(body, q, markers, _sole_points(body, q, static), float(fit.rms[0]))


def _sole_points(body: BodyModel, q: np.ndarray, static: Mapping[str, np.ndarray]) -> dict:
    """Heel, 1st/5th metatarsal heads and toe tip: the static markers dropped onto the floor (y = 0)."""
    data = body.model.createData()
    pin.framesForwardKinematics(body.model, data, q)
    out = {}
    for s, S in (("r", "R."), ("l", "L.")):
        oMf = data.oMf[body.frame_id(f"{s}_foot")]
        for label, marker in _SOLE.items():
            out[f"{s}_{label}"] = (f"{s}_foot", oMf.actInv(static[S + marker] * [1.0, 0.0, 1.0]))
    return out
