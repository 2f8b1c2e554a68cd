"""The same static contact set on a vertical wall and on a 40° board: who carries the weight (issue 17).

``boulder_deadpoint``'s four-limb sets (1, 2, 4, 6 and 7: both feet and both hands on holds) are
turned onto each wall, their keyposes solved there, and their contact forces found with the body
held still (zero velocity and acceleration). Sets 3 and 5 have one hand or one foot free and are
left out: with feet that only push (the second test) set 3's single hand cannot hold the body
even on the vertical wall. ``python scripts/measure_steep_board.py`` prints every set, weighting
and CoM rule (pipeline/dynamics/README.md, "Steep boards").
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pipeline.body import body_data, build_body_model, com, contact_points
from pipeline.dynamics import DynamicsConfig, cone_facets, inverse_dynamics, torque_weights
from pipeline.keyposes import KeyposesConfig, solve_keyposes
from pipeline.route import Route, load_route, route_contact_model, route_turned_onto
from pipeline.wall import wall_normal

ROUTE = Path(__file__).resolve().parents[2] / "fixtures" / "routes" / "boulder_deadpoint.yaml"
FOUR_LIMB_SETS = (1, 2, 4, 6, 7)
G = 9.81


def _board_cones(route: Route) -> Route:
    """Every foothold given the wall's normal as its own: each foot's cone is about the board normal."""
    feet = {cs.RF for cs in route.contact_sets} | {cs.LF for cs in route.contact_sets}
    holds = tuple(h.model_copy(update={"normal": route.wall_normal}) if h.id in feet else h for h in route.holds)
    return route.model_copy(update={"holds": holds})


def _held_still(tilt_deg: float, keyposes: KeyposesConfig, board_cones: bool = False):
    """Per four-limb set: (IDResult of one frame, the feet's facet rows (2, n_facets, 3), body)."""
    route = route_turned_onto(load_route(ROUTE), wall_normal(tilt_deg))
    route = _board_cones(route) if board_cones else route
    body = build_body_model(route.climber)
    data, config = body_data(body), DynamicsConfig()
    kp = solve_keyposes(route, body, keyposes)
    model = route_contact_model(route, config)
    index = {h.id: i for i, h in enumerate(route.holds)}
    zero = np.zeros((1, body.nv))
    out = {}
    for k in FOUR_LIMB_SETS:
        near = np.array([[index[h] for h in route.contact_sets[k - 1].holds()]])
        spec = model.spec(np.ones((1, 4)), near)
        q = kp.q[k - 1 : k]
        result = inverse_dynamics(body, data, q, zero, zero, spec, torque_weights(body, config.torque_weighting))
        out[k] = result, cone_facets(spec.normals[0, :2], spec.mu[0, :2], spec.n_facets), body, q
    return out


def _hands_share(result, body) -> float:
    """The hands' share of the body weight: their vertical force over m g."""
    return float(result.f[0, 2:, 1].sum() / (body.mass * G))


def _check_static(result, facets, body) -> None:
    assert result.success[0] and result.residual[0] < 1e-6 and result.friction_violation[0] < 1e-6
    np.testing.assert_allclose(result.f[0].sum(axis=0)[1], body.mass * G, rtol=1e-6)  # still: the whole weight
    assert np.einsum("ipk,ik->ip", facets, result.f[0, :2]).max() <= 1e-6  # each foot force inside its cone


def test_on_a_40_degree_board_the_hands_carry_a_larger_share_of_the_weight():
    """The route's own contact model (each foot the thesis' standing cone, turned with the board).

    Measured: hands' share vertical → 40° set 1 0.23 → 0.59, set 2 0.20 → 0.56, set 4 0.24 → 0.61,
    set 6 0.24 → 0.60, set 7 0.26 → 0.54. With the thesis' CoM target (25 cm out along the board's
    normal, ``com_out_of_hands_m: None``) the CoM hangs 13-25 cm behind the hands, and the 40°
    shares are 0.08, 0.34, 0.20, 0.23 and −0.22: the feet push up along the board at the edge of
    their cones to give the moment about the hand line, and the hands pull in against them."""
    vertical, board = _held_still(0.0, KeyposesConfig()), _held_still(40.0, KeyposesConfig())
    for k in FOUR_LIMB_SETS:
        for result, facets, body, _ in (vertical[k], board[k]):
            _check_static(result, facets, body)
        share_0, share_40 = _hands_share(*vertical[k][::2]), _hands_share(*board[k][::2])
        assert share_40 > share_0 + 0.25, (k, share_0, share_40)


@pytest.mark.parametrize("out_of_hands_m", [0.05, -0.05])
def test_feet_that_only_push_hold_the_body_on_a_40_degree_board_only_below_the_hands(out_of_hands_m):
    """Feet whose cone is about the board's normal: with mu 0.8 (38.7°) on a 40° board no push has
    an upward part, so the hands carry the whole weight, and the feet can give the moment of gravity
    about the line through the hands only if the CoM hangs farther out than that line (a body
    nearer the board swings its feet off it). With the keypose's CoM held 5 cm out beyond the
    hands (``w_com`` 10 so that the IK reaches its target within 2 mm) every four-limb set stands
    still with every foot force in its cone about the board normal, and the hands carry 1.00-1.01
    of the weight (the same sets and cones on the vertical wall: 0.86-0.90). 5 cm behind: none."""
    keyposes = KeyposesConfig(com_out_of_hands_m=out_of_hands_m, w_com=10.0)
    board = _held_still(40.0, keyposes, board_cones=True)
    normal = wall_normal(40.0)
    for k in FOUR_LIMB_SETS:
        result, facets, body, q = board[k]
        data = body_data(body)
        hands_z = contact_points(body, data, q)[0, 2:, 2].mean()
        assert abs(com(body, data, q)[0, 2] - hands_z - out_of_hands_m) < 0.005  # the IK put the CoM there
        if out_of_hands_m < 0:
            assert not result.success[0], k
            continue
        _check_static(result, facets, body)
        about_normal = cone_facets(normal, DynamicsConfig().foot_mu)  # the must-show's own cone
        assert (result.f[0, :2] @ about_normal.T).max() <= 1e-6, k
        assert _hands_share(result, body) >= 1.0 - 1e-6, k
    if out_of_hands_m > 0:
        vertical = _held_still(0.0, keyposes, board_cones=True)
        for k in FOUR_LIMB_SETS:
            _check_static(*vertical[k][:3])
            assert 0.75 < _hands_share(*vertical[k][::2]) < 0.95, k
