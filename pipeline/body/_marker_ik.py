"""Marker-based inverse kinematics: markers fixed on bodies, weighted least squares per frame.

A marker is a point fixed in one body frame. :func:`calibrate_markers` places markers from one
observed pose (a static trial), :func:`fit_markers` finds per frame the configuration whose markers
best match observed positions (the body's manifold Levenberg–Marquardt, :func:`solve_dense`, on
pinocchio frame Jacobians, warm-started from the previous frame), plus a weak pull of the joints
towards a reference posture so that joints no marker sees stay defined.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from pipeline.body._manifold_lm import solve_dense
from pipeline.body._model import BodyModel, with_contact_points
from pipeline.errors import InputError

__all__ = ["MarkerIKResult", "MarkerSet", "calibrate_markers", "fit_markers", "marker_positions"]

_LWA = pin.LOCAL_WORLD_ALIGNED


@dataclass(frozen=True)
class MarkerSet:
    """Markers fixed on bodies.

    Attributes
    ----------
    names : tuple[str, ...]
    bodies : tuple[str, ...]
        Body carrying each marker (a ``BodyModel.body_names`` entry).
    offsets : ndarray, shape (M, 3)
        Marker positions in their body frames, m.
    """

    names: tuple[str, ...]
    bodies: tuple[str, ...]
    offsets: np.ndarray

    def __post_init__(self) -> None:
        if not len(self.names) == len(self.bodies) == len(self.offsets):
            raise InputError(
                f"MarkerSet: {len(self.names)} names, {len(self.bodies)} bodies, {len(self.offsets)} offsets"
            )

    def carrier(self, body: BodyModel) -> BodyModel:
        """A copy of ``body`` whose contact frames are these markers (same kinematics)."""
        points = {n: (b, o) for n, b, o in zip(self.names, self.bodies, self.offsets, strict=True)}
        return with_contact_points(body, points)


@dataclass(frozen=True)
class MarkerIKResult:
    """Per-frame IK fit.

    Attributes
    ----------
    q : ndarray, shape (N, nq)
    rms : ndarray, shape (N,)
        RMS marker distance (weighted markers only, NaNs skipped), m.
    success : ndarray, shape (N,), bool
        ``rms <= tol_m`` of the call.
    reason : str
        Empty when every frame succeeded, else which frames failed and by how much.
    """

    q: np.ndarray
    rms: np.ndarray
    success: np.ndarray
    reason: str


def marker_positions(body: BodyModel, markers: MarkerSet, q: np.ndarray) -> np.ndarray:
    """World positions of the markers, m: (M, 3) for q (nq,), (N, M, 3) for q (N, nq)."""
    carrier = markers.carrier(body)
    data = carrier.model.createData()
    q = np.asarray(q, dtype=float)
    out = []
    for qk in np.atleast_2d(q):
        pin.framesForwardKinematics(carrier.model, data, qk)
        out.append([data.oMf[f].translation.copy() for f in carrier.contact_frame_ids])
    out = np.array(out)
    return out[0] if q.ndim == 1 else out


def calibrate_markers(
    body: BodyModel, q: np.ndarray, bodies: Mapping[str, str], observed: Mapping[str, np.ndarray]
) -> MarkerSet:
    """Markers whose body-frame offsets reproduce ``observed`` world positions at pose ``q``.

    Parameters
    ----------
    q : ndarray, shape (nq,)
        The calibration pose (e.g. fitted to a static trial).
    bodies : Mapping[str, str]
        Marker name -> body name.
    observed : Mapping[str, ndarray]
        Marker name -> world position (3,), m, in the calibration pose.
    """
    missing = sorted(set(bodies) - set(observed))
    if missing:
        raise InputError(f"calibrate_markers: no observed position for markers {missing}")
    data = body.model.createData()
    pin.framesForwardKinematics(body.model, data, np.asarray(q, dtype=float))
    names = tuple(bodies)
    offsets = np.array([data.oMf[body.frame_id(bodies[n])].actInv(np.asarray(observed[n], float)) for n in names])
    return MarkerSet(names, tuple(bodies[n] for n in names), offsets)


def fit_markers(
    body: BodyModel,
    markers: MarkerSet,
    observed: np.ndarray,
    q0: np.ndarray,
    *,
    weights: Sequence[float] | np.ndarray | None = None,
    q_ref: np.ndarray | None = None,
    posture_weights: Mapping[str, float] | None = None,
    posture_default: float = 1e-3,
    max_iter: int = 30,
    tol_m: float = 0.03,
) -> MarkerIKResult:
    """Per-frame weighted least-squares marker IK, warm-started frame to frame.

    Minimises sum_i w_i |p_i(q) - x_i|^2 + sum_j c_j |difference(q_ref, q)_j|^2 over q (root
    free, c_j from ``posture_weights`` per joint name, else ``posture_default``; m^2 per rad^2).

    Parameters
    ----------
    observed : ndarray, shape (N, M, 3)
        Marker positions, world frame, m; NaN = missing (ignored in that frame).
    q0 : ndarray, shape (nq,)
        Start of the first frame.
    weights : array_like, shape (M,), optional
        Marker weights (default 1).
    q_ref : ndarray, shape (nq,), optional
        Reference posture (default ``pinocchio.neutral``).
    tol_m : float
        A frame whose RMS marker distance exceeds this is reported as failed.
    """
    observed = np.asarray(observed, dtype=float)
    m = len(markers.names)
    if observed.ndim != 3 or observed.shape[1:] != (m, 3):
        raise InputError(f"fit_markers: observed has shape {observed.shape}; expected (N, {m}, 3)")
    w = np.ones(m) if weights is None else np.asarray(weights, dtype=float)
    carrier = markers.carrier(body)
    data = carrier.model.createData()
    q_ref = pin.neutral(body.model) if q_ref is None else np.asarray(q_ref, dtype=float)
    c = _posture_vector(body, posture_weights or {}, posture_default)
    q, qs, rms = np.asarray(q0, dtype=float).copy(), [], []
    for x in observed:
        q = _solve_frame(carrier, data, q, x, w, q_ref, c, max_iter)
        qs.append(q.copy())
        rms.append(_rms(carrier, data, q, x, w))
    rms = np.array(rms)
    ok = rms <= tol_m
    reason = "" if ok.all() else f"{(~ok).sum()} frame(s) with RMS marker error > {tol_m} m (max {rms.max():.3f} m)"
    return MarkerIKResult(np.array(qs), rms, ok, reason)


def _posture_vector(body: BodyModel, per_joint: Mapping[str, float], default: float) -> np.ndarray:
    c = np.full(body.nv, default)
    c[:6] = 0.0
    for joint, value in per_joint.items():
        if joint not in body.idx_v:
            raise InputError(f"fit_markers: posture weight for unknown joint {joint!r}; known: {list(body.idx_v)}")
        c[body.idx_v[joint]] = value
    return np.sqrt(c)


def _residuals(carrier: BodyModel, data, q, x, w, q_ref, c):
    model = carrier.model
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    valid = ~np.isnan(x[:, 0]) & (w > 0)
    sw = np.sqrt(w[valid])[:, None]
    fids = [int(f) for f in np.asarray(carrier.contact_frame_ids)[valid]]
    p = np.array([data.oMf[f].translation for f in fids])
    J = np.stack([pin.getFrameJacobian(model, data, f, _LWA)[:3] for f in fids])
    r_m = (sw * (p - x[valid])).ravel()
    J_m = (sw[:, :, None] * J).reshape(-1, model.nv)
    d = pin.difference(model, q_ref, q)
    J_p = pin.dDifference(model, q_ref, q, pin.ArgumentPosition.ARG1)
    return np.concatenate([r_m, c * d]), np.vstack([J_m, c[:, None] * J_p])


def _solve_frame(carrier, data, q, x, w, q_ref, c, max_iter) -> np.ndarray:
    # stops on a relative cost decrease below 1e-10 or a step below 1e-8; a frame that does not
    # converge keeps its last q and is reported through its RMS (fit_markers' tol_m)
    fit = solve_dense(
        carrier.model,
        q,
        lambda qk: _residuals(carrier, data, qk, x, w, q_ref, c),
        max_iter=max_iter,
        rtol=1e-10,
        step_tol=1e-8,
    )
    return fit.q


def _rms(carrier: BodyModel, data, q, x, w) -> float:
    pin.framesForwardKinematics(carrier.model, data, q)
    valid = ~np.isnan(x[:, 0]) & (w > 0)
    p = np.array([data.oMf[f].translation for f in np.asarray(carrier.contact_frame_ids)[valid].tolist()])
    return float(np.sqrt(np.mean(np.sum((p - x[valid]) ** 2, axis=1)))) if valid.any() else float("nan")
