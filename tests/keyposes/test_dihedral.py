"""A wall of two faces (an open book): keyposes, path and timing keep the body in front of both
(issue 17)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from pipeline.body import body_data, build_body_model
from pipeline.dynamics import DynamicsConfig, foot_normal
from pipeline.keyposes import KeyposesConfig, solve_keyposes
from pipeline.route import hold_faces, load_route, route_contact_model, route_in_wall_frame, route_turned_onto
from pipeline.timing import PathPhysics, optimize_timing
from pipeline.trajectory import TrajectoryConfig, build_trajectory
from pipeline.wall import wall_normal

ROUTE = Path(__file__).resolve().parents[2] / "fixtures" / "routes" / "boulder_dihedral.yaml"


@pytest.fixture(scope="module")
def dihedral():
    route = load_route(ROUTE)
    body = build_body_model(route.climber)
    return route, body, solve_keyposes(route, body, KeyposesConfig())


def _gaps(body, q: np.ndarray, planes) -> np.ndarray:
    """(N, n_faces): the least distance of any body frame in front of each face, per pose, m."""
    normals, offsets = planes
    data, out = body_data(body), []
    on_body = [i for i, f in enumerate(body.model.frames) if f.parentJoint > 0]  # not the world's own frames
    for qk in q:
        pin.framesForwardKinematics(body.model, data, qk)
        P = np.array([data.oMf[i].translation for i in on_body])
        out.append((P @ normals.T - offsets).min(axis=0))
    return np.array(out)


def test_the_route_has_two_faces_and_each_hold_knows_its_own(dihedral):
    route, _, _ = dihedral
    normals, offsets = route.planes()
    assert normals.shape == (2, 3) and np.allclose(np.linalg.norm(normals, axis=1), 1.0)
    faces = hold_faces(route)
    on_right = [h.id.startswith("r") for h in route.holds]
    np.testing.assert_allclose(faces[on_right], np.repeat(normals[1:], sum(on_right), axis=0))
    np.testing.assert_allclose(
        faces[~np.array(on_right)], np.repeat(normals[:1], len(on_right) - sum(on_right), axis=0)
    )
    # each hold sits 4 cm out of its own face
    own = np.abs(route.hold_positions() @ normals.T - offsets).min(axis=1)
    np.testing.assert_allclose(own, 0.04, atol=1e-4)


def test_keyposes_reach_their_holds_in_front_of_both_faces(dihedral):
    """Measured: within 3.8 mm of every hold; the CoM 0.29-0.31 m in front of the wall plane and
    0.39-0.49 m in front of the right face; every body frame at least 1.6 cm in front of either.
    Without the second face the same keyposes put a body frame 9.4 cm behind it (through the wall)."""
    route, body, kp = dihedral
    assert kp.success.all() and np.nanmax(kp.distance) < 0.02
    planes = route.planes()
    com_gaps = kp.com @ planes[0].T - planes[1]
    assert com_gaps.min() >= 0.15, com_gaps
    assert _gaps(body, kp.q, planes).min() > 0.0
    flat = solve_keyposes(route.model_copy(update={"faces": ()}), body, KeyposesConfig())
    assert _gaps(body, flat.q, planes)[:, 1].min() < -0.05  # the second face matters


def test_the_path_stays_in_front_of_both_faces_and_turns_with_the_wall(dihedral):
    """Measured: every body frame of the 97 path samples at least 1.5 cm in front of both faces,
    the limbs within 6.4 mm of their targets; on a 20° overhang the keyposes still 1.6 cm in front."""
    route, body, kp = dihedral
    tr = build_trajectory(route, kp, body, TrajectoryConfig())
    assert _gaps(body, tr.path.q, route.planes()).min() > 0.0
    assert np.nanmax(tr.distance) < 0.02
    # the same open book on a 20° overhang: its faces turn with the wall (route_turned_onto)
    board = route_turned_onto(route, wall_normal(20.0))
    on_wall, _, _ = route_in_wall_frame(board)
    np.testing.assert_allclose(on_wall.faces[0].normal, route.faces[0].normal, atol=1e-12)
    kp20 = solve_keyposes(board, body, KeyposesConfig())
    assert kp20.success.all() and _gaps(body, kp20.q, board.planes()).min() > 0.0


def test_the_feet_stand_on_their_own_face_in_the_timing(dihedral):
    """A foot on the right face gets the standing cone of that face; the optimal timing is finite."""
    route, body, kp = dihedral
    config = DynamicsConfig()
    model = route_contact_model(route, config)
    ids = [h.id for h in route.holds]
    right = route.planes()[0][1]
    np.testing.assert_allclose(model.normals[0, ids.index("r1")], foot_normal(config.foot_tilt_deg, right))
    np.testing.assert_allclose(model.normals[1, ids.index("f2")], foot_normal(config.foot_tilt_deg))
    path = build_trajectory(route, kp, body, TrajectoryConfig()).path
    result = optimize_timing(PathPhysics(body, path, route.hold_positions(), config, contact_model=model), route.n_keys,
                             route.timing)  # fmt: skip
    assert np.isfinite(result.cost.total) and result.T > 0
