"""Dynamics of the optimal motion for the report (synthesis-mode contact availability, §4.3.4)."""

from __future__ import annotations

import numpy as np

from pipeline.body import BodyModel, body_data, com, contact_points
from pipeline.dynamics import (
    DynamicsConfig,
    HoldContactModel,
    nearest_holds,
    regular_dt,
    synthesis_availability,
    trajectory_inverse_dynamics,
)
from pipeline.report._build import Motion

__all__ = ["move_energy", "optimal_motion"]


def optimal_motion(body: BodyModel, t: np.ndarray, q: np.ndarray, holds: np.ndarray, config: DynamicsConfig,
                   contact_model: HoldContactModel) -> Motion:  # fmt: skip
    """Forces and torques of the optimal timed trajectory ``q`` (N, nq) at ``t`` (N,), each foot's
    cone that of the hold it is nearest (``contact_model``, as in the timing optimisation).

    The timing stage ends its frames exactly at T, so the last step may be short: it is dropped
    (finite differences need a regular step).
    """
    steps = np.diff(t)
    if steps.size > 1 and abs(steps[-1] - steps[0]) > 1e-6 * steps[0]:
        t, q = t[:-1], q[:-1]
    data = body_data(body)
    points = contact_points(body, data, q)
    alpha = synthesis_availability(points, holds, regular_dt(t))
    contacts = contact_model.spec(alpha, nearest_holds(points, holds))
    result, _, _ = trajectory_inverse_dynamics(body, data, t, q, contacts, config)
    return Motion(
        t=t,
        q=q,
        forces=np.nan_to_num(result.f),
        torques=np.nan_to_num(result.tau),
        in_contact=alpha > 0.5,
        com=com(body, data, q),
    )


def move_energy(t: np.ndarray, torques: np.ndarray, key_times: np.ndarray) -> np.ndarray:
    """∫‖τ‖² dt over each move [key_k, key_{k+1}] (K − 1,), N²·m²·s (trapezoid on the frames inside)."""
    power = np.sum(torques**2, axis=1)
    out = np.zeros(len(key_times) - 1)
    for k in range(len(out)):
        inside = (t >= key_times[k]) & (t <= key_times[k + 1])
        if inside.sum() >= 2:
            out[k] = float(np.trapezoid(power[inside], t[inside]))
    return out
