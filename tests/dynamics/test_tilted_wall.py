"""The feet's friction cones turn with the wall: a static set on a 40° board (issue 17)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from pipeline.body import body_data, build_body_model
from pipeline.dynamics import (
    DynamicsConfig,
    cone_facets,
    configured_contacts,
    foot_normal,
    hook_normal,
    inverse_dynamics,
    torque_weights,
)
from pipeline.keyposes import KeyposesConfig, solve_keyposes
from pipeline.route import load_route, route_turned_onto
from pipeline.wall import wall_normal as overhang_normal

ROUTE = Path(__file__).resolve().parents[2] / "fixtures" / "routes" / "boulder_deadpoint.yaml"


def test_foot_normal_turns_with_the_board():
    np.testing.assert_allclose(foot_normal(30.0), [0, np.cos(np.pi / 6), 0.5])  # the vertical wall's, as before
    np.testing.assert_allclose(foot_normal(30.0, overhang_normal(40.0)), [0, np.cos(np.deg2rad(70)),
                               np.sin(np.deg2rad(70))], atol=1e-12)  # fmt: skip


def _static_set(tilt_deg: float):
    """Forces of the first contact set's keypose (all four limbs on holds) held still on the board."""
    route = route_turned_onto(load_route(ROUTE), overhang_normal(tilt_deg))
    body = build_body_model(route.climber)
    q = solve_keyposes(route, body, KeyposesConfig()).q[:1]
    config = DynamicsConfig()
    contacts = configured_contacts(np.ones((1, 4)), config, overhang_normal(tilt_deg))
    zero = np.zeros((1, body.nv))
    result = inverse_dynamics(body, body_data(body), q, zero, zero, contacts, torque_weights(body))
    return body, config, result


def test_on_a_40_degree_board_the_hands_pull_the_body_in_and_carry_more_of_the_force():
    """Measured (boulder_deadpoint's first set, torque-minimal forces, mu 0.8): the hands carry 29 %
    of the total contact force on the vertical wall and 57 % on the 40° board, pulling the body
    into the board (n·f < 0) while the feet push 50-57° above the horizontal, inside their cones
    (whose upper edge is at 58.7°). Their share of the weight goes from 23 % to 59 %; with the
    thesis' CoM target (``keyposes.com_out_of_hands_m: None``) it fell to 8 %
    (tests/dynamics/test_steep_board.py has every four-limb set)."""
    share = {}
    for tilt in (0.0, 40.0):
        body, config, result = _static_set(tilt)
        f, n = result.f[0], overhang_normal(tilt)  # (4, 3) RF, LF, RH, LH, on the body
        assert result.success[0] and result.residual[0] < 1e-6 and result.friction_violation[0] < 1e-6
        np.testing.assert_allclose(f.sum(axis=0)[1], body.mass * 9.81, rtol=1e-6)  # static: the whole weight
        facets = cone_facets(foot_normal(config.foot_tilt_deg, n), config.foot_mu, config.cone_facets)
        assert (facets @ f[:2].T).max() <= 1e-6  # every foot force inside its cone about the board
        assert (f[2:] @ n).max() < 0  # the hands pull the body towards the board
        magnitude = np.linalg.norm(f, axis=1)
        share[tilt] = magnitude[2:].sum() / magnitude.sum()
    assert share[40.0] > share[0.0] + 0.2, share


def test_a_heel_hook_pulls_the_body_into_the_wall_within_its_cone():
    """A foot heel-hooked on a hold at hip height, the other limbs on their holds, held still: the
    hook's force lies in its cone (up and into the wall, ``hook_normal``), residual 0."""
    route = load_route(ROUTE)
    high = route.model_copy(update={"holds": tuple(h.model_copy(update={"position": (0.55, 1.05, 0.04)})
                                                   if h.id == "f1" else h for h in route.holds)})  # fmt: skip
    body = build_body_model(high.climber)
    q = solve_keyposes(high, body, KeyposesConfig(strict=False)).q[:1]
    config, n = DynamicsConfig(), np.array([0.0, 0.0, 1.0])
    hooking = np.array([[True, False, False, False]])
    contacts = configured_contacts(np.ones((1, 4)), config, n, hooking)
    zero = np.zeros((1, body.nv))
    result = inverse_dynamics(body, body_data(body), q, zero, zero, contacts, torque_weights(body))
    assert result.success[0] and result.residual[0] < 1e-6 and result.friction_violation[0] < 1e-6
    f_hook = result.f[0, 0]
    np.testing.assert_allclose(hook_normal(30.0), [0, np.cos(np.pi / 6), -0.5])
    assert (cone_facets(hook_normal(config.foot_tilt_deg), config.foot_mu, config.cone_facets) @ f_hook).max() <= 1e-6
    assert np.linalg.norm(f_hook) > 10.0  # it carries force
