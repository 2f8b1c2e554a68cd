"""Inverse dynamics of a whole timed trajectory, as configured (analysis mode, thesis ch. 3)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pinocchio as pin

from pipeline.body import BodyModel
from pipeline.dynamics._cones import hook_normal
from pipeline.dynamics._config import DynamicsConfig
from pipeline.dynamics._derivatives import finite_differences
from pipeline.dynamics._inverse import ContactSpec, IDResult, climbing_contacts, solve_id
from pipeline.dynamics._terms import dynamics_terms
from pipeline.dynamics._torque_limits import axis_limits
from pipeline.dynamics._weights import anatomical_weights, torque_weights
from pipeline.errors import InputError

__all__ = ["configured_contacts", "regular_dt", "solve_configured", "torque_bounds", "trajectory_inverse_dynamics"]


def regular_dt(t: np.ndarray) -> float:
    """The time step of regularly sampled times ``t`` (N >= 2,), s; irregular sampling is an InputError."""
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size < 3:
        raise InputError(f"trajectory times must be a 1-D array of >= 3 samples, got shape {t.shape}")
    steps = np.diff(t)
    dt = float(steps.mean())
    if not dt > 0 or np.abs(steps - dt).max() > 1e-6 * dt + 1e-9:
        raise InputError("trajectory times are not regularly spaced and increasing; resample to a fixed step")
    return dt


def torque_bounds(body: BodyModel, source: str) -> np.ndarray:
    """Symmetric |tau| bounds (nv - 6,) in N m: per axis the larger of the two table 3.1 limits."""
    return np.concatenate([[max(lim) for lim in axis_limits(j, source)] for j in body.joint_names[1:]])


def configured_contacts(alpha: np.ndarray, config: DynamicsConfig, wall_normal: np.ndarray = (0.0, 0.0, 1.0),
                        hooking: np.ndarray | None = None) -> ContactSpec:  # fmt: skip
    """Climbing contact model of ``config`` for availabilities ``alpha`` (N, 4) on the wall with
    outward ``wall_normal`` (W); ``hooking`` (N, 4) bool: the frames in which a foot heel-hooks
    its hold (its cone about ``hook_normal``: up and into the wall)."""
    spec = climbing_contacts(alpha, mu=config.foot_mu, foot_tilt_deg=config.foot_tilt_deg, n_facets=config.cone_facets,
                             wall_normal=wall_normal)  # fmt: skip
    if hooking is None or not np.any(hooking):
        return spec
    normals = np.repeat(np.asarray(spec.normals, float)[None], len(alpha), axis=0)
    normals[np.asarray(hooking, bool)] = hook_normal(config.foot_tilt_deg, wall_normal)
    return replace(spec, normals=normals)


def solve_configured(body: BodyModel, terms, contacts: ContactSpec, config: DynamicsConfig) -> IDResult:
    """Solve with the configured weighting (two passes for the anatomical ones, §3.3.4)."""
    kw = {"source": config.torque_limits, "ankles": config.ankle_weights, "normalise": config.normalise_torque_weights}
    options = {
        "solver": config.solver,
        "unsupported_tol_n": config.unsupported_tol_bw * body.mass * 9.81,
        "tau_max": torque_bounds(body, config.torque_limits) if config.torque_bounds else None,
    }
    w_tau = torque_weights(body, config.torque_weighting, **kw)
    result = solve_id(terms, contacts, w_tau, **options)
    if config.torque_weighting in ("linear", "quadratic"):
        tau = np.nan_to_num(result.tau)
        result = solve_id(terms, contacts, anatomical_weights(body, tau, config.torque_weighting, **kw), **options)
    return result


def trajectory_inverse_dynamics(
    body: BodyModel, data: pin.Data, t: np.ndarray, q: np.ndarray, contacts: ContactSpec, config: DynamicsConfig
) -> tuple[IDResult, np.ndarray, np.ndarray]:
    """Velocities (backward), accelerations (central), then per-frame inverse dynamics.

    Parameters
    ----------
    t : ndarray, shape (N,)   regular times, s
    q : ndarray, shape (N, nq)

    Returns
    -------
    result : IDResult
    v, a : ndarray, shape (N, nv)
    """
    v, a = finite_differences(body, q, regular_dt(t))
    return solve_configured(body, dynamics_terms(body, data, q, v, a), contacts, config), v, a
