"""Write the route fixtures of ``fixtures/routes/`` (deterministic; the YAML files are committed).

``vertical_44.yaml``: a 10.5 m vertical route of 34 holds and 45 contact sets modelled on the
thesis's Espace Vertical route. Sets 1-11 and 35-45 are fig. 2.21b verbatim; sets 12-34 are ours,
with the features of table 4.6: hand matches at B7 (set 14) and C4 (set 18), a foot match at B3
(set 10), double moves B4-B5 (11-12) and D4-D5 (25-26), foot cross-overs. Hold positions come from
a least-squares fit: every use of a hold asks it to sit at the climber's current base height plus a
limb offset (hands 1.5 m above feet), with a smooth base height from 0.35 m to 9.0 m.

``boulder_dyno.yaml`` and ``boulder_deadpoint.yaml``: two short problems with a dynamic move, like
the McGill examples of §4.4.1 (8 and 7 keyposes).

``boulder_deadpoint_overhang30.yaml``: the deadpoint boulder set on a board overhanging by 30°
(holds and wall normal turned about x with the board, ``pipeline.route.route_turned_onto``).

Usage: ``python scripts/make_route_fixtures.py [OUT_DIR]`` (default ``fixtures/routes``).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import yaml

SETS_44 = [
    # fig. 2.21b, sets 1-11 (RF, LF, RH, LH)
    (1, 2, 5, 6),
    (3, 2, 5, 6),
    (3, 2, 9, 6),
    (4, 2, 9, 6),
    (4, 5, 9, 6),
    (4, 5, 9, 10),
    (6, 5, 9, 10),
    (6, 7, 9, 10),
    (6, 7, 11, 10),
    (6, 6, 11, 10),
    (9, 6, 11, 10),
    # sets 12-34: ours
    (9, 8, 12, 10),
    (9, 8, 12, 13),
    (9, 8, 13, 13),
    (11, 8, 13, 13),
    (11, 8, 14, 13),
    (11, 12, 14, 13),
    (11, 12, 14, 14),
    (11, 12, 15, 14),
    (13, 12, 15, 14),
    (13, 12, 15, 16),
    (13, 12, 18, 16),
    (15, 12, 18, 16),
    (15, 14, 18, 16),
    (15, 14, 18, 17),
    (16, 14, 20, 17),
    (16, 14, 20, 19),
    (16, 18, 20, 19),
    (16, 18, 22, 19),
    (20, 18, 22, 19),
    (20, 18, 22, 21),
    (20, 18, 27, 21),
    (24, 18, 27, 21),
    (24, 23, 27, 21),
    # fig. 2.21b, sets 35-45
    (24, 23, 27, 26),
    (24, 23, 27, 31),
    (25, 23, 27, 31),
    (25, 26, 27, 31),
    (25, 26, 32, 31),
    (25, 27, 32, 31),
    (28, 27, 32, 31),
    (28, 27, 32, 33),
    (29, 27, 32, 33),
    (29, 30, 32, 33),
    (29, 30, 34, 33),
]
Y_OFF = np.array([0.0, 0.0, 1.5, 1.5])  # limb height above the climber's base (feet level), m
X_OFF = np.array([0.18, -0.18, 0.28, -0.28])  # limb offset from the climber's centre line, m


def _sets_to_names(n: int) -> list[str]:
    return [f"{'ABCDEFG'[k // 7]}{k % 7 + 1}" for k in range(n)]


def _fit_holds(sets: list[tuple[int, ...]]) -> tuple[np.ndarray, np.ndarray]:
    """Least-squares hold heights and lateral positions, shape (34,) each, m."""
    n_h, n_k = 34, len(sets)
    rows, rhs = [], []
    for k, cs in enumerate(sets):
        for limb, h in enumerate(cs):
            r = np.zeros(n_h + n_k)
            r[h - 1], r[n_h + k] = 1.0, -1.0
            rows.append(r)
            rhs.append(Y_OFF[limb])
    for k in range(n_k - 1):  # smooth progression of the base height
        r = np.zeros(n_h + n_k)
        r[n_h + k + 1], r[n_h + k] = 0.7, -0.7
        rows.append(r)
        rhs.append(0.7 * (9.0 - 0.35) / (n_k - 1))
    for idx, val in ((n_h, 0.35), (n_h + n_k - 1, 9.0)):  # anchors: start and top
        r = np.zeros(n_h + n_k)
        r[idx] = 10.0
        rows.append(r)
        rhs.append(10.0 * val)
    sol = np.linalg.lstsq(np.array(rows), np.array(rhs), rcond=None)[0]
    centre = 0.25 * np.sin(2 * np.pi * np.arange(n_k) / 15.0)
    x = np.zeros(n_h)
    for h in range(1, n_h + 1):
        uses = [(k, limb) for k, cs in enumerate(sets) for limb, hh in enumerate(cs) if hh == h]
        x[h - 1] = np.mean([centre[k] + X_OFF[limb] for k, limb in uses])
    return sol[:n_h], x


def route_44() -> dict:
    """The 45-set route as a YAML-ready mapping."""
    y, x = _fit_holds(SETS_44)
    hand_holds = {h for cs in SETS_44 for h in cs[2:]}
    holds = [
        {
            "id": h,
            "position": [round(float(x[h - 1]), 3), round(float(y[h - 1]), 3), 0.04],
            "type": ("jug" if h % 3 else "crimp") if h in hand_holds else "foothold",
        }
        for h in range(1, 35)
    ]
    names = _sets_to_names(len(SETS_44))
    limbs = ("RF", "LF", "RH", "LH")
    sets = [{"name": n, **dict(zip(limbs, cs, strict=True))} for n, cs in zip(names, SETS_44, strict=True)]
    return {"name": "vertical_44 (Espace Vertical-like, 10.5 m)", "holds": holds, "contact_sets": sets}


def _boulder(name: str, holds: dict[str, tuple], sets: list[tuple], coms: dict[int, tuple],
             hooks: dict[int, list[str]] | None = None) -> dict:  # fmt: skip
    hold_list = [{"id": k, "position": list(v[:3]), "type": v[3]} for k, v in holds.items()]
    set_list = []
    for k, cs in enumerate(sets):
        entry = dict(zip(("RF", "LF", "RH", "LH"), cs, strict=True))
        if k in coms:
            entry["com"] = list(coms[k])
        if hooks and k in hooks:
            entry["hooks"] = hooks[k]
        set_list.append(entry)
    return {"name": name, "holds": hold_list, "contact_sets": set_list}


def boulder_dyno() -> dict:
    """Crouch, push off the feet, fly, catch the top jug with both hands, feet back on (8 keys)."""
    holds = {
        "f1": (0.22, 0.35, 0.04, "foothold"),
        "f2": (-0.20, 0.45, 0.04, "foothold"),
        "f3": (0.25, 0.75, 0.04, "foothold"),
        "h1": (0.30, 1.70, 0.04, "jug"),
        "h2": (-0.25, 1.65, 0.04, "crimp"),
        "top": (0.05, 2.75, 0.05, "jug"),
        "f4": (0.20, 1.35, 0.04, "foothold"),
        "f5": (-0.18, 1.45, 0.04, "foothold"),
    }
    sets = [
        ("f1", "f2", "h1", "h2"),
        ("f3", "f2", "h1", "h2"),
        ("f3", "f2", None, "h2"),
        ("f3", "f2", None, None),
        (None, None, None, None),
        (None, None, "top", "top"),
        ("f4", None, "top", "top"),
        ("f4", "f5", "top", "top"),
    ]
    coms = {3: (0.05, 1.35, 0.30), 4: (0.05, 1.95, 0.30)}
    return _boulder("boulder_dyno (McGill-like example 1)", holds, sets, coms)


def boulder_deadpoint() -> dict:
    """Left foot up, right hand lunges (deadpoint) to a far hold, right foot cuts and comes back (7 keys)."""
    holds = {
        "f1": (0.20, 0.55, 0.04, "foothold"),
        "f2": (-0.22, 0.45, 0.04, "foothold"),
        "f3": (-0.15, 0.80, 0.04, "foothold"),
        "h1": (0.25, 1.75, 0.04, "jug"),
        "h2": (-0.30, 1.80, 0.04, "jug"),
        "h3": (0.55, 2.15, 0.05, "jug"),
        "f4": (0.45, 0.95, 0.04, "foothold"),
        "h4": (0.20, 2.35, 0.04, "crimp"),
    }
    sets = [
        ("f1", "f2", "h1", "h2"),
        ("f1", "f3", "h1", "h2"),
        ("f1", "f3", None, "h2"),
        ("f1", "f3", "h3", "h2"),
        (None, "f3", "h3", "h2"),
        ("f4", "f3", "h3", "h2"),
        ("f4", "f3", "h3", "h4"),
    ]
    return _boulder("boulder_deadpoint (McGill-like example 2)", holds, sets, {})


def boulder_heel_hook() -> dict:
    """Right heel hooked on a jug at hip height carries the body while the right hand moves up and
    the left foot steps (8 keys; ``hooks: [RF]`` on the sets where it hooks)."""
    holds = {
        "f1": (0.20, 0.55, 0.04, "foothold"),
        "f2": (-0.22, 0.45, 0.04, "foothold"),
        "f3": (-0.15, 0.80, 0.04, "foothold"),
        "h1": (0.25, 1.75, 0.04, "jug"),
        "h2": (-0.30, 1.80, 0.04, "jug"),
        "hk": (0.55, 1.20, 0.06, "jug"),
        "h3": (0.45, 2.15, 0.05, "jug"),
        "h4": (0.05, 2.30, 0.04, "crimp"),
    }
    sets = [
        ("f1", "f2", "h1", "h2"),
        (None, "f2", "h1", "h2"),
        ("hk", "f2", "h1", "h2"),
        ("hk", "f2", None, "h2"),
        ("hk", "f2", "h3", "h2"),
        ("hk", "f3", "h3", "h2"),
        ("hk", "f3", "h3", "h4"),
    ]
    hooks = {k: ["RF"] for k in range(2, 7)}
    return _boulder("boulder_heel_hook (right heel hook at hip height)", holds, sets, {}, hooks)


def boulder_dihedral(turn_deg: float = 60.0) -> dict:
    """A stemming problem in an open book: the wall plane on the left, a second face hinged on the
    vertical corner at x = 0.5 m and turned ``turn_deg`` towards the climber (an interior angle of
    180° - ``turn_deg``); the right limbs climb the right face (7 keys)."""
    a = np.deg2rad(turn_deg)
    corner, along, normal = (
        np.array([0.5, 0.0, 0.0]),
        np.array([np.cos(a), 0.0, np.sin(a)]),
        np.array([-np.sin(a), 0.0, np.cos(a)]),
    )

    def right(u: float, y: float, kind: str) -> tuple:  # u along the right face from the corner, m
        p = corner + u * along + np.array([0.0, y, 0.0]) + 0.04 * normal
        return (*(round(float(c), 4) for c in p), kind)

    holds = {
        "f2": (-0.20, 0.45, 0.04, "foothold"),
        "f3": (-0.15, 0.80, 0.04, "foothold"),
        "h2": (-0.25, 1.80, 0.04, "jug"),
        "h4": (0.10, 2.30, 0.04, "crimp"),
        "r1": right(0.25, 0.55, "foothold"),
        "r2": right(0.35, 0.95, "foothold"),
        "rh1": right(0.20, 1.75, "jug"),
        "rh2": right(0.30, 2.15, "jug"),
    }
    sets = [
        ("r1", "f2", "rh1", "h2"),
        ("r1", "f3", "rh1", "h2"),
        ("r1", "f3", None, "h2"),
        ("r1", "f3", "rh2", "h2"),
        (None, "f3", "rh2", "h2"),
        ("r2", "f3", "rh2", "h2"),
        ("r2", "f3", "rh2", "h4"),
    ]
    data = _boulder(f"boulder_dihedral (stemming an open book, {180 - turn_deg:.0f} deg)", holds, sets, {})
    face = {"name": "right face", "normal": [round(float(c), 6) for c in normal], "point": corner.tolist()}
    return {"name": data["name"], "faces": [face], "holds": data["holds"], "contact_sets": data["contact_sets"]}


def on_overhang(data: dict, tilt_deg: float) -> dict:
    """``data`` (a vertical route) with its holds and wall normal turned onto a ``tilt_deg`` overhang."""
    from pipeline.route import wall_rotation
    from pipeline.wall import wall_normal

    R = wall_rotation(wall_normal(tilt_deg))
    holds = [{**h, "position": [round(float(c), 4) for c in R @ np.asarray(h["position"], float)]}
             for h in data["holds"]]  # fmt: skip
    name = data["name"].split(" (")[0]
    return {"name": f"{name} on a {tilt_deg:.0f} deg overhang", "wall_normal": [round(float(c), 6) for c in R[:, 2]],
            "holds": holds, "contact_sets": data["contact_sets"]}  # fmt: skip


def main(out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    for fname, data in (
        ("vertical_44.yaml", route_44()),
        ("boulder_dyno.yaml", boulder_dyno()),
        ("boulder_deadpoint.yaml", boulder_deadpoint()),
        ("boulder_deadpoint_overhang30.yaml", on_overhang(boulder_deadpoint(), 30.0)),
        ("boulder_heel_hook.yaml", boulder_heel_hook()),
        ("boulder_dihedral.yaml", boulder_dihedral()),
    ):
        header = "# Generated by scripts/make_route_fixtures.py; see fixtures/routes/README.md.\n"
        text = yaml.safe_dump(data, sort_keys=False, default_flow_style=None, width=110)
        (out / fname).write_text(header + text)
        print(f"wrote {out / fname}")


if __name__ == "__main__":
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("out", nargs="?", type=Path, default=Path("fixtures/routes"))
    main(p.parse_args().out)
