"""Levenberg–Marquardt on the configuration manifold: the one damped least-squares solver of the body.

Minimises a sum of squared residuals ``|r(q)|^2`` over configurations q, stepping on the manifold
(``q ⊕ δ`` = :func:`pinocchio.integrate`), the step solving the damped normal equations

    (A + λ (diag(A) + floor I)) δ = -g,    A = JᵀJ, g = Jᵀr

(Marquardt's scaling by diag(A); ``floor`` keeps dofs that no residual sees solvable). A step is
taken when it lowers the cost: λ is then divided by ``decrease``, else multiplied by ``increase``
and the step retried from the same q. :data:`DAMPING` is the schedule of every caller (keypose IK,
marker IK, the trajectory's limb IK): λ₀ = 1e-3, ÷3 / ×5, λ in [1e-9, 1e6], floor 1e-6.

Chosen with ``scripts/bench_manifold_lm.py`` (36 schedules: λ₀ 1e-4 / 1e-3 / 1e-2, floor 1e-9 /
1e-6, maximum 1e6 / 1e8, ÷3×5 / ÷2×10 / ÷10×10) on the four fixture routes' keyposes, the
boulder_deadpoint limb path and a 54-marker fit. The keypose IK is the sensitive one: any other λ₀
or ratio lands some keyposes in another local minimum (up to 2 rad away), so its schedule is kept
exactly (the maximum never binds: 1e6 and 1e8 give identical keyposes); it is also the limb IK's.
The marker IK, which started at λ₀ 1e-4 with floor 1e-9, moves by at most 9e-7 (rad or m) under it
and needs 48 instead of 43 linearisations on that fit.

A problem may split into independent blocks (the trajectory's four limbs: disjoint unknowns and
residuals); they are solved side by side, one damping and one stopping test per block, from one
linearisation of all blocks per iteration. Non-convergence is a value (:class:`LMResult`), never an
exception: the caller decides what a stalled or unfinished solve means.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
import pinocchio as pin
import scipy.sparse as sp

from pipeline.errors import InputError

__all__ = ["DAMPING", "Damping", "LMProblem", "LMResult", "levenberg_marquardt", "solve_dense"]


@dataclass(frozen=True)
class Damping:
    """Levenberg–Marquardt damping schedule: λ starts at ``initial``, is divided by ``decrease``
    (down to ``minimum``) after a step that lowers the cost, multiplied by ``increase`` after one
    that does not; above ``maximum`` the block stops (stalled). ``floor`` is added to diag(A)."""

    initial: float = 1e-3
    decrease: float = 3.0
    increase: float = 5.0
    minimum: float = 1e-9
    maximum: float = 1e6
    floor: float = 1e-6

    def augment(self, A: np.ndarray | sp.spmatrix, lam: float) -> np.ndarray | sp.spmatrix:
        """``A + λ (diag(A) + floor I)`` for a square dense or sparse A."""
        if sp.issparse(A):
            return A + lam * sp.diags(A.diagonal() + self.floor)
        out = np.array(A, dtype=float)
        out[np.diag_indices_from(out)] += lam * (np.diag(A) + self.floor)
        return out


#: The one schedule (see the module docstring and ``scripts/bench_manifold_lm.py``).
DAMPING = Damping()


@dataclass(frozen=True)
class LMResult:
    """Outcome of :func:`levenberg_marquardt`.

    Attributes
    ----------
    q : ndarray
        Final configuration(s), the shape of ``q0``.
    converged : bool
        Every block stopped on ``rtol`` or ``step_tol`` (not on ``max_iter`` or the damping bound).
    iterations : int
        Steps tried (accepted or not) by the longest-running block.
    residual : float
        ``|r(q)|`` at the final q, all blocks together (the residuals' own units).
    reason : str
        How each block stopped ("converged", "stalled: …", "max_iter …").
    """

    q: np.ndarray
    converged: bool
    iterations: int
    residual: float
    reason: str

    def __bool__(self) -> bool:
        return self.converged


class LMProblem(Protocol):
    """A least-squares problem in independent blocks, as :func:`levenberg_marquardt` reads it.

    ``linearise(q)`` returns one linearisation per block (anything ``cost`` and ``step`` read);
    ``step(lin, lam, damping)`` is the block's damped step (through :meth:`Damping.augment`); ``retract(q, k,
    step)`` moves block k of q by it, in place; ``block(k)`` indexes block k's entries of q.
    """

    def linearise(self, q: np.ndarray) -> Sequence[Any]: ...
    def cost(self, lin: Any) -> float: ...
    def step(self, lin: Any, lam: float, damping: Damping) -> np.ndarray: ...
    def retract(self, q: np.ndarray, k: int, step: np.ndarray) -> None: ...
    def block(self, k: int) -> Any: ...


def levenberg_marquardt(
    problem: LMProblem,
    q0: np.ndarray,
    *,
    max_iter: int,
    rtol: float,
    step_tol: float = 0.0,
    damping: Damping | None = None,
) -> LMResult:
    """Minimise ``problem`` from ``q0`` (not modified).

    A block has converged when an accepted step lowers its cost by at most ``rtol`` times the cost,
    is shorter than ``step_tol`` (tangent norm) or reaches cost 0; it has stalled when λ exceeds
    ``damping.maximum`` (no step lowers the cost).
    """
    damping = DAMPING if damping is None else damping  # looked up here: the one schedule
    q = np.array(q0, dtype=float)
    if not np.isfinite(q).all():
        raise InputError(f"levenberg_marquardt: q0 has {int((~np.isfinite(q)).sum())} non-finite entries")
    lin = list(problem.linearise(q))
    if not lin:
        raise InputError("levenberg_marquardt: the problem has no blocks (linearise returned none)")
    cost = [problem.cost(x) for x in lin]
    lam, state = [damping.initial] * len(lin), [""] * len(lin)
    it = 0
    while it < max_iter and not all(state):
        it += 1
        active = [k for k, s in enumerate(state) if not s]
        trial, short = q.copy(), {}
        for k in active:
            step = problem.step(lin[k], lam[k], damping)
            short[k] = bool(np.linalg.norm(step) < step_tol)
            problem.retract(trial, k, step)
        new = problem.linearise(trial)
        for k in active:
            c = problem.cost(new[k])
            if c < cost[k]:
                done = cost[k] - c <= rtol * cost[k] or short[k] or c == 0.0  # 0: nothing left to lower
                q[problem.block(k)] = trial[problem.block(k)]
                lin[k], cost[k], lam[k] = new[k], c, max(lam[k] / damping.decrease, damping.minimum)
                state[k] = "converged" if done else ""
            else:
                lam[k] *= damping.increase
                state[k] = "stalled: no step lowers the cost" if lam[k] > damping.maximum else ""
    state = [s or f"max_iter {max_iter} reached" for s in state]
    reason = state[0] if len(set(state)) == 1 else "; ".join(f"block {k}: {s}" for k, s in enumerate(state))
    return LMResult(q, all(s == "converged" for s in state), it, float(np.sqrt(sum(cost))), reason)


@dataclass(frozen=True)
class _Dense:
    """One block: residuals r (m,) and Jacobian J (m, nv) of a single configuration q (nq,)."""

    model: pin.Model
    residuals: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]
    project: Callable[[np.ndarray], np.ndarray] | None

    def linearise(self, q: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
        r, J = self.residuals(q)
        if r.ndim != 1 or J.shape != (r.size, self.model.nv):
            nv = self.model.nv
            raise InputError(f"solve_dense: residuals gave r {r.shape}, J {J.shape}; expected (m,), (m, {nv})")
        return [(r, J)]

    def cost(self, lin: tuple[np.ndarray, np.ndarray]) -> float:
        return float(lin[0] @ lin[0])

    def step(self, lin: tuple[np.ndarray, np.ndarray], lam: float, damping: Damping) -> np.ndarray:
        r, J = lin
        return -np.linalg.solve(damping.augment(J.T @ J, lam), J.T @ r)

    def retract(self, q: np.ndarray, k: int, step: np.ndarray) -> None:
        moved = pin.integrate(self.model, q, step)
        q[:] = moved if self.project is None else self.project(moved)

    def block(self, k: int) -> slice:
        return slice(None)


def solve_dense(
    model: pin.Model,
    q0: np.ndarray,
    residuals: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]],
    *,
    max_iter: int,
    rtol: float,
    step_tol: float = 0.0,
    project: Callable[[np.ndarray], np.ndarray] | None = None,
    damping: Damping | None = None,
) -> LMResult:
    """:func:`levenberg_marquardt` for one configuration and dense residuals.

    Parameters
    ----------
    q0 : ndarray, shape (model.nq,)
    residuals : callable
        ``q -> (r, J)``: residuals (m,) and their Jacobian (m, model.nv) with respect to the
        tangent step δ of ``q ⊕ δ`` (pinocchio's LOCAL_WORLD_ALIGNED frame Jacobians for points).
    project : callable, optional
        Applied after every step (e.g. clamping hinges to their ranges).
    """
    q0 = np.asarray(q0, dtype=float)
    if q0.shape != (model.nq,):
        raise InputError(f"solve_dense: q0 has shape {q0.shape}; expected ({model.nq},)")
    return levenberg_marquardt(
        _Dense(model, residuals, project), q0, max_iter=max_iter, rtol=rtol, step_tol=step_tol, damping=damping
    )
