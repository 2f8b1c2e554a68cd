"""Benchmark: full inverse dynamics (finite differences + RNEA/Jacobians + QP) of a 400-frame climb.

Compares the batched fast path with a plain per-frame loop that calls quadprog on each frame's QP,
on the same trajectory, in one run. Prints one JSON object.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np
import pinocchio as pin

from pipeline.body import ClimberConfig, body_data, build_body_model, default_pose
from pipeline.dynamics import (
    analysis_availability,
    assemble_qp,
    climbing_contacts,
    dynamics_terms,
    finite_differences,
    solve_id,
    solve_reference,
    torque_weights,
)

N, DT = 400, 0.01


def climb(body):
    """A smooth 4 s climbing-like motion from the default pose, with the hands changing holds."""
    rng = np.random.default_rng(0)
    modes = rng.normal(size=(3, body.nv)) * 0.12
    t = np.arange(N) * DT
    q = np.stack(
        [
            pin.integrate(
                body.model, default_pose(body), sum(m * (1 - np.cos((j + 1) * 1.5 * tk)) for j, m in enumerate(modes))
            )
            for tk in t
        ]
    )
    intervals = [[(0.0, 4.0)], [(0.0, 2.2), (2.6, 4.0)], [(0.0, 1.0), (1.4, 4.0)], [(0.0, 2.8), (3.2, 4.0)]]
    return t, q, analysis_availability(t, intervals)


def fast(body, data, q, contacts, w):
    v, a = finite_differences(body, q, DT)
    return solve_id(dynamics_terms(body, data, q, v, a), contacts, w)


def baseline(body, data, q, contacts, w):
    v, a = finite_differences(body, q, DT)
    for k in range(N):
        terms = dynamics_terms(body, data, q[k : k + 1], v[k : k + 1], a[k : k + 1])
        one = type(contacts)(
            contacts.weights[k : k + 1],
            contacts.available[k : k + 1],
            contacts.normals,
            contacts.mu,
            contacts.unilateral,
            contacts.n_facets,
        )
        solve_reference(assemble_qp(terms, one, w), "quadprog")


def best_time(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return min(times)


def main() -> None:
    body = build_body_model(ClimberConfig())
    data = body_data(body)
    _, q, alpha = climb(body)
    contacts, w = climbing_contacts(alpha), torque_weights(body, "limb")
    result = fast(body, data, q, contacts, w)
    t_fast = best_time(lambda: fast(body, data, q, contacts, w), 7)
    t_base = best_time(lambda: baseline(body, data, q, contacts, w), 3)
    print(
        json.dumps(
            {
                "frames_per_s": round(N / t_fast, 1),
                "baseline_frames_per_s": round(N / t_base, 1),
                "max_residual_N": float(result.residual.max()),
                "max_friction_violation_N": float(result.friction_violation.max()),
                "frames": N,
                "ok_frames": int(result.success.sum()),
                "fallback_frames": result.n_fallback,
            }
        )
    )


if __name__ == "__main__":
    argparse.ArgumentParser(description=__doc__.split("\n")[0]).parse_args()
    main()
