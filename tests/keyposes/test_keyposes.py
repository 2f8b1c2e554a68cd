"""Keyposes by IK on the body model (§4.4.3)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from pipeline.body import ClimberConfig, body_data, build_body_model, check_limits, contact_points, default_pose
from pipeline.errors import EstimationError
from pipeline.keyposes import IKTask, KeyposesConfig, com_target, solve_ik, solve_keyposes
from pipeline.route import Route, load_route

ROUTES = Path(__file__).resolve().parents[2] / "fixtures" / "routes"


@pytest.fixture(scope="module")
def body():
    return build_body_model(ClimberConfig())


def test_keyposes_reach_holds_within_limits(body):
    route = load_route(ROUTES / "boulder_dyno.yaml")
    kp = solve_keyposes(route, body, KeyposesConfig())
    assert kp.q.shape == (8, body.nq) and kp.distance.shape == (8, 4) and kp.com.shape == (8, 3)
    assert kp.success.all() and np.nanmax(kp.distance) < 0.02
    assert np.isnan(kp.distance[4]).all()  # the flight set has no target
    assert all(check_limits(body, q).ok for q in kp.q)
    assert np.all(np.linalg.norm(kp.com - kp.com_target, axis=1) < 0.2)
    p = contact_points(body, body_data(body), kp.q)
    assert p[..., 2].min() > 0.0  # nothing through the wall


def test_com_target_rules(body):
    route = load_route(ROUTES / "boulder_dyno.yaml")
    offsets = np.zeros((4, 3))
    P = route.set_positions(0)
    assert np.allclose(com_target(route, 0, offsets, 0.25), [*P.mean(0)[:2], 0.25])  # centre of the 4 holds
    assert np.allclose(com_target(route, 4, offsets, 0.25), route.contact_sets[4].com)  # hint wins
    holds = [{"id": 1, "position": (0, 1, 0)}]
    bare = Route.model_validate({"holds": holds, "contact_sets": [[1, 1, 1, 1], [None] * 4]})
    with pytest.raises(EstimationError, match="contact set 2: no limb on a hold"):
        com_target(bare, 1, offsets, 0.25)


def test_unreachable_hold_names_set_and_limb(body):
    route = Route.model_validate(
        {
            "holds": [
                {"id": "a", "position": (0.2, 0.5, 0.04)},
                {"id": "b", "position": (-0.2, 0.5, 0.04)},
                {"id": "c", "position": (0.3, 1.9, 0.04)},
                {"id": "far", "position": (-2.5, 4.5, 0.04)},
            ],
            "contact_sets": [["a", "b", "c", "c"], ["a", "b", "c", "far"]],
        }
    )
    with pytest.raises(EstimationError, match=r"contact set 2, limb LH: hold 'far' is unreachable"):
        solve_keyposes(route, body, KeyposesConfig())
    kp = solve_keyposes(route, body, KeyposesConfig(strict=False))
    assert not kp.success[1] and kp.distance[1, 3] > 1.0


def test_solve_ik_masked_dofs_do_not_move(body):
    data = body_data(body)
    q0 = default_pose(body)
    targets = np.full((4, 3), np.nan)
    targets[2] = contact_points(body, data, q0)[2] + [0.05, 0.05, 0.0]
    mask = np.zeros(body.nv, bool)
    for j in ("r_shoulder", "r_elbow"):
        mask[body.idx_v[j]] = True
    res = solve_ik(body, data, q0, IKTask(targets, q0, None, mask))
    assert res.success and res.distance[2] < 1e-3 and np.isnan(res.distance[0])
    moved = np.abs(res.q - q0) > 1e-12
    allowed = np.zeros(body.nq, bool)
    for j in ("r_shoulder", "r_elbow"):
        allowed[body.idx_q[j]] = True
    assert not moved[~allowed].any()


def test_root_orientation_weight_keeps_the_pelvis_facing_the_wall(body):
    route = load_route(ROUTES / "vertical_44.yaml")
    sub = Route.model_validate({**route.model_dump(), "contact_sets": route.model_dump()["contact_sets"][:8]})
    q_def = default_pose(body)

    def worst_turn(w_root: float) -> float:
        kp = solve_keyposes(sub, body, KeyposesConfig(w_root=w_root))
        assert kp.success.all()
        return max(np.linalg.norm(pin.difference(body.model, q_def, q)[3:6]) for q in kp.q)

    assert worst_turn(0.3) < 0.5 < worst_turn(0.0)  # free: the pelvis turns ~1.2 rad to reach (sets 5-8)


def test_video_contact_sets_get_the_wider_reach_tolerance():
    from pipeline.keyposes._stage import for_video

    cfg = KeyposesConfig()
    assert for_video(cfg).reach_tol_m == cfg.video_reach_tol_m == 0.10 and cfg.reach_tol_m == 0.02
    assert cfg.strict and not for_video(cfg).strict
    assert for_video(KeyposesConfig(reach_tol_m=0.2)).reach_tol_m == 0.2  # never narrower than asked
