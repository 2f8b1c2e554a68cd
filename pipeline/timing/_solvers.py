"""The two timing optimisers: Algorithm 1 of the thesis (reference) and bounded L-BFGS (default)."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import minimize

__all__ = ["SolveResult", "adaptive_gradient_descent", "lbfgs"]

Objective = Callable[[np.ndarray], float]
ObjectiveGrad = Callable[[np.ndarray], tuple[float, np.ndarray]]


@dataclass
class SolveResult:
    """Outcome of one optimisation.

    Attributes
    ----------
    x : ndarray, shape (N_x,)
        Optimal intervals, s.
    value : float
        Objective at ``x`` (the solver's own objective).
    evals : int
        Objective evaluations (a value-and-gradient call counts as one).
    iterations : int
        Outer iterations.
    wall_s : float
        Wall-clock time, s.
    success : bool
        Whether the stop criterion (not a budget) ended the run.
    reason : str
        Why it stopped.
    log : list[dict]
        One entry per iteration: ``{"iter", "value", "step"}``.
    """

    x: np.ndarray
    value: float
    evals: int
    iterations: int
    wall_s: float
    success: bool
    reason: str
    log: list[dict] = field(default_factory=list)


class _Counted:
    def __init__(self, F: Objective, lo: float, hi: float, max_evals: int) -> None:
        self.F, self.lo, self.hi, self.max_evals, self.n = F, lo, hi, max_evals, 0

    def __call__(self, x: np.ndarray) -> float:
        self.n += 1
        return float(self.F(np.clip(x, self.lo, self.hi)))

    @property
    def spent(self) -> bool:
        return self.n >= self.max_evals


def adaptive_gradient_descent(
    F: Objective,
    x0: np.ndarray,
    *,
    fd_step: float = 1e-5,
    stop_step: float = 1e-5,
    bounds: tuple[float, float] = (1e-3, 5.0),
    max_evals: int = 100_000,
    max_k: int = 60,
) -> SolveResult:
    """Algorithm 1 (§4.4.2): exponentially adaptive gradient descent, faithful to the pseudo-code.

    ``G`` is the forward-difference gradient (spacing ``fd_step`` = Delta_g) normalised to unit
    length; steps are ``S(k) = x - 2^k Delta_k G`` with ``k`` carried over between iterations,
    raised while the cost keeps decreasing, lowered while the smaller step is better; the loop
    stops when the accepted update is shorter than Delta_k. Steps are projected on ``bounds``
    (the 1 ms lower bound of fig. 4.33); ``max_evals`` is the budget of fig. 4.34.
    """
    t0 = time.perf_counter()
    F = _Counted(F, *bounds, max_evals)
    x, k, log, reason = np.clip(np.asarray(x0, float), *bounds), 0, [], "update < Delta_k"
    fx = F(x)
    while True:
        G = _fd_gradient(F, x, fx, fd_step)
        norm = np.linalg.norm(G)
        if norm == 0.0 or F.spent:
            reason = "zero gradient" if norm == 0.0 else "evaluation budget spent"
            break
        G /= norm
        k, xk, fk = _exponential_step(F, x, fx, G, k, stop_step, bounds, max_k)
        update = float(np.linalg.norm(x - xk))
        x, fx = xk, fk
        log.append({"iter": len(log), "value": fx, "step": update, "k": k})
        if update < stop_step or F.spent:
            reason = reason if update < stop_step else "evaluation budget spent"
            break
    return SolveResult(x, fx, F.n, len(log), time.perf_counter() - t0, reason == "update < Delta_k", reason, log)


def _fd_gradient(F: _Counted, x: np.ndarray, fx: float, h: float) -> np.ndarray:
    g = np.empty_like(x)
    for i in range(x.size):
        xi = x.copy()
        xi[i] += h
        g[i] = (F(xi) - fx) / h
    return g


def _exponential_step(F, x, fx, G, k, unit, bounds, max_k):
    """Lines 5-11 of Algorithm 1; returns (k, S(k), F(S(k)))."""
    cache: dict[int, tuple[np.ndarray, float]] = {}

    def S(j: int) -> tuple[np.ndarray, float]:  # noqa: N802 (Algorithm 1 symbol)
        if j not in cache:
            xj = np.clip(x - 2.0**j * unit * G, *bounds)
            cache[j] = (xj, F(xj))
        return cache[j]

    if S(k)[1] < fx:
        while k < max_k and not F.spent and S(k + 1)[1] < S(k)[1]:
            k += 1
    else:
        while k > -max_k and not F.spent and S(k)[1] > S(k - 1)[1]:
            k -= 1
    return k, *S(k)


def lbfgs(
    FG: ObjectiveGrad,
    x0: np.ndarray,
    *,
    bounds: tuple[float, float] = (1e-3, 5.0),
    max_iter: int = 500,
    gtol: float = 1e-7,
    rtol: float = 0.0,
    window: int = 10,
    restarts: int = 2,
) -> SolveResult:
    """Bounded quasi-Newton (scipy L-BFGS-B) on a value-and-exact-gradient objective.

    ``rtol``: stop when the best value improved by less than ``rtol`` (relative) over the last
    ``window`` iterations (0: only scipy's own criteria). ``restarts``: after an abnormal
    line-search stop (the exact gradient jumps where a frame's QP active set changes), L-BFGS is
    restarted from its best point with an empty memory.
    """
    t0 = time.perf_counter()
    log: list[dict] = []
    x0 = np.clip(np.asarray(x0, float), *bounds)
    f0 = FG(x0)[0]
    scale = 1.0 / max(abs(f0), 1e-12)
    best = [np.inf]

    def fun(x: np.ndarray) -> tuple[float, np.ndarray]:
        v, g = FG(x)
        best[0] = min(best[0], v * scale)
        return v * scale, g * scale

    def callback(intermediate_result) -> None:
        log.append({"iter": len(log), "value": best[0] / scale, "x_sum": float(np.sum(intermediate_result.x))})
        if rtol > 0 and len(log) > window and log[-1 - window]["value"] - log[-1]["value"] < rtol * log[-1]["value"]:
            raise StopIteration  # scipy ends the run and returns its best point

    res, nfev, nit = None, 1, 0
    for _ in range(restarts + 1):  # a line-search failure at a kink: restart with a fresh memory
        prev = res
        res = minimize(
            fun,
            x0 if prev is None else prev.x,
            jac=True,
            method="L-BFGS-B",
            bounds=[bounds] * x0.size,
            options={"maxiter": max_iter - nit, "ftol": 1e-12, "gtol": gtol, "maxcor": 30},
            callback=callback,
        )
        nfev, nit = nfev + int(res.nfev), nit + int(res.nit)
        if prev is not None and res.fun >= prev.fun * (1 - 1e-9):
            res = prev
            break
        if "ABNORMAL" not in str(res.message) or nit >= max_iter:
            break
    stalled = "StopIteration" in str(res.message)
    reason = f"best value improved < {rtol:g} over {window} iterations" if stalled else str(res.message)
    return SolveResult(
        res.x, float(res.fun / scale), nfev, nit, time.perf_counter() - t0, bool(res.success) or stalled, reason, log
    )
