"""Surfaces, ray casting, cameras, textures: inverses undo, hits lie on the shapes, homographies are exact."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.synth import Camera, intrinsics, look_at, make_surface, project
from pipeline.synth._raycast import capsule_hits, ellipsoid_hits
from pipeline.synth._scene_wall import SceneWall
from pipeline.synth._texture import make_texture, panel_corners_uv, texture_H_plane

WALLS = [
    SceneWall(),
    SceneWall(tilt_deg=30.0),
    SceneWall(shape="dihedral", fold_deg=25.0, fold_u_m=0.3),
    SceneWall(shape="dihedral", fold_deg=-20.0),
    SceneWall(shape="dihedral", fold_deg=60.0, fold_left_deg=0.0, fold_u_m=0.5),  # boulder_dihedral's open book
    SceneWall(shape="bulge"),
]


@pytest.mark.parametrize("spec", WALLS, ids=lambda s: f"{s.shape}{s.tilt_deg or s.fold_deg}")
def test_surface_uv_round_trip_and_ray_hits(spec):
    surface = make_surface(spec)
    rng = np.random.default_rng(0)
    uv = np.column_stack([rng.uniform(-1.5, 1.5, 50), rng.uniform(0.2, 4.5, 50)])
    X = surface.to_world(uv)
    assert X.shape == (50, 3)
    np.testing.assert_allclose(surface.to_uv(X), uv, atol=1e-9 if spec.shape != "bulge" else 1e-12)
    n = surface.normal(uv)
    np.testing.assert_allclose(np.linalg.norm(n, axis=1), 1.0)
    assert (n[:, 2] > 0).all()
    origin = np.array([0.2, 1.6, 5.0])
    dirs = (X - origin) / np.linalg.norm(X - origin, axis=1, keepdims=True)
    s, uv_hit = surface.intersect(origin, dirs)
    seen = np.isfinite(s)
    assert seen.mean() > 0.8
    np.testing.assert_allclose(uv_hit[seen], uv[seen], atol=1e-6)


def test_an_asymmetric_dihedral_has_a_flat_left_face_and_a_turned_right_one():
    surface = make_surface(SceneWall(shape="dihedral", fold_deg=60.0, fold_left_deg=0.0, fold_u_m=0.5))
    uv = np.array([[-1.0, 1.0], [0.5, 2.0], [1.5, 1.0]])
    np.testing.assert_allclose(surface.to_world(uv), [[-1.0, 1.0, 0.0], [0.5, 2.0, 0.0], [1.0, 1.0, np.sin(np.pi / 3)]])
    np.testing.assert_allclose(surface.normal(uv)[[0, 2]], [[0, 0, 1], [-np.sin(np.pi / 3), 0, 0.5]], atol=1e-12)
    with pytest.raises(ValueError, match="fold_left_deg is for dihedral walls"):
        SceneWall(fold_left_deg=10.0)


def test_plane_basis_only_for_planar_walls():
    with pytest.raises(ValueError, match="has no single plane"):
        make_surface(SceneWall(shape="bulge")).plane_basis()


def test_ellipsoid_hits_a_sphere_at_the_right_distance():
    D = np.array([[0.0, 0.0, 1.0], [0.0, 0.15, 1.0], [1.0, 0.0, 0.0]])
    D /= np.linalg.norm(D, axis=1, keepdims=True)
    s, n = ellipsoid_hits(D, np.array([0.0, 0.0, 5.0]), np.eye(3), np.array([1.0, 1.0, 1.0]))
    assert s[0] == pytest.approx(4.0) and np.isinf(s[2])
    np.testing.assert_allclose(n[0], [0, 0, -1], atol=1e-12)
    hit = s[1] * D[1]
    assert np.linalg.norm(hit - [0, 0, 5]) == pytest.approx(1.0)


def test_capsule_hits_body_and_caps():
    a, b = np.array([-1.0, 0.0, 5.0]), np.array([1.0, 0.0, 5.0])
    D = np.array([[0.0, 0.0, 1.0], [1.2, 0.0, 5.0], [0.0, 0.05, 1.0], [3.0, 0.0, 5.0]])
    D /= np.linalg.norm(D, axis=1, keepdims=True)
    s, n = capsule_hits(D, a, b, 0.3)
    assert s[0] == pytest.approx(4.7)
    for k in (1, 2):  # a cap and the side: hit points lie on the surface
        p = s[k] * D[k]
        t = np.clip((p - a) @ (b - a) / ((b - a) @ (b - a)), 0, 1)
        assert np.linalg.norm(p - (a + t * (b - a))) == pytest.approx(0.3, abs=1e-9)
    assert np.isinf(s[3])
    assert n.shape == (4, 3)


def test_look_at_and_project():
    R, t = look_at(np.array([0.0, 1.5, 4.0]), np.array([0.0, 1.5, 0.0]))
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
    K = intrinsics(640, 360, 60.0)
    cam = Camera(K, R, t, np.zeros(5), (640, 360))
    px = project(cam, np.array([[0.0, 1.5, 0.0], [0.5, 2.0, 0.0], [0.0, 1.5, 9.0]]))
    np.testing.assert_allclose(px[0], [319.5, 179.5])
    assert px[1, 0] > 319.5 and px[1, 1] < 179.5  # right and up on the wall: right and up in the image
    assert np.isnan(px[2]).all()  # behind the camera
    with pytest.raises(ValueError, match="straight up or down"):
        look_at(np.zeros(3), np.array([0.0, 5.0, 0.0]))


def test_homography_equals_projection_on_planar_walls():
    surface = make_surface(SceneWall(tilt_deg=25.0))
    R, t = look_at(np.array([0.5, 1.0, 4.0]), np.array([0.0, 2.0, 0.5]))
    cam = Camera(intrinsics(640, 360, 70.0), R, t, np.zeros(5), (640, 360))
    uv = np.array([[0.0, 0.0], [1.22, 2.44], [-1.0, 3.0]])
    H = cam.image_H_plane(surface.plane_basis())
    mapped = np.column_stack([uv, np.ones(3)]) @ H.T
    np.testing.assert_allclose(mapped[:, :2] / mapped[:, 2:], project(cam, surface.to_world(uv)), atol=1e-9)


def test_texture_panels_and_markers():
    spec = SceneWall(u_range_m=(0.0, 2.44), v_range_m=(0.0, 2.44), ppm=100.0,
                     markers={"items": [{"id": 3, "size_m": 0.3, "centre_uv_m": [0.6, 1.2]}]})  # fmt: skip
    image = make_texture(spec, seed=1)
    assert image.shape == (244, 244, 3) and image.dtype == np.uint8
    np.testing.assert_array_equal(image, make_texture(spec, seed=1))
    corners = panel_corners_uv(spec)
    assert corners.shape == (6, 2) and {tuple(c) for c in corners} >= {(1.22, 2.44), (0.0, 0.0)}
    joint_x = round((np.array([1.22, 1.0, 1.0]) @ texture_H_plane(spec).T)[0])
    assert image[100:140, joint_x].mean() < image[100:140, joint_x - 20].mean() - 40  # a dark panel joint
    import cv2

    corners_px, ids, _ = cv2.aruco.ArucoDetector(
        cv2.aruco.getPredefinedDictionary(cv2.aruco.DICT_4X4_50)
    ).detectMarkers(image)
    assert ids is not None and ids.ravel().tolist() == [3]
    centre = (np.array([0.6, 1.2, 1.0]) @ texture_H_plane(spec).T)[:2]
    np.testing.assert_allclose(corners_px[0][0].mean(axis=0), centre, atol=1.0)


def test_a_point_behind_another_body_part_is_not_visible():
    from pipeline.synth._raycast import Canvas, Primitive, draw_primitives
    from pipeline.synth._visibility import surface_distance, visible_points

    back = Primitive("ellipsoid", np.array([0.0, 0.0, 0.0]), np.array([0.1, 0.1, 0.1]), np.ones(3), 1)
    front = Primitive("capsule", np.array([-0.3, 0.0, 0.3]), np.array([0.05] * 3), np.ones(3), 2,
                      b=np.array([0.0, 0.0, 0.3]))  # fmt: skip
    assert surface_distance(back, np.zeros((1, 3)))[0] == pytest.approx(-0.1)
    assert surface_distance(front, np.array([[0.0, 0.1, 0.3]]))[0] == pytest.approx(0.05)
    R, t = look_at(np.array([0.0, 0.0, 3.0]), np.zeros(3))
    K = intrinsics(200, 200, 40.0)
    rays = np.stack(np.meshgrid(np.arange(200.0), np.arange(200.0)), axis=2)
    rays = np.concatenate([(rays - K[:2, 2]) / K[0, 0], np.ones((200, 200, 1))], axis=2)
    rays = (rays / np.linalg.norm(rays, axis=2, keepdims=True)).astype(np.float32)
    canvas = Canvas(np.zeros((200, 200, 3), np.float32), np.full((200, 200), np.inf), np.zeros((200, 200), np.int16),
                    rays, K)  # fmt: skip
    draw_primitives(canvas, [back, front], R, t, np.array([0.0, 0.0, 1.0]), 0.5)
    cam = Camera(K, R, t, np.zeros(5), (200, 200))
    points = np.array([[0.0, 0.0, 0.05], [0.06, 0.06, 0.05], [5.0, 0.0, 0.0]])
    seen = visible_points([back, front], points, project(cam, points), canvas.ids, 0.03)
    assert seen.tolist() == [False, True, False]  # behind the capsule; beside it; off the image
