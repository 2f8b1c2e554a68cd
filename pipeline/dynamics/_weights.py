"""Weights of the QP: joint torque weightings (§3.3.4) and contact weights (eq. 3.8, 4.15-4.17)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from pipeline.body import BodyModel
from pipeline.dynamics._torque_limits import axis_limits
from pipeline.errors import InputError

__all__ = [
    "TORQUE_SCHEMES",
    "analysis_availability",
    "anatomical_weights",
    "availability_to_weight",
    "nearest_holds",
    "sigmoid",
    "synthesis_availability",
    "torque_weights",
]

TORQUE_SCHEMES = ("uniform", "limb", "linear", "quadratic")
_LIMB_WEIGHTS = {"arm": 3000.0, "knee": 300.0, "other": 100.0}
_ARM_JOINTS = ("sc", "shoulder", "elbow", "wrist")
NORM = 1e3


def _joint_kind(joint: str) -> str:
    kind = joint.split("_", 1)[-1]
    return "arm" if kind in _ARM_JOINTS else "knee" if kind == "knee" else "other"


def _normalise(w: np.ndarray) -> np.ndarray:
    norm = np.linalg.norm(w, axis=-1, keepdims=True)
    return w * (NORM / np.where(norm > 0, norm, 1.0))


def _per_axis(body: BodyModel, fn) -> np.ndarray:
    """Concatenate fn(joint) over the actuated joints, in v order -> (nv - 6,) or (..., nv - 6)."""
    parts = [fn(j) for j in body.joint_names[1:]]
    return np.concatenate(parts, axis=-1)


def _zero_ankles(body: BodyModel, w: np.ndarray) -> np.ndarray:
    w = w.copy()
    for side in ("r", "l"):
        sl = body.idx_v[f"{side}_ankle"]
        w[..., sl.start - 6 : sl.stop - 6] = 0.0
    return w


def torque_weights(
    body: BodyModel, scheme: str = "limb", *, source: str = "mcgill", ankles: bool = True, normalise: bool = True
) -> np.ndarray:
    """Diagonal of W_tau for the actuated DOFs (§3.3.4), shape (nv - 6,) = (43,).

    Parameters
    ----------
    scheme : {"uniform", "limb", "linear", "quadratic"}
        "limb": 3000 for the arms (sternoclavicular, shoulder, elbow, wrist), 300 for the knees,
        100 elsewhere. "linear"/"quadratic": 1/limit or 1/limit^2 of table 3.1 (``source``), first
        pass of the two-pass direction selection (the first motion of each pair, "the odd lines");
        refine with :func:`anatomical_weights`.
    ankles : bool
        False sets the ankle weights to 0 (ankle torques are free).
    normalise : bool
        Scale the vector to Euclidean norm 10^3 (the thesis normalises every weighting at 10^3).
    """
    if scheme not in TORQUE_SCHEMES:
        raise InputError(f"torque weighting {scheme!r} unknown; valid: {', '.join(TORQUE_SCHEMES)}")
    if scheme == "uniform":
        w = np.ones(body.nv - 6)
    elif scheme == "limb":
        w = _per_axis(body, lambda j: np.full(body.idx_v[j].stop - body.idx_v[j].start, _LIMB_WEIGHTS[_joint_kind(j)]))
    else:
        power = 1.0 if scheme == "linear" else 2.0
        w = _per_axis(body, lambda j: np.array([lim[0] for lim in axis_limits(j, source)]) ** -power)
    w = w if ankles else _zero_ankles(body, w)
    return _normalise(w) if normalise else w


def anatomical_weights(
    body: BodyModel,
    tau: np.ndarray,
    scheme: str = "linear",
    *,
    source: str = "mcgill",
    ankles: bool = True,
    normalise: bool = True,
) -> np.ndarray:
    """Second pass of §3.3.4: per frame, weight each axis by the limit of the direction of its torque.

    Parameters
    ----------
    tau : ndarray, shape (N, nv - 6)
        Joint torques of a first pass (e.g. with ``torque_weights(body, scheme)``), N m.
    scheme : {"linear", "quadratic"}

    Returns
    -------
    ndarray, shape (N, nv - 6)
        Per-frame W_tau diagonals (each normalised to 10^3 when ``normalise``).
    """
    if scheme not in ("linear", "quadratic"):
        raise InputError(f"anatomical weighting must be 'linear' or 'quadratic', got {scheme!r}")
    tau = np.atleast_2d(np.asarray(tau, dtype=float))
    if tau.shape[-1] != body.nv - 6:
        raise InputError(f"tau has shape {tau.shape}; expected (N, {body.nv - 6})")
    pos = _per_axis(body, lambda j: np.array([lim[0] for lim in axis_limits(j, source)]))
    neg = _per_axis(body, lambda j: np.array([lim[1] for lim in axis_limits(j, source)]))
    limits = np.where(tau >= 0.0, pos, neg)
    w = limits ** -(1.0 if scheme == "linear" else 2.0)
    w = w if ankles else _zero_ankles(body, w)
    return _normalise(w) if normalise else w


def availability_to_weight(alpha: np.ndarray) -> np.ndarray:
    """Contact weight W = 10^(4 (1 - 2 alpha)) (eq. 3.8): 10^4 at alpha = 0, 10^-4 at alpha = 1."""
    alpha = np.clip(np.asarray(alpha, dtype=float), 0.0, 1.0)
    return 10.0 ** (4.0 * (1.0 - 2.0 * alpha))


def analysis_availability(
    t: np.ndarray, intervals: Sequence[Sequence[tuple[float, float]]], transition_s: float = 0.25
) -> np.ndarray:
    """Contact availability from contact intervals, with the linear ramps of eq. 3.8.

    Inside a contact interval [t_on, t_off] alpha rises linearly from 0 at t_on to 1 at
    t_on + transition_s and falls back to 0 at t_off (the transition lies inside the interval,
    just after contact establishment and just before contact breaking, §4.3.4); 0 outside.

    Parameters
    ----------
    t : ndarray, shape (N,)
        Frame times, s.
    intervals : sequence over contact points of [(t_on, t_off), ...]
    transition_s : float
        Ramp duration, s (thesis: 0.25).

    Returns
    -------
    ndarray, shape (N, nc)
    """
    t = np.asarray(t, dtype=float)
    alpha = np.zeros((t.size, len(intervals)))
    for i, spans in enumerate(intervals):
        for t_on, t_off in spans:
            if t_off < t_on:
                raise InputError(
                    f"dynamics: contact point {i}: interval ({t_on}, {t_off}) s ends before it starts; the "
                    "contact intervals (the contacts stage's intervals.csv, or the --contacts file) must have "
                    "t_start <= t_end: re-run the contacts stage (climbtime stage contacts --force) or fix the file"
                )
            ramp = np.minimum((t - t_on) / transition_s, (t_off - t) / transition_s)
            alpha[:, i] = np.maximum(alpha[:, i], np.clip(ramp, 0.0, 1.0))
    return alpha


def sigmoid(x: np.ndarray, k1: float = 30.0, k2: float = 3.0) -> np.ndarray:
    """sigma(x) = (1 - tanh(k1 x - k2)) / 2 (eq. 4.16); x a distance (m) or a speed (m/s)."""
    return 0.5 * (1.0 - np.tanh(k1 * np.asarray(x, dtype=float) - k2))


def nearest_holds(points: np.ndarray, holds: np.ndarray) -> np.ndarray:
    """Index (N, nc) of the hold nearest each contact point ``points`` (N, nc, 3) among ``holds`` (n_h, 3)."""
    points, holds = np.asarray(points, dtype=float), np.atleast_2d(np.asarray(holds, dtype=float))
    return np.linalg.norm(points[:, :, None, :] - holds[None, None], axis=-1).argmin(axis=-1)


def synthesis_availability(points: np.ndarray, holds: np.ndarray, dt: float) -> np.ndarray:
    """alpha = sigma(d) sigma(v) (eq. 4.15-4.17) for contact points moving near holds.

    Parameters
    ----------
    points : ndarray, shape (N, nc, 3)
        Contact point positions, wall frame, m.
    holds : ndarray, shape (n_h, 3)
        Hold positions, m.
    dt : float
        Frame step, s; speeds are backward differences (0 at the first frame).

    Returns
    -------
    ndarray, shape (N, nc)
    """
    points, holds = np.asarray(points, dtype=float), np.atleast_2d(np.asarray(holds, dtype=float))
    if points.ndim != 3 or points.shape[-1] != 3 or holds.shape[-1] != 3:
        raise InputError(f"points must be (N, nc, 3) and holds (n_h, 3); got {points.shape}, {holds.shape}")
    d = np.linalg.norm(points[:, :, None, :] - holds[None, None], axis=-1).min(axis=-1)
    speed = np.zeros(points.shape[:2])
    speed[1:] = np.linalg.norm(np.diff(points, axis=0), axis=-1) / dt
    return sigmoid(d) * sigmoid(speed)
