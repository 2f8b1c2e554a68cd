"""Timing optimisation of a whole path: several initialisations, all at once or by windows (§4.4.2-4.4.3)."""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.optimize import minimize_scalar
from threadpoolctl import threadpool_limits

from pipeline.timing._config import TimingConfig
from pipeline.timing._cost import CostBreakdown
from pipeline.timing._levenberg import levenberg_marquardt
from pipeline.timing._problem import FramePhysics, TimingProblem
from pipeline.timing._sampling import sample_counts, subkey_grid
from pipeline.timing._solvers import SolveResult, adaptive_gradient_descent, lbfgs

__all__ = ["TimingResult", "best_scaling", "optimize_timing", "solve_window"]

_COARSE_RTOL_FACTOR = 10.0
# an even split of the coarse solution typically costs 1-3x the uniform timing of the same T (and
# still starts the fine level in a better basin); a degenerate one costs orders of magnitude more
_DEGENERATE = 100.0
_MODEL_AGREEMENT = 0.01  # fast vs faithful cost at a result: within this, the fast cost's ranking is trusted


@dataclass
class TimingResult:
    """Optimal timing of one path.

    Attributes
    ----------
    x : ndarray, shape (N_x,)
        Intervals between sub-keyposes, s.
    s_subkeys, t_subkeys : ndarray, shape (N_x + 1,)
        The timing function t(s) at the sub-keyposes, s.
    move_durations : ndarray, shape (N_keys - 1,)
        Duration of each move (keypose k to k + 1), s.
    cost : CostBreakdown
        Eq. 4.28 (faithful) at ``x``.
    n_x, n_id : int
    runs : list[dict]
        One entry per initialisation / window: x0, solver, evals, wall_s, cost, reason.
    wall_s : float
    """

    x: np.ndarray
    s_subkeys: np.ndarray
    t_subkeys: np.ndarray
    move_durations: np.ndarray
    cost: CostBreakdown
    n_x: int
    n_id: int
    runs: list[dict] = field(default_factory=list)
    wall_s: float = 0.0

    @property
    def T(self) -> float:  # noqa: N802 (thesis symbol)
        """Total time, s."""
        return float(self.t_subkeys[-1])


def solve_window(problem: TimingProblem, x0: np.ndarray, config: TimingConfig) -> SolveResult:
    """One optimisation of ``problem`` from ``x0`` with the configured solver."""
    bounds = (config.x_min_s, config.x_max_s)
    if problem.drift:
        problem.set_drift_scale(x0)
    if config.solver == "reference":
        return adaptive_gradient_descent(
            problem.cost,
            x0,
            fd_step=config.fd_step,
            stop_step=config.stop_step,
            bounds=bounds,
            max_evals=config.max_evals,
        )
    if config.solver == "gauss_newton":
        return _gauss_newton_window(problem, x0, config)
    k = config.subkeys_per_interval
    fast = problem.fast_value
    starts = [best_scaling(fast, x0, bounds)]  # the uniform timing at its best overall speed
    if config.multilevel and _has_coarse_level(problem, config):
        starts.append(best_scaling(fast, _coarse_start(problem, x0, k, config), bounds))
    start = min(starts, key=fast)  # the coarse solution, unless it is worse than the uniform timing
    res = lbfgs(
        problem.value_and_grad, start, bounds=bounds, max_iter=config.max_iter, gtol=config.gtol, rtol=config.rtol
    )
    return _no_worse_than_starts(problem, res, starts)


def _gauss_newton_window(problem: TimingProblem, x0: np.ndarray, config: TimingConfig) -> SolveResult:
    """Levenberg-Marquardt on the Gauss-Newton model, started from the coarse level's solution
    (one interval per move, split evenly) or, without a coarse level, from the uniform timing at
    its best overall speed. The coarse solution sets the split of time between moves, which decides
    the basin: from the uniform timing the fine level ends in a worse local optimum on the
    vertical_44 window (1.34e6 against 1.20e6). ``evals`` and ``wall_s`` count both levels."""
    t0, n0 = time.perf_counter(), problem.n_fast
    bounds = (config.x_min_s, config.x_max_s)
    start, coarse_evals = None, 0
    if config.multilevel and _has_coarse_level(problem, config):
        start, coarse_evals = _coarse_level_start(problem, x0, config)
    if start is None:
        start = best_scaling(problem.fast_value, x0, bounds)
    res = _no_worse_than_starts(problem, _levenberg(problem, start, bounds, config, config.rtol), [start])
    return replace(res, evals=problem.n_fast - n0 + coarse_evals, wall_s=time.perf_counter() - t0)


