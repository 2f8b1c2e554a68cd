"""Benchmark of the trajectory stage on a route fixture: smoothness of q(s), contacts, limits, build time.

Prints one JSON object. Roughness: the path's development phi (cumulated ``pinocchio.difference``
of successive samples), |d2 phi / ds2| max over dofs per sample, normalised by (number of moves)^2
(rad per move^2); ``rough_*`` on the samples, ``fine_*`` on the cubic-spline path at 64 points per
move. ``--costs`` adds the faithful timing cost at uniform move durations 0.2-1.0 s (its minimum
tells where the optimal timing will be). Times are CPU seconds of this process.

Usage: .venv/bin/python scripts/bench_trajectory.py [ROUTE] [--costs]
(ROUTE: fixtures/routes/<ROUTE>.yaml, default vertical_44)
"""

from __future__ import annotations

import argparse
import itertools
import json
import time
from pathlib import Path

import numpy as np
import pinocchio as pin

from pipeline.body import HINGE_RANGES, body_data, build_body_model, cone_margins, contact_points
from pipeline.keyposes import KeyposesConfig, solve_keyposes
from pipeline.keyposes._ik import CLEARANCE_FRAMES
from pipeline.route import load_route
from pipeline.trajectory import TrajectoryConfig, build_trajectory

ROOT = Path(__file__).resolve().parents[1]


def roughness(body, q: np.ndarray, ds: float, n_moves: int) -> np.ndarray:
    """Per interior sample: max over dofs of |d2 phi/ds2| / n_moves^2."""
    steps = np.stack([pin.difference(body.model, a, b) for a, b in itertools.pairwise(q)])
    return np.abs(np.diff(steps, axis=0)).max(1) / ds**2 / n_moves**2


def main(name: str, costs: bool) -> dict:
    route = load_route(ROOT / "fixtures" / "routes" / f"{name}.yaml")
    body = build_body_model(route.climber)
    data = body_data(body)
    t0 = time.process_time()
    kp = solve_keyposes(route, body, KeyposesConfig())
    t1 = time.process_time()
    tr = build_trajectory(route, kp, body, TrajectoryConfig())
    t2 = time.process_time()
    nm = route.n_keys - 1
    m = roughness(body, tr.path.q, tr.path.s[1], nm)
    s_fine = np.linspace(0.0, 1.0, nm * 64 + 1)
    _, d2 = tr.path.derivatives(body, s_fine)
    mf = np.abs(d2).max(1) / nm**2
    q_fine = tr.path(s_fine)
    z = []
    for q in q_fine[::4]:
        pin.framesForwardKinematics(body.model, data, q)
        z.append(min(data.oMf[body.frame_id(f)].translation[2] for f in CLEARANCE_FRAMES))
    hinge = max(
        max(lo - q[body.idx_q[j]][0], q[body.idx_q[j]][0] - hi, 0.0)
        for q in q_fine
        for j, (lo, hi) in HINGE_RANGES.items()
    )
    out = {
        "route": name,
        "keyposes_cpu_s": round(t1 - t0, 2),
        "trajectory_cpu_s": round(t2 - t1, 2),
        "rough_max": round(float(m.max()), 1),
        "rough_p99": round(float(np.percentile(m, 99)), 1),
        "rough_median": round(float(np.median(m)), 2),
        "fine_max": round(float(mf.max()), 1),
        "contact_distance_max_cm": round(float(np.nanmax(tr.distance)) * 100, 2),
        "contact_distance_p99_cm": round(float(np.nanpercentile(tr.distance, 99)) * 100, 2),
        "keypose_distance_max_cm": round(float(np.nanmax(kp.distance)) * 100, 2),
        "contact_point_z_min_cm": round(float(contact_points(body, data, q_fine)[..., 2].min()) * 100, 2),
        "knee_elbow_ankle_head_z_min_cm": round(min(z) * 100, 2),
        "hinge_overshoot_rad": round(float(hinge), 4),
        "cone_margin_min_rad": round(float(cone_margins(body, q_fine).min()), 3),
    }
    if costs:
        out["faithful_cost_at_move_s"] = uniform_costs(body, route, tr.path)
    return out


def uniform_costs(body, route, path) -> dict[str, float]:
    """Faithful timing cost with every move lasting d seconds (TimingProblem.breakdown)."""
    from pipeline.dynamics import DynamicsConfig
    from pipeline.timing import PathPhysics, TimingProblem, sample_counts

    physics = PathPhysics(body, path, route.hold_positions(), DynamicsConfig())
    n_x, n_id = sample_counts(route.n_keys, 4, 4.0)
    problem = TimingProblem(physics, n_x, n_id)
    return {str(d): float(f"{problem.breakdown(np.full(n_x, d / 4)).total:.3g}") for d in (0.2, 0.3, 0.5, 0.7, 1.0)}


if __name__ == "__main__":
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("route", nargs="?", default="vertical_44")
    p.add_argument("--costs", action="store_true")
    a = p.parse_args()
    print(json.dumps(main(a.route, a.costs)))
