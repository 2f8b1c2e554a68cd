"""Benchmark of the timing optimisers: Algorithm 1 (reference) vs Gauss-Newton / Levenberg-Marquardt
(default), with the exact-gradient L-BFGS (the previous default) alongside.

Same run, same problems, same faithful cost (eq. 4.28 with pipeline.dynamics, N_id = 4 N_x):

- ``cases``: the two boulder fixtures (all at once) and one 7-interval window of ``vertical_44``
  (moves B3-C2), every solver from x0 = 0.1 s; ``evals`` counts cost evaluations (a
  value-and-gradient call, a Gauss-Newton model or a trial value each count as one);
- ``route44_all_at_once``: the default solver on the whole 44-move route, x0 = 0.1 s;
- ``init_spread``: default solver on ``boulder_dyno`` from x0 = 0.03, 0.1, 0.15 s: mean over the
  intervals of the standard deviation across initialisations, before and after (ms).

The reference is capped at ``--ref-evals`` cost evaluations (default 5000; the thesis' budget is
1e5, which takes hours here on some cases); its ``reason`` says whether it stopped on its own.

Usage: ``python scripts/bench_timing.py [--quick] [--ref-evals N]`` (``--quick``: boulders only).
Prints one JSON object.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

from pipeline.body import build_body_model
from pipeline.dynamics import DynamicsConfig
from pipeline.keyposes import KeyposesConfig, solve_keyposes
from pipeline.route import load_route
from pipeline.timing import PathPhysics, TimingConfig, TimingProblem, optimize_timing, sample_counts, solve_window
from pipeline.trajectory import TrajectoryConfig, build_trajectory

ROUTES = Path(__file__).resolve().parents[1] / "fixtures" / "routes"


def _physics(name: str):
    route = load_route(ROUTES / f"{name}.yaml")
    body = build_body_model(route.climber)
    kp = solve_keyposes(route, body, KeyposesConfig())
    path = build_trajectory(route, kp, body, TrajectoryConfig()).path
    return route, PathPhysics(body, path, route.hold_positions(), DynamicsConfig())


class _Recorder:
    """Wraps the fast objectives (value and gradient, value, Gauss-Newton model): (wall time, value, x)
    of every call, to time when a cost is reached."""

    NAMES = ("value_and_grad", "fast_value", "gauss_newton")

    def __init__(self, problem: TimingProblem) -> None:
        self.problem, self.calls, self.t0 = problem, [], time.perf_counter()
        self.orig = {n: getattr(problem, n) for n in self.NAMES}
        for n in self.NAMES:
            setattr(problem, n, self._wrap(n))

    def _wrap(self, name: str):
        def call(x):
            out = self.orig[name](x)
            v = out if np.isscalar(out) else out[0]
            self.calls.append((time.perf_counter() - self.t0, np.sqrt(v) if name == "gauss_newton" else v, np.array(x)))
            return out

        return call

    def restore(self) -> None:
        for n, f in self.orig.items():
            setattr(self.problem, n, f)

    def time_to(self, target: float) -> float | None:
        """First time the faithful cost of a call's x was <= target (checked on the fast value first)."""
        for t, v, x in self.calls:
            if v <= 1.01 * target and self.problem.breakdown(x).total <= target:
                return round(t, 3)
        return None


def _compare(problem: TimingProblem, n_x: int, max_evals: int) -> dict:
    out, recs = {}, {}
    for key, solver in (("reference", "reference"), ("default", "gauss_newton"), ("lbfgs", "lbfgs")):
        cfg = TimingConfig(solver=solver, max_evals=max_evals)
        problem._qp.active = None  # every solver starts without cached active sets
        recs[key] = rec = _Recorder(problem)
        t0 = time.perf_counter()
        res = solve_window(problem, np.full(n_x, 0.1), cfg)
        wall = time.perf_counter() - t0
        rec.restore()
        out[key] = {
            "wall_s": round(wall, 3),
            "cost": problem.breakdown(res.x).total,
            "T_s": float(res.x.sum()),
            "evals": res.evals,
            "reason": res.reason,
        }
    out["speedup"] = round(out["reference"]["wall_s"] / out["default"]["wall_s"], 2)
    out["cost_ratio"] = out["default"]["cost"] / out["reference"]["cost"]
    out["lbfgs_speedup"] = round(out["reference"]["wall_s"] / out["lbfgs"]["wall_s"], 2)
    reach = recs["default"].time_to(out["reference"]["cost"])
    out["default_time_to_reference_cost_s"] = reach
    out["speedup_to_reference_cost"] = round(out["reference"]["wall_s"] / reach, 1) if reach else None
    return out


def _init_spread(physics, n_keys: int) -> dict:
    cfg = TimingConfig()
    n_x, n_id = sample_counts(n_keys, cfg.subkeys_per_interval, cfg.id_frames_per_x)
    problem = TimingProblem(physics, n_x, n_id)
    x0s = np.array([np.full(n_x, v) for v in cfg.x0_s])
    xs = np.array([solve_window(problem, x0, cfg).x for x0 in x0s])
    before, after = 1e3 * x0s.std(0).mean(), 1e3 * xs.std(0).mean()
    return {
        "std_initial_ms": round(float(before), 2),
        "std_optimal_ms": round(float(after), 2),
        "reduction_pct": round(100.0 * (1.0 - after / before), 1),
        "T_s": xs.sum(1).round(3).tolist(),
    }


def main(quick: bool, max_evals: int) -> dict:
    cases, physics = {}, {}
    for name in ("boulder_dyno", "boulder_deadpoint"):
        route, physics[name] = _physics(name)
        n_x, n_id = sample_counts(route.n_keys, 4, 4.0)
        cases[name] = _compare(TimingProblem(physics[name], n_x, n_id), n_x, max_evals)
        print(name, json.dumps(cases[name]), file=sys.stderr, flush=True)
    report = {"cases": cases}
    if not quick:
        route, ph = _physics("vertical_44")
        s_keys = np.linspace(0.0, 1.0, route.n_keys)
        a = 9  # moves B3 .. C2 (sets 10-17), with the foot match and the double move B4-B5
        prob = TimingProblem(ph, 28, 112, s_range=(s_keys[a], s_keys[a + 7]))
        cases["vertical_44_window_B3_C3"] = _compare(prob, 28, max_evals)
        print("window", json.dumps(cases["vertical_44_window_B3_C3"]), file=sys.stderr, flush=True)
        res = optimize_timing(ph, route.n_keys, TimingConfig(x0_s=(0.1,)))
        report["route44_all_at_once"] = {
            "wall_s": round(res.wall_s, 2),
            "cost": res.cost.total,
            "T_s": res.T,
            "evals": res.runs[0]["evals"],
            "n_x": res.n_x,
            "n_id": res.n_id,
        }
    report["init_spread"] = _init_spread(physics["boulder_dyno"], load_route(ROUTES / "boulder_dyno.yaml").n_keys)
    return report


if __name__ == "__main__":
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--quick", action="store_true")
    p.add_argument("--ref-evals", type=int, default=5000)
    a = p.parse_args()
    print(json.dumps(main(a.quick, a.ref_evals), indent=1))
