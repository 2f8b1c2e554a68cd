"""Who carries the weight on a steep board: a route's contact sets held still, vertical → overhang.

For every contact set of a route (default ``fixtures/routes/boulder_deadpoint.yaml``) turned onto
boards of each ``--tilts`` (degrees of overhang), the keypose is solved on that board and its
contact forces are found with zero velocity and acceleration (the inverse-dynamics QP), for:

- ``--cones``: ``hold`` (the route's contact model, ``pipeline.route.route_contact_model``: on a
  planar wall without hold normals, the thesis' standing cone turned with the board) and
  ``board`` (every foothold given the board's normal as its own: a cone about the board normal);
- ``--weightings``: the QP's torque weightings (``dynamics.torque_weighting``);
- ``--margins``: the keyposes' CoM rule (``keyposes.com_out_of_hands_m``, m; ``none``: off, the
  thesis' target), and ``--w-com``, the IK's CoM weight (``keyposes.w_com``).

Per set it prints the QP status (0 ok, 1 infeasible, 2 a free limb needed force), the hands' share
of the body weight (their vertical force / m g), the hands' pull into the board (−n·f, N: the
internal force the QP adds), and how far the CoM is horizontally out from the hands (m, + = out).

With ``--run DIR`` (a ``climbtime run`` folder, e.g. the MoonBoard clip's) it instead compares the
keyposes' CoM with the climber's seen in the video (the dynamics stage's fitted poses, the frames of
each contact set): how far each is out of the board and horizontally out from the hands, and how
far the pelvis is out of the board.

Usage: ``python scripts/measure_steep_board.py [--route R] [--tilts 0 40] [--out FILE.json]``
or ``python scripts/measure_steep_board.py --run DIR``
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from pipeline.body import body_data, build_body_model, com, contact_points
from pipeline.dynamics import DynamicsConfig, inverse_dynamics, torque_weights
from pipeline.keyposes import KeyposesConfig, solve_keyposes
from pipeline.route import LIMBS, Route, load_route, route_contact_model, route_turned_onto
from pipeline.wall import wall_normal

ROOT = Path(__file__).resolve().parents[1]


def with_board_cones(route: Route) -> Route:
    """``route`` with every hold a foot stands on given the wall's normal as its own."""
    feet = {cs.RF for cs in route.contact_sets} | {cs.LF for cs in route.contact_sets}
    holds = tuple(h.model_copy(update={"normal": route.wall_normal}) if h.id in feet else h for h in route.holds)
    return route.model_copy(update={"holds": holds})


def static_sets(route: Route, tilt_deg: float, cones: str, weighting: str, keyposes: KeyposesConfig) -> list[dict]:
    """One row per contact set of ``route`` turned onto a board of ``tilt_deg``, keyposes by ``keyposes``."""
    turned = route_turned_onto(route, wall_normal(tilt_deg))
    turned = with_board_cones(turned) if cones == "board" else turned
    body = build_body_model(turned.climber)
    data = body_data(body)
    kp = solve_keyposes(turned, body, keyposes)
    config = DynamicsConfig(torque_weighting=weighting)
    model = route_contact_model(turned, config)
    index = {h.id: i for i, h in enumerate(turned.holds)}
    n, weight, zero = np.asarray(turned.wall_normal), body.mass * 9.81, np.zeros((1, body.nv))
    rows = []
    for k, cs in enumerate(turned.contact_sets):
        holds = cs.holds()
        alpha = np.array([[h is not None for h in holds]], float)
        near = np.array([[index[h] if h is not None else 0 for h in holds]])
        q = kp.q[k : k + 1]
        r = inverse_dynamics(body, data, q, zero, zero, model.spec(alpha, near), torque_weights(body, weighting),
                             unsupported_tol_n=config.unsupported_tol_bw * weight)  # fmt: skip
        hands = [i for i in (2, 3) if holds[i] is not None]
        c, points = com(body, data, q)[0], contact_points(body, data, q)[0]
        ok = r.status[0] == 0
        rows.append({
            "set": k + 1,
            "limbs": "".join(limb for limb, h in zip(LIMBS, holds, strict=True) if h is not None),
            "status": int(r.status[0]),
            "hands_share": round(float(r.f[0, hands, 1].sum() / weight), 3) if ok and hands else None,
            "hands_pull_in_n": round(float(-(r.f[0, hands] @ n).sum()), 1) if ok and hands else None,
            "com_out_of_hands_m": round(float(c[2] - points[hands, 2].mean()), 3) if hands else None,
            "com_out_of_board_m": round(float(c @ n - n @ np.asarray(turned.wall_point)), 3),
        })  # fmt: skip
    return rows