def _coarse_level_start(problem: TimingProblem, x0: np.ndarray, config: TimingConfig) -> tuple[np.ndarray | None, int]:
    """The coarse level's solution split evenly (None if degenerate) and the coarse evaluations spent."""
    k = config.subkeys_per_interval
    coarse = _coarse_problem(problem, k)
    bounds = (config.x_min_s * k, config.x_max_s * k)
    xc = best_scaling(coarse.fast_value, x0.reshape(-1, k).sum(1), bounds)
    rc = _levenberg(coarse, xc, bounds, config, _COARSE_RTOL_FACTOR * config.rtol, config.alias_guard)
    start = np.repeat(rc.x / k, k)
    if problem.fast_value(start) > _DEGENERATE * problem.fast_value(np.full(x0.size, start.mean())):
        return None, coarse.n_fast  # far worse than the uniform timing of its own T
    return start, coarse.n_fast


def _levenberg(
    problem: TimingProblem, x0: np.ndarray, bounds, config: TimingConfig, rtol: float, guard: float = 0.0
) -> SolveResult:
    """LM on ``problem``; ``guard`` > 0 keeps every interval >= guard x the frame step T / (N_id - 1)."""
    step_floor = guard / (problem.n_id - 1)
    floor = (lambda x: step_floor * float(np.sum(x))) if guard > 0 else None
    return levenberg_marquardt(
        problem.gauss_newton,
        lambda x: problem.fast_value(x) ** 2,
        x0,
        bounds=bounds,
        max_iter=config.max_iter,
        rtol=rtol,
        floor=floor,
    )


def _has_coarse_level(problem: TimingProblem, config: TimingConfig) -> bool:
    k = config.subkeys_per_interval
    return k > 1 and problem.n_x % k == 0 and problem.n_x // k >= 3


def _coarse_problem(problem: TimingProblem, k: int) -> TimingProblem:
    """The same sub-path with one interval per move: k times fewer intervals and frames."""
    return TimingProblem(
        problem.physics,
        problem.n_x // k,
        max(3, round(problem.n_id / k)),
        s_range=(problem.s0, problem.s1),
        drift_weight=0.0,
    )


def _no_worse_than_starts(problem: TimingProblem, res: SolveResult, starts: list[np.ndarray]) -> SolveResult:
    """The fast cost is a model of the faithful one: where they disagree (e.g. frames whose QP is
    infeasible, which only the faithful cost sees), its optimum can be worse than where it started.
    The result is then the start with the lowest faithful cost, and ``reason`` says so.

    Where both costs agree at the result (within ``_MODEL_AGREEMENT``) and the fast cost fell by
    more than that from every start, the starts are not re-evaluated on the faithful cost (one
    faithful evaluation costs as much as five fast ones)."""
    c_res = problem.cost(res.x)
    fast = getattr(problem, "fast_value", None)
    if fast is not None:
        f_res = fast(res.x)
        if abs(c_res - f_res) <= _MODEL_AGREEMENT * c_res and all(
            f_res * (1.0 + 2.0 * _MODEL_AGREEMENT) < fast(x) for x in starts
        ):
            return res
    costs = [c_res, *(problem.cost(x) for x in starts)]
    best = int(np.argmin(costs))
    if best == 0:
        return res
    return replace(
        res,
        x=starts[best - 1],
        value=costs[best],
        success=False,
        reason=f"{res.reason}; kept start {best} (faithful cost {costs[best]:.4g} < {costs[0]:.4g})",
    )


def _coarse_start(problem: TimingProblem, x0: np.ndarray, k: int, config: TimingConfig) -> np.ndarray:
    """Solve the same sub-path with one interval per move (k times fewer x and frames), then split
    each optimal interval into k equal ones: the initial guess of the full problem."""
    coarse = _coarse_problem(problem, k)
    bounds = (config.x_min_s * k, config.x_max_s * k)
    xc = best_scaling(coarse.fast_value, x0.reshape(-1, k).sum(1), bounds)
    # only a starting point: a looser stop (the fine level refines it anyway)
    res = lbfgs(
        coarse.value_and_grad,
        xc,
        bounds=bounds,
        max_iter=config.max_iter,
        gtol=config.gtol,
        rtol=_COARSE_RTOL_FACTOR * config.rtol,
    )
    return np.repeat(res.x / k, k)


