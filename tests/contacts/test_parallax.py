"""Limb points off the wall plane: focal length and camera centre from homographies, ray to the hold plane."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.contacts import ContactsConfig, map_limbs
from pipeline.contacts._parallax import camera_centres, focal_length_px, off_wall
from pipeline.synth import look_at_wall, tilted_plane
from pipeline.wall import WallModel, wall_normal

SIZE = (640, 360)
F_PX = 474.0


def _cameras(tilt_deg: float = 0.0):
    """A static camera (slight pitch and yaw) and a panning one, 4 m from the wall, their wall_H_image (N, 3, 3)."""
    cams = [look_at_wall(np.array([0.25, 0.9, 4.0]), yaw_deg=y, pitch_deg=p, f_px=F_PX, size=SIZE)
            for y, p in [(3.0, 7.0), (-5.0, 15.0), (8.0, 25.0)]]  # fmt: skip
    H = np.stack([np.linalg.inv(c.image_H_plane(tilted_plane(tilt_deg))) for c in cams])
    return cams, H / H[:, 2:3, 2:3]


def _wall(H: np.ndarray, tilt_deg: float = 0.0) -> WallModel:
    n = len(H)
    return WallModel("planar", False, tilt_deg, H, np.ones(n, bool), np.zeros(n), np.zeros(n, int), np.arange(n) / 25.0,
                     {})  # fmt: skip


def test_focal_length_and_camera_centre_from_homographies():
    _, H = _cameras()
    f = focal_length_px(H, np.ones(3, bool), SIZE, prior_hfov_deg=65.0)
    assert f == pytest.approx(F_PX, rel=1e-6)
    centres = camera_centres(H, np.ones(3, bool), SIZE, f)
    assert centres.shape == (3, 3)
    np.testing.assert_allclose(centres, [[0.25, 0.9, 4.0]] * 3, atol=1e-6)


def test_square_on_camera_or_no_mapping_falls_back_to_the_prior_field_of_view():
    cam = look_at_wall(np.array([0.0, 1.0, 4.0]), yaw_deg=0.0, pitch_deg=0.0, f_px=F_PX, size=SIZE)
    H = np.linalg.inv(cam.image_H_plane(tilted_plane(0.0)))[None]
    prior = (SIZE[0] / 2) / np.tan(np.radians(60.0) / 2)
    assert focal_length_px(H, np.ones(1, bool), SIZE, prior_hfov_deg=60.0) == pytest.approx(prior)
    assert focal_length_px(H, np.zeros(1, bool), SIZE, prior_hfov_deg=60.0) == pytest.approx(prior)
    assert np.isnan(camera_centres(H, np.zeros(1, bool), SIZE, F_PX)).all()


def test_off_wall_moves_a_point_towards_the_camera_foot_point():
    centres = np.array([[0.0, 1.0, 4.0]])
    uv = np.array([[[0.0, 3.0], [2.0, 1.0]]])
    np.testing.assert_allclose(off_wall(uv, centres, 0.04), [[[0.0, 2.98], [1.98, 1.0]]])
    np.testing.assert_allclose(off_wall(uv, centres, 0.0), uv)


@pytest.mark.parametrize("tilt_deg", [0.0, 30.0])
def test_map_limbs_puts_a_point_protrusion_out_of_the_wall_where_it_is(tilt_deg):
    """A hold point 4 cm out of a (tilted) wall, seen by each camera, is mapped back onto itself;
    onto the wall plane it lands 1-2 cm off (the parallax this corrects)."""
    cams, H = _cameras(tilt_deg)
    n = wall_normal(tilt_deg)
    theta = np.radians(tilt_deg)
    on_plane = np.array([[0.5, 2.1 * np.cos(theta), 2.1 * np.sin(theta)], [-0.5, 0.4, 0.4 * np.tan(theta)]])
    points = on_plane + 0.04 * n
    px = np.stack([_project(c, points) for c in cams])
    limbs = np.concatenate([np.concatenate([px, np.ones((3, 2, 1))], axis=2)] * 2, axis=1)  # (3, 4, 3)
    wall = _wall(H, tilt_deg)
    xyz = map_limbs(wall, limbs, image_size=SIZE, protrusion_m=ContactsConfig().hold_protrusion_m)
    assert xyz.shape == (3, 4, 3)
    np.testing.assert_allclose(xyz[:, :2], np.broadcast_to(points, (3, 2, 3)), atol=1e-6)
    flat = map_limbs(wall, limbs)  # onto the wall plane
    off = np.linalg.norm(flat[:, :2] - on_plane, axis=2)
    assert off.max() > 0.01


def test_map_limbs_unmapped_frames_are_nan():
    _, H = _cameras()
    wall = _wall(H)
    wall = WallModel(**{**wall.__dict__, "mapped": np.array([True, False, True])})
    xyz = map_limbs(wall, np.full((3, 4, 3), 100.0), image_size=SIZE, protrusion_m=0.04)
    assert np.isnan(xyz[1]).all() and np.isfinite(xyz[[0, 2]]).all()
    with pytest.raises(ValueError, match="limb pixels must be"):
        map_limbs(wall, np.zeros((2, 4, 3)), image_size=SIZE, protrusion_m=0.04)


def _project(cam, X: np.ndarray) -> np.ndarray:
    x = (cam.K @ (cam.R @ X.T + cam.t[:, None])).T
    return x[:, :2] / x[:, 2:3]
