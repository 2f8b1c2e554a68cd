"""Damping schedules of the one manifold Levenberg–Marquardt, on its three callers; prints JSON.

Usage: .venv/bin/python scripts/bench_manifold_lm.py

For each candidate schedule (pipeline.body._manifold_lm.Damping) it runs
- keyposes: solve_keyposes on every route of fixtures/routes (one IK solve per keypose);
- marker IK: fit_markers on three poses of 54 synthetic markers (the tests' marker set), exact and
  with 1 cm noise;
- limb IK: fit_limbs over the boulder_deadpoint path (8 samples per move, the tests' set-up);
and reports the pinocchio linearisations each needed (computeJointJacobians calls: the cost of a
solve) and how far its result lies from that of the caller's former schedule (SEPARATE):
max |q - q_separate| over all entries.
"""

from __future__ import annotations

import argparse
import itertools
import json
import os
import sys
from pathlib import Path
from unittest import mock

import numpy as np
import pinocchio as pin

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import pipeline.body._manifold_lm as manifold_lm  # noqa: E402
from pipeline.body import (  # noqa: E402
    ClimberConfig,
    MarkerSet,
    body_data,
    build_body_model,
    contact_points,
    fit_markers,
    marker_positions,
    pose_from_rotations,
)
from pipeline.body._manifold_lm import Damping  # noqa: E402
from pipeline.keyposes import KeyposesConfig, solve_keyposes  # noqa: E402
from pipeline.route import load_route  # noqa: E402
from pipeline.trajectory._correct import contact_targets  # noqa: E402
from pipeline.trajectory._interp import choose_longest_paths, interpolate_keys  # noqa: E402
from pipeline.trajectory._limbfit import LimbWeights, fit_limbs  # noqa: E402

ROUTES = ROOT / "fixtures" / "routes"
BODIES = (
    "lower_trunk r_thigh r_shank r_foot l_thigh l_shank l_foot mid_trunk upper_trunk head r_clavicle "
    "r_upper_arm r_forearm r_hand l_clavicle l_upper_arm l_forearm l_hand"
).split()


def _marker_problem():
    body = build_body_model(ClimberConfig(mass_kg=70.0, height_m=1.75))
    rng = np.random.default_rng(0)
    names = tuple(f"{b}_{i}" for b in BODIES for i in range(3))
    markers = MarkerSet(names, tuple(b for b in BODIES for _ in range(3)), rng.uniform(-0.08, 0.08, (len(names), 3)))

    def pose(scale: float) -> np.ndarray:
        rot = {"r_hip": (0.4 * scale, 0.1, 0.0), "r_knee": 0.6 * scale, "l_hip": (-0.3 * scale, 0.0, 0.1)}
        rot |= {"lumbar": (0.1, 0.05 * scale, 0.0), "r_shoulder": (0.2, 0.0, 0.3 * scale), "r_elbow": 0.5 * scale}
        return pose_from_rotations(body, (0.1, 1.0, 0.2), rot, root_rotation=(0.0, 0.3 * scale, 0.05))

    X = marker_positions(body, markers, np.stack([pose(s) for s in (0.9, 1.0, 1.1)]))
    noisy = X + np.random.default_rng(1).normal(0, 0.01, X.shape)
    return body, markers, X, noisy, pose(0.7)


GROUPS = ("keyposes", "limbs", "markers")
#: The schedules each caller had before the one LM (keypose IK, limb IK, marker IK).
SEPARATE = {
    "keyposes": Damping(initial=1e-3, maximum=1e8, floor=1e-6),
    "limbs": Damping(initial=1e-3, maximum=1e6, floor=1e-6),
    "markers": Damping(initial=1e-4, maximum=1e6, floor=1e-9),
}


def _counted(problems, damping: Damping | dict[str, Damping]) -> tuple[dict[str, np.ndarray], dict[str, int]]:
    counts: dict[str, int] = {}
    real = pin.computeJointJacobians
    current = {"key": ""}

    def count(*args):
        counts[current["key"]] = counts.get(current["key"], 0) + 1
        return real(*args)

    results = {}
    for group in GROUPS:
        current["key"] = group
        schedule = damping[group] if isinstance(damping, dict) else damping
        patch_lm = mock.patch.object(manifold_lm, "DAMPING", schedule)
        with patch_lm, mock.patch.object(pin, "computeJointJacobians", count):
            results |= _run_group(problems, group)
    return results, counts


def _run_group(problems, group: str) -> dict[str, np.ndarray]:
    body, data, routes, path, marker = problems
    if group == "keyposes":
        return {f"keyposes/{n}": _keyposes(body, r) for n, r in routes.items()}
    if group == "limbs":
        return {"limbs/path": fit_limbs(body, data, *path, LimbWeights(), max_iter=30)}
    mbody, markers, X, noisy, start = marker
    return {
        "markers/exact": fit_markers(mbody, markers, X, start, posture_default=0.0).q,
        "markers/noisy": fit_markers(mbody, markers, noisy, start).q,
    }


def _keyposes(body, route) -> np.ndarray:
    """Keyposes (K, nq); NaN where a limb ends off its hold (strict mode's failure)."""
    q = solve_keyposes(route, body, KeyposesConfig(strict=False))
    return np.where(q.success[:, None], q.q, np.nan)


def _problems():
    body = build_body_model(ClimberConfig())
    data = body_data(body)
    routes = {p.stem: load_route(p) for p in sorted(ROUTES.glob("*.yaml"))}
    route = routes["boulder_deadpoint"]
    kp = solve_keyposes(route, body, KeyposesConfig())
    s_keys, s = np.linspace(0, 1, route.n_keys), np.linspace(0, 1, (route.n_keys - 1) * 8 + 1)
    q0 = interpolate_keys(body, kp.q, s_keys, s, choose_longest_paths(body, kp.q, s_keys))
    targets = contact_targets(route, contact_points(body, data, q0), s, s_keys, lift_m=0.06, clearance_m=0.03)
    return body, data, routes, (q0, targets), _marker_problem()


def main() -> None:
    argparse.ArgumentParser(description=__doc__.splitlines()[0]).parse_args()
    problems = _problems()
    reference, ref_counts = _counted(problems, SEPARATE)
    rows = []
    for initial, floor, maximum, (dec, inc) in itertools.product(
        (1e-4, 1e-3, 1e-2), (1e-9, 1e-6), (1e6, 1e8), ((3.0, 5.0), (2.0, 10.0), (10.0, 10.0))
    ):
        damping = Damping(initial=initial, decrease=dec, increase=inc, maximum=maximum, floor=floor)
        results, counts = _counted(problems, damping)
        diff = {g: max(float(np.nanmax(np.abs(results[k] - reference[k]))) for k in results if k.startswith(g))
                for g in GROUPS}  # fmt: skip
        unreached = sum(int(np.isnan(results[k][:, 0]).sum()) for k in results if k.startswith("keyposes"))
        rows.append({"damping": damping.__dict__, "linearisations": counts, "max_abs_dq_vs_separate": diff,
                     "keyposes_unreached": unreached})  # fmt: skip
    separate = {g: {"damping": d.__dict__, "linearisations": ref_counts[g]} for g, d in SEPARATE.items()}
    separate["keyposes"]["unreached"] = sum(int(np.isnan(v[:, 0]).sum()) for k, v in reference.items() if "key" in k)
    out = {"default": manifold_lm.DAMPING.__dict__, "separate": separate, "rows": rows}
    print(json.dumps(out | {"load": os.getloadavg()[0]}, indent=1))


if __name__ == "__main__":
    main()
