"""Signal helpers of the validation: zero-phase low-pass filters, contact intervals from a state."""

from __future__ import annotations

import itertools

import numpy as np
import pinocchio as pin
from scipy.signal import butter, filtfilt

from pipeline.body import BodyModel
from pipeline.dynamics import finite_differences
from pipeline.errors import InputError

__all__ = ["boundary_differences", "intervals_from_states", "lowpass", "lowpass_configurations"]


def lowpass(x: np.ndarray, rate_hz: float, cutoff_hz: float, *, order: int = 4) -> np.ndarray:
    """Zero-phase Butterworth low-pass (``scipy.signal.filtfilt``) along axis 0.

    Parameters
    ----------
    x : ndarray, shape (N, ...)
        Regularly sampled signal; NaN is not allowed (fill gaps first).
    rate_hz, cutoff_hz : float
        Sampling rate and -3 dB cut-off (of the single pass), Hz; cutoff < rate / 2.
    """
    x = np.asarray(x, dtype=float)
    if not 0.0 < cutoff_hz < rate_hz / 2.0:
        raise InputError(f"lowpass: cutoff {cutoff_hz} Hz must lie in (0, {rate_hz / 2}) Hz for rate {rate_hz} Hz")
    if np.isnan(x).any():
        raise InputError("lowpass: the signal has NaN samples; fill the gaps before filtering")
    b, a = butter(order, cutoff_hz / (rate_hz / 2.0))
    if x.shape[0] <= 3 * max(len(a), len(b)):
        raise InputError(f"lowpass: {x.shape[0]} samples are too few for an order-{order} zero-phase filter")
    return filtfilt(b, a, x, axis=0)


def lowpass_configurations(body: BodyModel, q: np.ndarray, rate_hz: float, cutoff_hz: float) -> np.ndarray:
    """Low-pass a configuration trajectory (N, nq) on the group: filter difference(q_0, q_k), integrate back.

    Quaternion joints stay unit; valid while each joint turns less than pi from frame 0 (true of
    walking and vaulting limbs; the root's rotation is filtered the same way).
    """
    ref = q[0]
    dq = np.array([pin.difference(body.model, ref, qk) for qk in q])
    return np.array([pin.integrate(body.model, ref, x) for x in lowpass(dq, rate_hz, cutoff_hz)])


def intervals_from_states(t: np.ndarray, on: np.ndarray) -> list[tuple[float, float]]:
    """[(t_start, t_end), ...] of the runs of True in ``on`` (N,) sampled at times ``t`` (N,)."""
    on = np.asarray(on, dtype=bool)
    if on.shape != np.shape(t):
        raise InputError(f"intervals_from_states: states {on.shape} and times {np.shape(t)} differ")
    edges = np.flatnonzero(np.diff(on.astype(int)))
    bounds = np.r_[0, edges + 1, on.size]
    return [(float(t[a]), float(t[b - 1])) for a, b in itertools.pairwise(bounds) if on[a]]


def boundary_differences(body: BodyModel, q: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """The core's finite differences, with valid first and last frames.

    :func:`pipeline.dynamics.finite_differences` sets the first velocity and the last acceleration
    to zero (its convention for a trajectory that starts and ends at rest). A clip cut out of a motion
    does not, so one frame is added at each end by constant-acceleration extrapolation on the group,
    differentiated, and dropped again.

    Returns
    -------
    v, a : ndarray, shape (N, nv)
    """
    if len(q) < 3:
        raise InputError(f"boundary_differences: need >= 3 frames, got {len(q)}")
    d = [pin.difference(body.model, q[k], q[k + 1]) for k in (0, 1, -3, -2)]
    first = pin.integrate(body.model, q[0], -(2 * d[0] - d[1]))
    last = pin.integrate(body.model, q[-1], 2 * d[3] - d[2])
    v, a = finite_differences(body, np.vstack([first, q, last]), dt)
    return v[1:-1], a[1:-1]
