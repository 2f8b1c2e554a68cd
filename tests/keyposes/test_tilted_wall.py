"""Keyposes, path and timing on an overhanging wall: the boulder turned onto 0-45° (issue 17)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pipeline.body import body_data, build_body_model, com, contact_points
from pipeline.keyposes import KeyposesConfig, solve_keyposes
from pipeline.route import Route, load_route, route_turned_onto, wall_rotation
from pipeline.trajectory import TrajectoryConfig, build_trajectory
from pipeline.wall import wall_normal as overhang_normal

ROOT = Path(__file__).resolve().parents[2]
ROUTE = ROOT / "fixtures" / "routes" / "boulder_deadpoint.yaml"
#: The issue's bar: every keypose's centre of mass this far in front of the wall's surface.
MIN_COM_OUT_M = 0.15


@pytest.fixture(scope="module")
def route() -> Route:
    return load_route(ROUTE)


@pytest.mark.parametrize("tilt_deg", [0.0, 15.0, 30.0, 45.0])
def test_keyposes_stay_in_front_of_an_overhang_and_reach_their_holds(route, tilt_deg):
    turned = route_turned_onto(route, overhang_normal(tilt_deg))
    body = build_body_model(turned.climber)
    kp = solve_keyposes(turned, body, KeyposesConfig())
    n = overhang_normal(tilt_deg)
    out = com(body, body_data(body), kp.q) @ n
    assert out.min() >= MIN_COM_OUT_M, out
    assert kp.success.all() and np.nanmax(kp.distance) <= KeyposesConfig().reach_tol_m
    points = contact_points(body, body_data(body), kp.q)  # the free limbs too: none inside the wall
    assert (points @ n).min() >= -1e-3


def test_the_vertical_wall_is_unchanged_by_the_wall_frame(route):
    """A vertical wall's frame is W itself: the keyposes are those of the plain solve."""
    body = build_body_model(route.climber)
    plain = solve_keyposes(route, body, KeyposesConfig())
    shifted = route.model_copy(update={"wall_point": (0.0, 0.0, 0.0), "wall_normal": (0.0, 0.0, 1.0)})
    np.testing.assert_array_equal(plain.q, solve_keyposes(shifted, body, KeyposesConfig()).q)


def test_the_keyposes_of_a_turned_route_are_the_vertical_ones_turned(route):
    """Kinematics has no gravity: on the wall's own frame an overhang is the vertical wall, but for
    the CoM target's rule about the hands (``com_out_of_hands_m``, off here; tests/dynamics/test_steep_board.py)."""
    body = build_body_model(route.climber)
    data = body_data(body)
    thesis = KeyposesConfig(com_out_of_hands_m=None)
    vertical = solve_keyposes(route, body, thesis)
    turned = solve_keyposes(route_turned_onto(route, overhang_normal(30.0)), body, thesis)
    R = wall_rotation(overhang_normal(30.0))
    np.testing.assert_allclose(contact_points(body, data, turned.q), contact_points(body, data, vertical.q) @ R.T,
                               atol=1e-9)  # fmt: skip


def test_the_path_on_an_overhang_keeps_the_body_in_front_of_the_wall(route):
    turned = route_turned_onto(route, overhang_normal(40.0))
    body = build_body_model(turned.climber)
    kp = solve_keyposes(turned, body, KeyposesConfig())
    tr = build_trajectory(turned, kp, body, TrajectoryConfig())
    n = overhang_normal(40.0)
    points = contact_points(body, body_data(body), tr.path.q)
    assert (points @ n).min() >= -1e-3
    assert (com(body, body_data(body), tr.path.q) @ n).min() >= MIN_COM_OUT_M
    on = np.isfinite(tr.distance)
    assert np.nanmax(tr.distance[on]) < 0.02


def test_the_turned_route_keeps_its_holds_on_the_board(route):
    turned = route_turned_onto(route, overhang_normal(40.0))
    n = overhang_normal(40.0)
    np.testing.assert_allclose(turned.hold_positions() @ n, route.hold_positions()[:, 2], atol=1e-12)
    np.testing.assert_allclose(turned.wall_normal, n, atol=1e-12)


def _com_out_of_hands(body, kp) -> np.ndarray:
    """Per set with a hand on a hold: how far the CoM is horizontally out from the mean hand, m."""
    data = body_data(body)
    hands = contact_points(body, data, kp.q)[:, 2:, 2]
    on = ~np.isnan(kp.targets[:, 2:, 0])
    keep = on.any(axis=1)
    mean = np.array([h[o].mean() for h, o in zip(hands[keep], on[keep], strict=True)])
    return com(body, data, kp.q[keep])[:, 2] - mean


def test_on_a_steep_board_the_com_hangs_no_nearer_the_board_than_the_hands(route):
    """The CoM rule (``com_out_of_hands_m``, 0 by default): measured at 40°, the CoM is 0.07 m
    behind the hands at worst (the IK's CoM weight, ``w_com`` 1, leaves it short of its target)
    against 0.12-0.25 m behind with the thesis' target; the keypose CoM 0.38-0.43 m out of the
    board (0.29-0.32 m). On the vertical wall and at 15° the CoM is in front of the hands already,
    and the keyposes are the thesis' bit for bit."""
    body = build_body_model(route.climber)
    for tilt in (0.0, 15.0):
        turned = route_turned_onto(route, overhang_normal(tilt))
        thesis = solve_keyposes(turned, body, KeyposesConfig(com_out_of_hands_m=None))
        np.testing.assert_array_equal(solve_keyposes(turned, body, KeyposesConfig()).q, thesis.q)
    turned = route_turned_onto(route, overhang_normal(40.0))
    kp, thesis = (solve_keyposes(turned, body, KeyposesConfig(com_out_of_hands_m=m)) for m in (0.0, None))
    assert _com_out_of_hands(body, kp).min() > -0.08
    assert _com_out_of_hands(body, thesis).max() < -0.1
    assert kp.success.all() and (com(body, body_data(body), kp.q) @ overhang_normal(40.0)).min() > 0.35
