"""Where the physics re-fit's inverse-dynamics rows (``physics_torques``, ``physics_root_rows``) act, and what
they change there. Prints JSON.

    .venv/bin/python scripts/bench_body_fit_torques.py [--work DIR] [--clips gym_bouldering ...]
        [--bodyfit '{"physics": true, "physics_torques": true}'] [--contacts labels]

Per clip: the body fit runs as in ``bench_body_fit.py`` (its upstream, its ``--contacts labels`` oracle),
with ``fit_body`` wrapped to record the evidence the re-fit passes it (a measurement, the stage is not
changed), then the dynamics stage on its motion. Reported:

- ``frames``: the climb proper's regular frames; ``unsupported`` those the dynamics calls unsupported,
  split by what the re-fit gave their nearest video frame: ``rows`` the inverse-dynamics rows (forces
  given), ``com_target_only`` only the centre-of-mass target (the centroidal fit does not carry it),
  ``untouched`` nothing (carried as fitted); ``frames_with_rows`` all frames given the rows;
- on the video frames given the rows, the first fit's poses (``kinematic``) against the re-fit's
  (``refit``): the dynamics' QP solved frame by frame (its configured weighting, cones and unsupported
  tolerance) with the limbs the centroidal fit loads as available, v and a the window's differences:
  ``free_force_n_median`` its force at the other limbs, ``over_tolerance`` frames beyond the dynamics'
  tolerance, ``tau_ratio_median`` / ``_p95`` its largest |tau| over the table 3.1 bound.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

import numpy as np
import pinocchio as pin

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "scripts"))

import bench_body_fit as bench  # noqa: E402
from bench_body_fit_labels import has_labels, labelled_contacts  # noqa: E402

import pipeline.bodyfit._refine as refine  # noqa: E402
from pipeline.body import build_body_model  # noqa: E402
from pipeline.bodyfit import BodyFitConfig  # noqa: E402
from pipeline.bodyfit import run_stage as run_bodyfit  # noqa: E402
from pipeline.dynamics import (  # noqa: E402
    DynamicsConfig,
    configured_contacts,
    dynamics_terms,
    solve_configured,
    torque_bounds,
)
from pipeline.dynamics._stage import run_files  # noqa: E402
from pipeline.wall import load_wall  # noqa: E402


def qp_on_frames(body, t: np.ndarray, q: np.ndarray, frames: list[int], loaded: np.ndarray,
                 dynamics: DynamicsConfig) -> dict:  # fmt: skip
    """The dynamics' QP on the video ``frames`` of the motion ``q`` (t, as the window differences it), the
    limbs ``loaded`` (F, 4) bool available, the others free."""
    free, ratio = [], []
    bounds = torque_bounds(body, dynamics.torque_limits)
    data = body.model.createData()
    for k, on in zip(frames, loaded, strict=True):
        dt0, dt1 = t[k] - t[k - 1], t[k + 1] - t[k]
        v = pin.difference(body.model, q[k - 1], q[k]) / dt0
        a = (pin.difference(body.model, q[k], q[k + 1]) / dt1 - v) / (0.5 * (dt0 + dt1))
        terms = dynamics_terms(body, data, q[k][None], v[None], a[None])
        result = solve_configured(body, terms, configured_contacts(on[None].astype(float), dynamics), dynamics)
        free.append(float(result.unsupported_force[0]))
        ratio.append(float(np.max(np.abs(result.tau[0]) / bounds)))
    tol = dynamics.unsupported_tol_bw * body.mass * 9.81
    return {"free_force_n_median": round(float(np.median(free)), 1),
            "over_tolerance": int((np.array(free) > tol).sum()), "tau_ratio_median": round(float(np.median(ratio)), 2),
            "tau_ratio_p95": round(float(np.percentile(ratio, 95)), 2)}  # fmt: skip


def measure(name: str, work: Path, settings: BodyFitConfig, dynamics: DynamicsConfig, contacts: str) -> dict:
    config, clip, _ = bench.clip_config(name)
    config = config.model_copy(update={"bodyfit": settings, "dynamics": dynamics})
    arts = bench.upstream(clip, config, work / name)
    recorded = {}
    fit_body = refine.fit_body

    def recording(fm, t, evidence, q_start, q_init=None, only=None, **kw):
        fit = fit_body(fm, t, evidence, q_start, q_init=q_init, only=only, **kw)
        recorded.update(t=t, evidence=evidence, q_first=q_init, q_refit=fit.q)
        return fit

    refine.fit_body = recording
    try:
        with tempfile.TemporaryDirectory() as tmp:
            out = Path(tmp)
            if contacts == "labels" and has_labels(name):
                arts = arts | {"contacts": labelled_contacts(name, arts, out / "contacts_labels", config.contacts)}
            run_bodyfit(config.bodyfit, config.dynamics, inputs=arts, out=out / "bodyfit")
            run_files(config.dynamics, config.climber, out / "bodyfit" / "trajectory.npz",
                      arts["contacts"].file("intervals.csv"), out / "dynamics",
                      wall_normal=load_wall(arts["wall"]).normal)  # fmt: skip
            z = np.load(out / "dynamics" / "dynamics.npz")
            status, t_reg = z["status"], z["t"]
    finally:
        refine.fit_body = fit_body
    if not recorded:
        return {"skipped": "no physics re-fit (bodyfit physics false)"}
    t, evidence = recorded["t"], recorded["evidence"]
    rows = np.array([e.contact_forces is not None for e in evidence])
    target = np.array([e.com_target is not None for e in evidence])
    nearest = np.abs(t[None, :] - t_reg[:, None]).argmin(1)
    off = status == 2
    frames = [k for k in np.flatnonzero(rows) if 0 < k < len(t) - 1]
    loaded = np.array([np.abs(evidence[k].contact_forces).sum(1) > 0 for k in frames]).reshape(-1, 4)
    body = build_body_model(config.climber)
    result = {
        "contacts": "labels" if contacts == "labels" and has_labels(name) else "stage",
        "frames": len(status), "unsupported": int(off.sum()), "frames_with_rows": int(rows[nearest].sum()),
        "unsupported_rows": int((off & rows[nearest]).sum()),
        "unsupported_com_target_only": int((off & target[nearest] & ~rows[nearest]).sum()),
        "unsupported_untouched": int((off & ~target[nearest]).sum()),
    }  # fmt: skip
    if frames:
        for label in ("first", "refit"):
            result[label] = qp_on_frames(body, t, recorded[f"q_{label}"], frames, loaded, dynamics)
    return result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--work", type=Path, default=Path(tempfile.gettempdir()) / "climbtime_bench_body_fit")
    parser.add_argument("--clips", nargs="*", default=["gym_bouldering", "cypher", "moonboard_bluebird"])
    parser.add_argument("--bodyfit", type=json.loads, default={"physics": True, "physics_torques": True},
                        help="BodyFitConfig fields, JSON (the re-fit with its rows on, by default)")  # fmt: skip
    parser.add_argument("--contacts", choices=("stage", "labels"), default="stage")
    args = parser.parse_args()
    settings, dynamics = BodyFitConfig(**args.bodyfit), DynamicsConfig()
    results = {name: measure(name, args.work, settings, dynamics, args.contacts) for name in args.clips}
    print(json.dumps({"clips": results, "config": args.bodyfit}, indent=1))


if __name__ == "__main__":
    main()