def _out_of_hands(body, data, q: np.ndarray, hands_on: np.ndarray) -> np.ndarray:
    """(N,) how far the CoM is horizontally out from the mean of the hands ``hands_on`` (N, 2), m."""
    hands = contact_points(body, data, q)[:, 2:, 2]
    mean = np.where(hands_on.any(1), (hands * hands_on).sum(1) / np.maximum(hands_on.sum(1), 1), np.nan)
    return com(body, data, q)[:, 2] - mean


def seen_and_solved(run: Path) -> dict:
    """Per contact set of a run folder: the keypose's CoM and the observed one (median over the set's frames)."""
    from pipeline.cache import Artefact
    from pipeline.keyposes import load_keyposes

    route, kp = load_keyposes(Artefact("keyposes", "", run / "keyposes"))
    body = build_body_model(route.climber)
    data = body_data(body)
    n, offset = np.asarray(route.wall_normal), float(np.dot(route.wall_normal, route.wall_point))
    with np.load(run / "dynamics" / "dynamics.npz") as z:
        t, q = z["t"], z["q"]
    solved_on = ~np.isnan(kp.targets[:, 2:, 0])
    solved = _out_of_hands(body, data, kp.q, solved_on)
    c_seen, c_solved = com(body, data, q), com(body, data, kp.q)
    rows = []
    for k, cs in enumerate(route.contact_sets):
        frames = (t >= cs.t_start) & (t <= cs.t_end)
        if not frames.any():
            continue
        seen = _out_of_hands(body, data, q[frames], np.repeat(solved_on[k : k + 1], frames.sum(), 0))
        rows.append({
            "set": k + 1,
            "seen_out_of_board_m": round(float(np.median(c_seen[frames] @ n) - offset), 3),
            "keypose_out_of_board_m": round(float(c_solved[k] @ n - offset), 3),
            "seen_out_of_hands_m": None if np.isnan(seen).all() else round(float(np.nanmedian(seen)), 3),
            "keypose_out_of_hands_m": None if np.isnan(solved[k]) else round(float(solved[k]), 3),
            "keypose_to_seen_com_m": round(float(np.linalg.norm(c_solved[k] - np.median(c_seen[frames], 0))), 3),
            "seen_pelvis_out_of_board_m": round(float(np.median(q[frames, :3] @ n) - offset), 3),
            "keypose_pelvis_out_of_board_m": round(float(kp.q[k, :3] @ n - offset), 3),
        })  # fmt: skip
    return {"run": str(run), "sets": rows}


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--route", type=Path, default=ROOT / "fixtures" / "routes" / "boulder_deadpoint.yaml")
    ap.add_argument("--tilts", type=float, nargs="+", default=[0.0, 40.0])
    ap.add_argument("--cones", nargs="+", default=["hold", "board"], choices=["hold", "board"])
    ap.add_argument("--weightings", nargs="+", default=["limb", "uniform", "linear"])
    ap.add_argument("--margins", nargs="+", default=["none", "0"])
    ap.add_argument("--w-com", type=float, default=KeyposesConfig().w_com)
    ap.add_argument("--run", type=Path, help="compare a run folder's keyposes with the video's poses instead")
    ap.add_argument("--out", type=Path)
    args = ap.parse_args(argv)
    if args.run:
        summary = seen_and_solved(args.run)
        print(json.dumps(summary, indent=1))
        if args.out:
            args.out.write_text(json.dumps(summary, indent=1) + "\n")
        return summary
    route = load_route(args.route)
    result = []
    for margin in args.margins:
        rule = None if margin == "none" else float(margin)
        keyposes = KeyposesConfig(com_out_of_hands_m=rule, w_com=args.w_com, strict=False)
        for cones in args.cones:
            for weighting in args.weightings:
                for tilt in args.tilts:
                    rows = static_sets(route, tilt, cones, weighting, keyposes)
                    run = {"com_out_of_hands_m": rule, "w_com": args.w_com, "cones": cones, "weighting": weighting}
                    result.append({**run, "tilt_deg": tilt, "sets": rows})
                    cells = " ".join(
                        f"{r['set']}:{r['status']}/{'-' if r['hands_share'] is None else r['hands_share']:>5}"
                        for r in rows
                    )
                    print(f"margin={margin:>4s} {cones:5s} {weighting:8s} {tilt:4.0f}°  {cells}")
    if args.out:
        args.out.write_text(json.dumps(result, indent=1) + "\n")
    return {"runs": result}


if __name__ == "__main__":
    main()
