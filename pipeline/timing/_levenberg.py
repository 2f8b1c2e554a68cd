"""Bounded Levenberg-Marquardt on a Gauss-Newton model: the default timing solver.

The timing cost is a sum of squares of sums of squares (eq. 4.23, 4.27), badly conditioned along
the intervals (the total time is stiff, the split between moves is not): quasi-Newton methods
spend hundreds of evaluations learning that curvature, which the Gauss-Newton model
(``TimingProblem.gauss_newton``) gives at every iterate. Bounds (x >= 1 ms) are handled by
fixing the variables at a bound whose gradient points outwards and projecting the step; each step
is also capped to a fraction of every interval so a poor model far from the optimum cannot jump
into the aliasing region (intervals shorter than a frame).
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from pipeline.timing._solvers import SolveResult

__all__ = ["levenberg_marquardt"]

REJECT_GROWTH = 2.0
Model = Callable[[np.ndarray], tuple[float, np.ndarray, np.ndarray]]


def levenberg_marquardt(
    model: Model,
    value: Callable[[np.ndarray], float],
    x0: np.ndarray,
    *,
    bounds: tuple[float, float] = (1e-3, 5.0),
    max_iter: int = 200,
    rtol: float = 1e-4,
    window: int = 3,
    damping: float = 1e-2,
    max_rel_step: float = 0.5,
    floor: Callable[[np.ndarray], float] | None = None,
) -> SolveResult:
    """Minimise F (``model(x) -> (F, grad, GN Hessian)``; ``value(x) -> F`` for trial steps).

    Marquardt scaling (damping times the Hessian's diagonal), the damping adapted by the ratio of
    actual to predicted decrease (Nielsen's rule). Stops when sqrt(F) improved by less than
    ``rtol`` (relative) over the last ``window`` accepted steps, when the projected gradient
    vanishes, or when no step is accepted even with a very large damping. ``floor(x)``: a lower
    bound that moves with x (the timing's aliasing guard), taken at the current iterate.
    """
    t0 = time.perf_counter()
    lo, hi = bounds
    x = _feasible(np.asarray(x0, float), bounds, floor)
    F, g, H = model(x)
    evals, lam, nu, log, accepted = 1, damping, 2.0, [], [np.sqrt(F)]
    reason, success = f"iteration limit {max_iter}", False
    for it in range(max_iter):
        lo_k = lo if floor is None else max(lo, floor(x))
        step = _damped_step(x, g, H, lam, (lo_k, hi), max_rel_step)
        if step is None:
            reason, success = "projected gradient is zero", True
            break
        trial = _feasible(x + step, bounds, floor)
        step = trial - x
        pred = -(g @ step + 0.5 * step @ H @ step)
        F_new = value(trial)
        evals += 1
        rho = (F - F_new) / pred if pred > 0 else -np.inf
        log.append({"iter": it, "value": float(np.sqrt(min(F, F_new))), "rho": float(rho), "damping": lam})
        if rho > 1e-3:
            x = trial
            F, g, H = model(x)  # at the point just valued: the problem may reuse that forward pass
            evals += 1
            lam, nu = lam * max(1.0 / 3.0, 1.0 - (2.0 * rho - 1.0) ** 3), 2.0
            accepted.append(np.sqrt(F))
            if len(accepted) > window and accepted[-1 - window] - accepted[-1] < rtol * accepted[-1]:
                reason, success = f"value improved < {rtol:g} over {window} steps", True
                break
        else:
            lam, nu = lam * nu, REJECT_GROWTH * nu
            if lam > 1e8:
                reason, success = "no decrease even with a large damping", True
                break
    return SolveResult(x, float(np.sqrt(F)), evals, len(log), time.perf_counter() - t0, success, reason, log)


def _feasible(x: np.ndarray, bounds: tuple[float, float], floor) -> np.ndarray:
    """``x`` clipped to the bounds and to ``floor`` at its own value (a few fixed-point passes: the
    floor moves with x, by less than x does)."""
    x = np.clip(x, *bounds)
    for _ in range(0 if floor is None else 4):
        x = np.clip(x, max(bounds[0], floor(x)), bounds[1])
    return x


def _damped_step(x, g, H, lam, bounds, max_rel_step) -> np.ndarray | None:
    """Projected LM step, or None when every free direction has a zero gradient."""
    lo, hi = bounds
    free = ~(((x <= lo) & (g > 0)) | ((x >= hi) & (g < 0)))
    if not free.any() or not np.any(g[free]):
        return None
    Hf = H[np.ix_(free, free)]
    d = np.maximum(np.diag(Hf), 1e-12 * max(np.abs(np.diag(Hf)).max(), 1e-300))
    step = np.zeros_like(x)
    step[free] = np.linalg.solve(Hf + lam * np.diag(d), -g[free])
    ratio = np.max(np.abs(step) / (max_rel_step * x))
    if ratio > 1.0:  # a trust region relative to each interval
        step /= ratio
    return np.clip(x + step, lo, hi) - x
