"""The report's section "Your beta and the cheapest found" from a beta.json: the moves where the two
betas differ are marked, in the table and on the hold map."""

from __future__ import annotations

import re

import numpy as np
import pytest

from pipeline.report._beta import BetaView, beta_html, move_changes, plot_beta_map


def _seq(holds, hooks=None, cost=1.0e5, T=1.0, flights=None):
    n = len(holds) - 1
    return {
        "sets": [str(h) for h in holds],
        "holds": holds,
        "hooks": hooks or [[] for _ in holds],
        "flights": flights or [None for _ in holds],
        "sum_of_move_costs": cost * n,
        "moves_to_top": n,
        "sum_of_move_costs_to_top": cost * n,
        "optimal_cost": cost,
        "optimal_T_s": T,
        "whole_route_cost": cost,
        "whole_route_T_s": T,
    }


@pytest.fixture()
def view() -> BetaView:
    start = ["f1", "f2", "h1", "h2"]
    # the same first move (RH h1 -> h3), then yours moves the left foot and the left hand, the found one
    # goes straight to h4 with the left hand
    given = [start, ["f1", "f2", "h3", "h2"], ["f1", "f3", "h3", "h2"], ["f1", "f3", "h3", "h4"]]
    found = [start, ["f1", "f2", "h3", "h2"], ["f1", "f2", "h3", "h4"]]
    empty = dict.fromkeys(("found_move", "found_cost", "found_T_s"))
    found_row = {"found_move": "x", "found_cost": 1e5, "found_T_s": 0.5}
    rows = [
        {"move": k + 1, "given_move": "y", "given_cost": 2e5, "given_T_s": 0.6} | (found_row if k < 2 else empty)
        for k in range(3)
    ]
    summary = {
        "top": ["h3", "h4"],
        "search": {"moves_priced": 12, "cpu_s": 3.0},
        "candidates": [{}, {}],
        "found": _seq(found, cost=1.5e5),
        "given": _seq(given, cost=4.0e5),
        "part_at_move": 2,
        "moves": rows,
    }
    return BetaView(summary, "name: x\n")


def test_moves_and_where_they_differ(view):
    assert move_changes(view.summary["given"]["holds"], view.summary["given"]["hooks"])[1] == (
        ("LF", "f2", "f3", False),
    )
    assert view.differs() == [False, True, True]  # the first move is the same; the third is only yours


def test_the_table_lists_both_betas_and_highlights_the_moves_that_differ(view):
    page = beta_html(view, {"h4": "crimp top"})
    rows = re.findall(r"<tr class='(\w*)'>(.*?)</tr>", page)
    assert [cls for cls, _ in rows] == ["", "flag", "flag"]
    assert "RH #h1 → #h3" in rows[0][1] and rows[0][1].count("RH #h1 → #h3") == 2  # both betas, same move
    assert "LF #f2 → #f3" in rows[1][1] and "LH #h2 → crimp top" in rows[1][1] and "they part here" in rows[1][1]
    assert "LH #h2 → crimp top" in rows[2][1] and "differs" in rows[2][1]
    assert "id='plot-beta'" in page and "4e+05" in page and "1.5e+05" in page  # both totals


def test_the_hold_map_draws_the_moves_that_differ_strong(view):
    holds = {h: np.array([x, y, 0.04]) for h, x, y in
             (("f1", 0.2, 0.5), ("f2", -0.2, 0.5), ("f3", -0.1, 0.8), ("h1", 0.2, 1.7), ("h2", -0.3, 1.8),
              ("h3", 0.5, 2.1), ("h4", 0.2, 2.3))}  # fmt: skip
    fig = plot_beta_map(holds, view)
    arrows = fig.layout.annotations[2:]  # the first two are the panel titles
    strong = [a for a in arrows if a.arrowwidth == 3]
    assert len(arrows) == 3 + 2  # yours: three one-limb moves; the found: two
    assert len(strong) == 2 + 1  # yours: moves 2 and 3; the found: move 2
    assert {a.xref for a in arrows} == {"x", "x2"}


def test_your_moves_after_the_top_are_listed_but_not_marked(view):
    found = view.summary["found"]
    given = _seq([*found["holds"], ["f1", None, "h3", "h4"]])  # the same to the top, then the left foot off
    given["moves_to_top"] = 2
    rows = [dict(r) for r in view.summary["moves"]]
    summary = view.summary | {"given": given, "part_at_move": 3, "moves": rows}
    same = BetaView(summary, "")
    assert same.differs() == [False, False, False]
    page = beta_html(same, {})
    assert re.findall(r"<tr class='(\w*)'>", page) == ["", "", ""]
    assert "yours, after the top (not compared)" in page and "they part here" not in page