def best_scaling(F, x0: np.ndarray, bounds: tuple[float, float], max_factor: float = 8.0) -> np.ndarray:
    """``c x0`` with the scalar c in [1/max_factor, max_factor] minimising F (bounded Brent on log c).

    The cost is very stiff along the total time T (~1/T^3 fast, ~T slow): the first phase of the
    default solver therefore fixes the overall speed of the initial timing, then L-BFGS shapes it.
    """
    lo, hi = bounds

    def f(log_c: float) -> float:
        return F(np.clip(np.exp(log_c) * x0, lo, hi))

    r = minimize_scalar(
        f, bounds=(-np.log(max_factor), np.log(max_factor)), method="bounded", options={"xatol": 0.02, "maxiter": 30}
    )
    return np.clip(np.exp(r.x) * x0, lo, hi) if r.fun < f(0.0) else x0


def optimize_timing(physics: FramePhysics, n_keys: int, config: TimingConfig) -> TimingResult:
    """Optimal timing of the path of ``physics`` (``n_keys`` keyposes at regular s).

    All at once: one problem with N_x = k (N_keys - 1) intervals, solved from every ``x0_s``; the
    lowest faithful cost wins. Segmented (``config.segmented``): overlapping windows of
    ``segment_intervals`` moves centred on each move, each move's intervals post-selected among
    the windows where it is one of the three central moves (§4.4.3).
    """
    with threadpool_limits(1):  # tiny batched kernels: BLAS threads only add overhead (1.2-1.3x on 2 cores)
        return _optimize_timing(physics, n_keys, config)


def _optimize_timing(physics: FramePhysics, n_keys: int, config: TimingConfig) -> TimingResult:
    t0 = time.perf_counter()
    k = config.subkeys_per_interval
    n_x, n_id = sample_counts(n_keys, k, config.id_frames_per_x)
    full = TimingProblem(physics, n_x, n_id, drift_weight=config.drift_weight)
    if config.segmented and n_keys - 1 > config.segment_intervals:
        x, runs = _segmented(physics, n_keys, config)
    else:
        x, runs = _multi_start(full, n_x, config)
    return _result(full, x, n_keys, runs, time.perf_counter() - t0)


def _multi_start(problem: TimingProblem, n_x: int, config: TimingConfig) -> tuple[np.ndarray, list[dict]]:
    best, runs = None, []
    for x0 in config.x0_s:
        res = solve_window(problem, np.full(n_x, x0), config)
        c = problem.breakdown(res.x).total
        runs.append(_run_entry(x0, config.solver, res, c))
        if best is None or c < best[0]:
            best = (c, res.x)
    return best[1], runs


def _segmented(physics: FramePhysics, n_keys: int, config: TimingConfig) -> tuple[np.ndarray, list[dict]]:
    n_moves, w, k = n_keys - 1, config.segment_intervals, config.subkeys_per_interval
    s_keys = np.linspace(0.0, 1.0, n_keys)
    windows = sorted({min(max(c - w // 2, 0), n_moves - w) for c in range(n_moves)})
    per_window, runs = {}, []
    for a in windows:
        n_x, n_id = sample_counts(w + 1, k, config.id_frames_per_x)
        prob = TimingProblem(physics, n_x, n_id, s_range=(s_keys[a], s_keys[a + w]), drift_weight=config.drift_weight)
        x, sub = _multi_start(prob, n_x, config)
        per_window[a] = x.reshape(w, k)
        runs += [{**r, "window": [a, a + w]} for r in sub]
    x = np.concatenate([_post_select(m, per_window, w) for m in range(n_moves)])
    return x, runs


def _post_select(m: int, per_window: dict[int, np.ndarray], w: int) -> np.ndarray:
    """Move ``m``'s intervals: among the windows where it is central (or, failing that, any window
    holding it), the candidate closest to the candidates' mean (§4.4.3)."""
    central = [x[m - a] for a, x in per_window.items() if a <= m < a + w and abs(m - (a + w // 2)) <= 1]
    cands = central or [x[m - a] for a, x in per_window.items() if a <= m < a + w]
    mean = np.mean(cands, axis=0)
    return cands[int(np.argmin([np.linalg.norm(c - mean) for c in cands]))]


def _run_entry(x0: float, solver: str, res: SolveResult, cost: float) -> dict:
    return {
        "x0_s": x0,
        "solver": solver,
        "evals": res.evals,
        "iterations": res.iterations,
        "wall_s": res.wall_s,
        "cost": cost,
        "T_s": float(np.sum(res.x)),
        "success": res.success,
        "reason": res.reason,
    }


def _result(problem: TimingProblem, x: np.ndarray, n_keys: int, runs: list[dict], wall: float) -> TimingResult:
    t_sub = np.concatenate([[0.0], np.cumsum(x)])
    k = (x.size) // (n_keys - 1)
    moves = np.diff(t_sub[::k])
    return TimingResult(
        x, subkey_grid(x.size), t_sub, moves, problem.breakdown(x), problem.n_x, problem.n_id, runs, wall
    )
