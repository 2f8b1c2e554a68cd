"""The climb proper of video contact sets (pipeline/keyposes/_climb.py) on small synthetic tables."""

from __future__ import annotations

import pytest

from pipeline.errors import InputError
from pipeline.keyposes import ClimbConfig, KeyposesConfig, climb_start, leaves_wall, select_climb
from pipeline.route import Route

#: Holds of a small vertical boulder: feet f1-f3 low, hands h1-h5 higher, g1/g2 on the ground line.
HOLDS = {"f1": 0.3, "f2": 0.3, "f3": 0.7, "h1": 1.6, "h2": 1.6, "h3": 2.0, "h4": 2.4, "h5": 2.8, "g1": 0.2, "g2": 0.4}
#: A normal route: every set has both hands and both feet on holds, each move 1 limb, upward.
CLIMB = [
    ("f1", "f2", "h1", "h2"),
    ("f1", "f2", "h3", "h2"),
    ("f3", "f2", "h3", "h2"),
    ("f3", "f2", "h3", "h4"),
    ("f3", "f2", "h5", "h4"),
]
APPROACH = [("g1", None, None, None), ("g2", "g2", None, None)]  # one foot, then both feet, no hands
DROP = [("g1", "g2", None, None), ("g1", None, None, None)]  # let go of the top: 4 limbs, 2.4 m lower


def _route(sets: list[tuple], gap_s: float = 0.3) -> Route:
    holds = [{"id": h, "position": (0.1 * i, y, 0.02)} for i, (h, y) in enumerate(HOLDS.items())]
    rows = [
        {"RF": s[0], "LF": s[1], "RH": s[2], "LH": s[3], "t_start": k * (0.5 + gap_s), "t_end": k * (0.5 + gap_s) + 0.5}
        for k, s in enumerate(sets)
    ]
    return Route(holds=holds, contact_sets=rows)


def test_the_rules_are_keyposes_config_fields_with_defaults():
    cfg = KeyposesConfig()
    assert cfg.climb == ClimbConfig() and cfg.climb.select
    assert (cfg.climb.start_hands, cfg.climb.start_feet, cfg.climb.end_changed_limbs) == (1, 1, 3)
    assert cfg.climb.end_drop_m == 0.5 and cfg.climb.end_gap_s is None
    assert KeyposesConfig.model_validate({"climb": {"start_feet": 0}}).climb.start_feet == 0


def test_normal_route_keeps_every_set():
    route = _route(CLIMB)
    sel = select_climb(route, ClimbConfig())
    assert (sel.first, sel.last, sel.n_sets, sel.left_out) == (0, 4, 5, ())
    assert [cs.holds() for cs in sel.route.contact_sets] == CLIMB
    assert [h.id for h in sel.route.holds] == [h.id for h in route.holds]  # holds untouched
    assert sel.to_json()["left_out"] == []


def test_approach_is_trimmed_and_sets_keep_their_numbers():
    route = _route(APPROACH + CLIMB)
    assert climb_start(route, ClimbConfig()) == 2
    assert climb_start(route, ClimbConfig(start_hands=0, start_feet=2)) == 1
    missed = _route([*APPROACH, ("f1", "f2", None, "h2"), *CLIMB[1:]])  # the first right hand not seen
    assert climb_start(missed, ClimbConfig()) == 2 and climb_start(missed, ClimbConfig(start_hands=2)) == 3
    sel = select_climb(route, ClimbConfig())
    assert (sel.first, sel.last) == (2, 6) and sel.route.n_keys == 5
    assert [cs.name for cs in sel.route.contact_sets] == ["3", "4", "5", "6", "7"]
    assert sel.route.contact_sets[0].t_start == route.contact_sets[2].t_start  # observed times kept
    assert [k for k, _ in sel.left_out] == [0, 1] and "before the start (set 3" in sel.left_out[0][1]
    assert {"g1", "g2"}.isdisjoint(h.id for h in sel.route.holds)  # touched only on the approach


def test_drop_off_is_trimmed_with_the_reason():
    route = _route(CLIMB + DROP)
    assert leaves_wall(route, 3, ClimbConfig()) is None  # a climbing move
    why = leaves_wall(route, 4, ClimbConfig())
    assert why is not None and "changes 4 limbs" in why and "by 2.40 m" in why
    sel = select_climb(route, ClimbConfig())
    assert (sel.first, sel.last) == (0, 4) and [k for k, _ in sel.left_out] == [5, 6]
    assert sel.to_json()["left_out"][0] == {"set": 6, "reason": f"after the climber left the wall ({why})"}
    assert select_climb(route, ClimbConfig(end_drop_m=3.0)).last == 6  # a smaller drop is no leave