# boulder_dyno as ``climbtime beta fixtures/routes/boulder_dyno.yaml`` finds it: one dyno from the start
# (crouch on f1 and f2, a flight, the catch matched on the top with the feet on f4 and f5)
DYNO_HOLDS = {h: np.array([x, y, 0.04]) for h, x, y in
              (("f1", 0.22, 0.35), ("f2", -0.2, 0.45), ("f3", 0.25, 0.75), ("h1", 0.3, 1.7), ("h2", -0.25, 1.65),
               ("top", 0.05, 2.75), ("f4", 0.2, 1.35), ("f5", -0.18, 1.45))}  # fmt: skip
DYNO_YAML = """name: boulder_dyno (cheapest beta found)
contact_sets:
- {RF: f1, LF: f2, RH: h1, LH: h2}
- {RF: f1, LF: f2, RH: null, LH: null}
- {RF: null, LF: null, RH: null, LH: null, com: [0.02, 1.60, 0.52]}
- {RF: f4, LF: f5, RH: top, LH: top}
"""


@pytest.fixture()
def dyno_view() -> BetaView:
    start, catch = ["f1", "f2", "h1", "h2"], ["f4", "f5", "top", "top"]
    given = [start, ["f3", "f2", "h1", "h2"], ["f3", "f2", None, "h2"], ["f3", "f2", None, None],
             [None, None, None, None], [None, None, "top", "top"]]  # fmt: skip
    rows = [{"move": 1, "found_move": "dyno: RF f1->f4, LF f2->f5, RH h1->top, LH h2->top", "found_cost": 3.01e5,
             "found_T_s": 1.02, "given_move": "RF f1->f3", "given_cost": 9.05e4, "given_T_s": 0.28}]  # fmt: skip
    rows += [
        {"move": k + 1, "found_move": None, "found_cost": None, "found_T_s": None, "given_move": "x"}
        | {"given_cost": 1e5, "given_T_s": 0.2}
        for k in range(1, 5)
    ]
    summary = {
        "top": ["top", "top"],
        "search": {"moves_priced": 33, "cpu_s": 13.4},
        "candidates": [{}, {}],
        "found": _seq([start, catch], cost=3.03e5, flights=[None, [0.02, 1.60, 0.52]]),
        "given": _seq(given, cost=4.54e5),
        "part_at_move": 1,
        "moves": rows,
    }
    return BetaView(summary, DYNO_YAML)


def test_a_dyno_is_named_in_the_table_with_its_catch(dyno_view):
    assert dyno_view.dynos("found") == [True] and dyno_view.dynos("given") == [False] * 5
    page = beta_html(dyno_view, {"top": "the jug"})
    cells = re.findall(r"<td[^>]*>(.*?)</td>", re.findall(r"<tr class='\w*'>(.*?)</tr>", page)[0])
    assert cells[4] == "dyno: catch RH the jug, LH the jug (from #h1, #h2); feet RF #f1 → #f4, LF #f2 → #f5"
    assert cells[1] == "RF #f1 → #f3"  # your move: a one-limb move, named as before


def test_the_hold_map_draws_a_dyno_as_one_flight_from_the_launch_to_the_catch(dyno_view):
    fig = plot_beta_map(DYNO_HOLDS, dyno_view)
    arrows = [a for a in fig.layout.annotations[2:] if a.xref == "x2"]
    assert len(arrows) == 4  # the four limbs of the dyno, each to its hold of the catch
    flight = [t for t in fig.data if t.legendgroup == "dyno" and t.mode == "lines"]
    assert len(flight) == 1 and flight[0].line.dash == "dash" and flight[0].xaxis == "x2"
    launch = np.mean([DYNO_HOLDS[h][:2] for h in ("f1", "f2", "h1", "h2")], axis=0)
    catch = np.mean([DYNO_HOLDS[h][:2] for h in ("f4", "f5", "top", "top")], axis=0)
    arc = np.column_stack([flight[0].x, flight[0].y])
    np.testing.assert_allclose(arc[0], launch)
    np.testing.assert_allclose(arc[-1], catch)
    np.testing.assert_allclose(arc[len(arc) // 2], [0.02, 1.60])  # through the flight's CoM hint (beta.json)
    marks = [t for t in fig.data if t.xaxis == "x2" and t.mode == "markers+text" and t.legendgroup != "holds"]
    assert [t.text for t in marks] == [("1 dyno",)]  # one mark for the move, no number per limb
    assert "dyno" in fig.layout.title.text


def test_a_dyno_without_its_flight_is_still_drawn_as_one(dyno_view):
    found = dyno_view.summary["found"] | {"flights": [None, None]}
    bare = BetaView(dyno_view.summary | {"found": found}, DYNO_YAML)  # beta.json gives no flight point
    assert bare.flights("found") == {}
    fig = plot_beta_map(DYNO_HOLDS, bare)
    flight = [t for t in fig.data if t.legendgroup == "dyno" and t.mode == "lines"]
    assert len(flight) == 1
    mid = np.array([flight[0].x[10], flight[0].y[10]])
    assert np.linalg.norm(mid - [0.02, 1.60]) > 0.05  # bowed out to the side, not through a point it lacks
