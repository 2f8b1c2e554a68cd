"""Contacts with orientation in the timing optimisation: a route's heel hook and its holds' own
cones, frame by frame (issue 17)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pipeline.body import body_data, build_body_model, contact_points
from pipeline.dynamics import (
    DynamicsConfig,
    cone_facets,
    foot_normal,
    hook_normal,
    nearest_holds,
    regular_dt,
    synthesis_availability,
    trajectory_inverse_dynamics,
)
from pipeline.errors import ConfigError
from pipeline.keyposes import KeyposesConfig, solve_keyposes
from pipeline.route import load_route, route_contact_model
from pipeline.timing import PathPhysics, TimingProblem, optimize_timing, resample_at_fps
from pipeline.trajectory import TrajectoryConfig, build_trajectory

ROUTES = Path(__file__).resolve().parents[2] / "fixtures" / "routes"


@pytest.fixture(scope="module")
def heel_hook():
    """The heel-hook boulder: route, body, path and its physics with the route's contact model."""
    route = load_route(ROUTES / "boulder_heel_hook.yaml")
    body = build_body_model(route.climber)
    path = build_trajectory(route, solve_keyposes(route, body, KeyposesConfig()), body, TrajectoryConfig()).path
    config = DynamicsConfig()
    physics = PathPhysics(body, path, route.hold_positions(), config, contact_model=route_contact_model(route, config))
    return route, body, path, physics


def test_the_route_says_which_foot_hooks_which_hold():
    route = load_route(ROUTES / "boulder_heel_hook.yaml")
    model = route_contact_model(route, DynamicsConfig())
    ids = [h.id for h in route.holds]
    hk, f1 = ids.index("hk"), ids.index("f1")
    np.testing.assert_allclose(model.normals[0, hk], hook_normal(30.0))  # RF hooks hk
    np.testing.assert_allclose(model.normals[1, hk], foot_normal(30.0))  # LF would stand on it
    np.testing.assert_allclose(model.normals[0, f1], foot_normal(30.0))
    assert not model.uniform and np.all(model.mu == 0.8)
    bad = route.contact_sets[1].model_copy(update={"hooks": ("RF",)})  # RF is free in set 2
    with pytest.raises(ConfigError, match="hooks"):
        sets = [route.contact_sets[0].model_dump(), bad.model_dump()]
        route.model_validate({**route.model_dump(), "contact_sets": sets})


def test_hold_normals_smears_and_friction_come_from_the_route():
    route = load_route(ROUTES / "boulder_deadpoint.yaml")
    own = (0.0, 0.2, 0.98)
    holds = []
    for h in route.holds:
        if h.id == "f1":
            h = h.model_copy(update={"normal": own, "mu": 1.2})
        elif h.id == "f2":
            h = h.model_copy(update={"type": "smear"})
        holds.append(h)
    model = route_contact_model(route.model_copy(update={"holds": tuple(holds)}), DynamicsConfig(foot_mu=0.7))
    ids = [h.id for h in route.holds]
    np.testing.assert_allclose(model.normals[0, ids.index("f1")], np.array(own) / np.linalg.norm(own))
    np.testing.assert_allclose(model.normals[1, ids.index("f2")], [0.0, 0.0, 1.0])  # a smear: the wall's normal
    np.testing.assert_allclose(model.normals[0, ids.index("f3")], foot_normal(30.0))
    assert model.mu[0, ids.index("f1")] == 1.2 and model.mu[0, ids.index("f3")] == 0.7


def test_a_uniform_model_is_the_thesis_cone_bit_for_bit(heel_hook):
    """Without normals, smears or hooks, every hold's cone is the one the thesis gives every foot."""
    route, *_ = heel_hook
    unhooked = tuple(cs.model_copy(update={"hooks": ()}) for cs in route.contact_sets)
    plain = route.model_copy(update={"contact_sets": unhooked})
    model = route_contact_model(plain, DynamicsConfig())
    assert model.uniform
    assert np.array_equal(model.normals[0, 0], foot_normal(30.0))


def test_the_fast_cost_and_its_gradient_hold_with_cones_that_change_along_the_path(heel_hook, assert_exact_gradient):
    """The fast twin's cones are those of the nearest hold, frame by frame, as the faithful cost's."""
    *_, physics = heel_hook
    P = TimingProblem(physics, 12, 48)
    x = np.full(12, 0.1)
    faithful, fast = P.breakdown(x).total, P.fast_breakdown(x).total
    assert faithful > 0 and abs(fast / faithful - 1.0) < 0.03, (fast, faithful)
    assert_exact_gradient(P, x, (0, 5, 11))


def test_the_heel_hook_carries_the_body_inside_its_cone_in_the_optimal_motion(heel_hook):
    """Measured (the optimal timing resampled at 30 fps, 33 frames, 31 solved): on the 19 frames the
    right heel is on its hook its force lies in the hook's cone about "up and into the wall", carries
    0.04-1.04 body weights (median 0.49), always upwards; at the cone's edge it may point up to 8.7°
    out of the wall (friction), and on average it does (+44 N out). Residual 5e-13 N, friction
    violation 2e-10 N."""
    route, body, path, physics = heel_hook
    result = optimize_timing(physics, route.n_keys, route.timing)
    t, _, q = resample_at_fps(result.t_subkeys, result.s_subkeys, path, 30.0)
    t, q = t[:-1], q[:-1]  # the last step ends exactly at T: shorter than the others
    config, data, holds = physics.config, body_data(body), route.hold_positions()
    points = contact_points(body, data, q)
    alpha, near = synthesis_availability(points, holds, regular_dt(t)), nearest_holds(points, holds)
    res, _, _ = trajectory_inverse_dynamics(body, data, t, q, physics.contact_model.spec(alpha, near), config)
    ok = res.status == 0
    assert ok.mean() > 0.8 and np.nanmax(res.residual[ok]) < 1e-6 and np.nanmax(res.friction_violation[ok]) < 1e-6
    hooked = ok & (near[:, 0] == [h.id for h in route.holds].index("hk")) & (alpha[:, 0] > 0.5)
    assert hooked.sum() >= 10
    f = res.f[hooked, 0]  # on the body, N
    facets = cone_facets(hook_normal(config.foot_tilt_deg, route.wall_normal), config.foot_mu, config.cone_facets)
    assert (facets @ f.T).max() <= 1e-6  # inside the hook's cone
    weight = body.mass * 9.81
    assert np.median(np.linalg.norm(f, axis=1)) > 0.2 * weight  # it carries the body
    assert (f[:, 1] > 0).all()  # the hold holds the heel up
    axis = hook_normal(config.foot_tilt_deg, route.wall_normal)
    assert (f @ axis > 0.75 * np.linalg.norm(f, axis=1)).all()  # within the cone's 38.7° of "up and in"
    standing = cone_facets(foot_normal(config.foot_tilt_deg), config.foot_mu, config.cone_facets)
    assert ((standing @ f.T).max(axis=0) > 1.0).any()  # some of it a standing foot could not give
