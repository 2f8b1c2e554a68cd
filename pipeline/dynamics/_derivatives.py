"""Velocities and accelerations of a sampled trajectory by finite differences on the Lie group."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from pipeline.body import BodyModel, check_q
from pipeline.errors import InputError

__all__ = ["finite_differences"]


def finite_differences(body: BodyModel, q: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Backward-difference velocities and central-difference accelerations (thesis §4.3.4).

    ``v_k = difference(q_{k-1}, q_k) / dt`` and ``a_k = (v_{k+1} - v_k) / dt`` (so a is the central
    second difference of q); the undefined bounds, the first velocity and the last acceleration,
    are zero. Differences use ``pinocchio.difference`` (quaternions stay on the group).

    Parameters
    ----------
    q : ndarray, shape (N, nq)
        Configurations at regular times.
    dt : float
        Time step, s (> 0).

    Returns
    -------
    v, a : ndarray, shape (N, nv)
    """
    q = check_q(body, q)
    if q.ndim != 2 or q.shape[0] < 2:
        raise InputError(f"finite_differences: q must be (N >= 2, nq), got shape {q.shape}")
    if not dt > 0.0:
        raise InputError(f"finite_differences: dt must be > 0 s, got {dt}")
    v = np.zeros((q.shape[0], body.nv))
    for k in range(1, q.shape[0]):
        v[k] = pin.difference(body.model, q[k - 1], q[k]) / dt
    a = np.zeros_like(v)
    a[:-1] = (v[1:] - v[:-1]) / dt
    return v, a
