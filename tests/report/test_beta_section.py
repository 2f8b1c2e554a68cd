"""The report's section "Your beta and the cheapest found" from a beta.json: the moves where the two
betas differ are marked, in the table and on the hold map."""

from __future__ import annotations

import re

import numpy as np
import pytest

from pipeline.report._beta import BetaView, beta_html, move_changes, plot_beta_map


def _seq(holds, hooks=None, cost=1.0e5, T=1.0):
    n = len(holds) - 1
    return {
        "sets": [str(h) for h in holds],
        "holds": holds,
        "hooks": hooks or [[] for _ in holds],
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
