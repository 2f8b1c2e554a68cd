"""Robust non-linear least squares on point residuals: reweighted Levenberg-Marquardt, direct sparse steps.

The residual vector is (2 R,): R 2D point residuals in standard deviations; the robust loss acts on
each point's length (a rotation of the image does not change it), as ``scipy.optimize.least_squares``'
losses (``cauchy``, ``soft_l1``, ``huber``, ``linear``) act on scalars.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np
from scipy.sparse import csr_matrix, diags
from scipy.sparse.linalg import spsolve

__all__ = ["LeastSquaresProblem", "RobustFit", "robust_cost", "robust_levenberg_marquardt"]


class LeastSquaresProblem(Protocol):
    """Residuals (2 R,) of the unknowns x and their sparse Jacobian (2 R, len(x))."""

    def residuals(self, x: np.ndarray) -> np.ndarray: ...

    def jacobian(self, x: np.ndarray) -> csr_matrix: ...


@dataclass(frozen=True)
class RobustFit:
    """The unknowns at the minimum, the residuals (2 R,) there, residual evaluations, whether it converged."""

    x: np.ndarray
    fun: np.ndarray
    nfev: int
    converged: bool


def robust_cost(r: np.ndarray, loss: str, f_scale: float) -> tuple[np.ndarray, np.ndarray]:
    """Per point factor (r (R, 2) in sigmas): its robust cost and its IRLS weight, on the 2D residual's norm."""
    c = f_scale
    z = np.sum(r**2, axis=1) / c**2
    if loss == "huber":
        cost = np.where(z <= 1, z, 2 * np.sqrt(z) - 1)
        weight = np.where(z <= 1, 1.0, 1 / np.sqrt(np.maximum(z, 1e-300)))
    elif loss == "cauchy":
        cost, weight = np.log1p(z), 1 / (1 + z)
    elif loss == "soft_l1":
        cost, weight = 2 * (np.sqrt(1 + z) - 1), 1 / np.sqrt(1 + z)
    elif loss == "linear":  # plain least squares
        cost, weight = z, np.ones_like(z)
    else:
        raise ValueError(f"unknown robust loss {loss!r}: cauchy, soft_l1, huber or linear")
    return 0.5 * c**2 * cost, weight


def robust_levenberg_marquardt(
    problem: LeastSquaresProblem, x0: np.ndarray, *, loss: str, f_scale: float, max_steps: int
) -> RobustFit:
    """Minimise the robust cost by iteratively reweighted Levenberg-Marquardt on the sparse normal equations.

    Each step solves ``(J' W J + λ diag(J' W J)) dx = -J' W r`` directly (SuperLU): the graph is a
    tree of links hanging off a few references, whose long chains make an iterative solver (LSMR,
    least_squares' sparse trust region) crawl: 2 s on ``pan_tall`` against 0.1-0.3 s for the whole graph here.
    """
    x, r = x0, problem.residuals(x0).reshape(-1, 2)
    cost, weight = robust_cost(r, loss, f_scale)
    cost, lam, nfev = cost.sum(), 1e-3, 1
    for _ in range(max_steps):
        J = problem.jacobian(x)
        w = np.repeat(weight, 2)
        JtW = (diags(w) @ J).T.tocsr()
        A = (JtW @ J).tocsc()
        g = JtW @ r.ravel()
        damping = lam * A.diagonal() + 1e-12
        dx = -spsolve(A + diags(damping), g)
        if not np.all(np.isfinite(dx)):
            raise RuntimeError("the normal equations are singular")
        r_new = problem.residuals(x + dx).reshape(-1, 2)
        nfev += 1
        new_cost, new_weight = robust_cost(r_new, loss, f_scale)
        if new_cost.sum() < cost:
            small = cost - new_cost.sum() < 1e-9 * cost or np.abs(dx).max() < 1e-10
            x, r, weight, cost, lam = x + dx, r_new, new_weight, new_cost.sum(), max(lam / 3, 1e-9)
            if small:
                return RobustFit(x, r.ravel(), nfev, True)
        else:
            lam *= 4
            if lam > 1e8:
                return RobustFit(x, r.ravel(), nfev, True)  # no step lowers the cost: at its minimum
    return RobustFit(x, r.ravel(), nfev, False)