def test_many_limbs_at_once_without_a_drop_is_a_climbing_move():
    big = [*CLIMB, ("f1", "f3", "h5", "h5")]  # 3 limbs change, nothing lower: stays in the climb
    assert select_climb(_route(big), ClimbConfig()).last == 5
    assert select_climb(_route(big, gap_s=3.0), ClimbConfig(end_gap_s=2.0)).last == 4  # the optional gap rule
    assert select_climb(_route(big, gap_s=3.0), ClimbConfig(end_gap_s=5.0)).last == 5


def test_approach_and_drop_off_together_and_select_off():
    route = _route(APPROACH + CLIMB + DROP)
    sel = select_climb(route, ClimbConfig())
    assert (sel.first, sel.last, len(sel.left_out)) == (2, 6, 4)
    off = select_climb(route, ClimbConfig(select=False))
    assert off.route is route and off.left_out == ()


def test_everything_trimmed_is_a_clear_error():
    with pytest.raises(InputError, match=r"none of the 4 sets has 1 hand and 1 foot.*keyposes.climb.select: false"):
        select_climb(_route(APPROACH + DROP), ClimbConfig())
    with pytest.raises(InputError, match=r"starts and ends at set 3 \(move 3→4 changes 4 limbs.*end_drop_m"):
        select_climb(_route([*APPROACH, CLIMB[0], *DROP]), ClimbConfig())
    with pytest.raises(InputError, match=r"starts and ends at set 2 \(the last set\)"):
        select_climb(_route([APPROACH[1], CLIMB[0]]), ClimbConfig())


def test_stage_solves_the_climb_proper_and_the_report_names_the_same_sets(tmp_path):
    """keyposes.run_stage on a contacts artefact with an approach and a drop-off: route.json holds the
    climb proper under its contacts-table numbers, climb.json says what was left out and why."""
    import json

    import numpy as np

    from pipeline.body import ClimberConfig
    from pipeline.cache import Artefact
    from pipeline.keyposes import load_climb, load_keyposes, run_stage
    from pipeline.report import observed_sets
    from pipeline.report._notes import climb_notes

    contacts = tmp_path / "contacts"
    contacts.mkdir()
    (contacts / "contacts.json").write_text(json.dumps({"approximate": False}))
    np.savez(
        contacts / "contacts.npz",
        t=np.zeros(1),
        path=np.zeros((1, 4, 3)),
        hold_per_frame=np.zeros((1, 4)),
        holds=np.zeros((len(HOLDS), 3)),
    )
    (contacts / "holds.csv").write_text(
        "id,x,y,z,observations\n"
        + "".join(f"{h},{0.1 * i - 0.4:.2f},{y},0.02,1\n" for i, (h, y) in enumerate(HOLDS.items()))
    )
    sets = APPROACH + CLIMB[:3] + DROP
    (contacts / "contact_sets.csv").write_text(
        "index,t_start,t_end,RF,LF,RH,LH\n"
        + "".join(f"{k},{k:.1f},{k + 0.5:.1f}," + ",".join(h or "" for h in s) + "\n" for k, s in enumerate(sets))
    )
    (contacts / "intervals.csv").write_text("limb,hold,t_start,t_end\n")
    out = tmp_path / "keyposes"
    out.mkdir()
    run_stage(KeyposesConfig(), ClimberConfig(), inputs={"contacts": Artefact("contacts", "c", contacts)}, out=out)
    art = Artefact("keyposes", "k", out)
    route, kp = load_keyposes(art)
    assert route.n_keys == kp.q.shape[0] == 3 and [cs.t_start for cs in route.contact_sets] == [2.0, 3.0, 4.0]
    assert observed_sets(route).names == ("3", "4", "5")  # the report's moves 3→4, 4→5: contacts rows 3-5
    climb = load_climb(art)
    assert (climb["first"], climb["last"], [x["set"] for x in climb["left_out"]]) == (3, 5, [1, 2, 6, 7])
    assert "sets 6-7 after the climber left the wall (move 5→6 changes 4 limbs" in climb_notes(climb)[0]
