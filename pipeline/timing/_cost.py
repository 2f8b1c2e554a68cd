"""The timing cost (eq. 4.16-4.17, 4.21-4.28) on numpy arrays."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["CostBreakdown", "availability", "contact_weights", "cost_terms", "dsigmoid", "sigmoid", "total_cost"]

K1, K2 = 30.0, 3.0  # eq. 4.16 constants (§4.3.4)


def sigmoid(x):
    """sigma(x) = (1 - tanh(k1 x - k2)) / 2 (eq. 4.16), elementwise; ``x`` >= 0 (m or m/s)."""
    return 0.5 * (1.0 - np.tanh(K1 * x - K2))


def dsigmoid(x: np.ndarray) -> np.ndarray:
    """d sigma / dx of :func:`sigmoid` (numpy)."""
    return -0.5 * K1 * (1.0 - np.tanh(K1 * x - K2) ** 2)


def availability(d, speed):
    """Contact availability alpha = sigma(d) sigma(|v|) (eq. 4.17), shape of ``d``."""
    return sigmoid(d) * sigmoid(speed)


def contact_weights(alpha):
    """Per-contact QP weight W_k = 10^{4 (1 - 2 alpha)}: 1e-4 when available, 1e4 when not."""
    return 10.0 ** (4.0 * (1.0 - 2.0 * alpha))


@dataclass(frozen=True)
class CostBreakdown:
    """Eq. 4.28 and its two parts (norms of eq. 4.23 and 4.27).

    Attributes
    ----------
    actuation : float
        ||W_tau tilde-tau||, N^2 m^2 s (weighted integrated squared torques).
    contact : float
        ||tilde-f||, N^2 s (integrated squared air-contact forces).
    total : float
        sqrt(actuation^2 + contact^2): the minimised cost.
    """

    actuation: float
    contact: float
    total: float

    def as_dict(self) -> dict[str, float]:
        return {"actuation": self.actuation, "contact": self.contact, "total": self.total}


def cost_terms(tau, f, alpha, dt, w_tau):
    """Vectors tilde-tau (eq. 4.22-4.23) and tilde-f (eq. 4.26-4.27).

    Parameters
    ----------
    tau : array, shape (N_id, n_tau)
        Joint torques per frame (actuated components), N m.
    f : array, shape (N_id, 3 n_c)
        Contact forces per frame, limb-major (RF xyz, LF xyz, RH xyz, LH xyz), N.
    alpha : array, shape (N_id, n_c)
        Contact availability per frame and limb.
    dt : float
        Delta_id, s.
    w_tau : array, shape (n_tau,)
        Diagonal of W_tau.

    Returns
    -------
    (tilde_tau, tilde_f) : arrays of shapes (n_tau,) and (3 n_c,)
    """
    tt = w_tau * dt * (tau**2).sum(0)
    air = np.repeat(1.0 - alpha, 3, axis=1)
    tf = dt * (air * f**2).sum(0)
    return tt, tf


def total_cost(tilde_tau, tilde_f) -> CostBreakdown:
    """Eq. 4.28 from the two vectors of :func:`cost_terms` (numpy)."""
    a, c = float(np.linalg.norm(tilde_tau)), float(np.linalg.norm(tilde_f))
    return CostBreakdown(a, c, float(np.hypot(a, c)))
