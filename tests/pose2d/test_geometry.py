"""ROI construction and the affine maps between image pixels and model tensors."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.pose2d import (
    Roi,
    apply_affine,
    image_from_letterbox,
    image_from_roi,
    roi_from_box,
    roi_from_points,
    tensor_to_image,
    warp_to_tensor,
)


def test_roi_upright_person_has_no_rotation():
    roi = roi_from_points(np.array([100.0, 200.0]), np.array([100.0, 120.0]), scale=1.25)
    assert roi == pytest.approx(Roi(100.0, 200.0, 200.0, 0.0))


@pytest.mark.parametrize("angle", np.linspace(-3.0, 3.0, 7))
def test_roi_top_points_towards_scale_point(angle):
    centre = np.array([320.0, 240.0])
    d = 60.0 * np.array([np.sin(angle), -np.cos(angle)])  # "up" turned clockwise by angle
    roi = roi_from_points(centre, centre + d, scale=1.25)
    assert roi.rotation == pytest.approx(angle)
    top_centre = tensor_to_image(image_from_roi(roi, 256), np.array([128.0, 0.0]))
    np.testing.assert_allclose(top_centre, centre + 1.25 * d, atol=1e-9)


def test_roi_from_box_is_upright_square_on_long_side():
    assert roi_from_box((10.0, 20.0, 50.0, 120.0), scale=1.5) == pytest.approx(Roi(30.0, 70.0, 150.0, 0.0))


def _dot_image(h: int, w: int, xy: tuple[int, int]) -> np.ndarray:
    image = np.zeros((h, w, 3), np.uint8)
    image[xy[1] - 1 : xy[1] + 2, xy[0] - 1 : xy[0] + 2] = 255
    return image


def _back_mapped_dot(image: np.ndarray, M: np.ndarray, side: int) -> np.ndarray:
    crop = warp_to_tensor(image, M, side)[..., 0].astype(float)
    v, u = np.unravel_index(np.argmax(crop), crop.shape)
    w = crop[v - 2 : v + 3, u - 2 : u + 3]
    du = (w.sum(0) * np.arange(-2, 3)).sum() / w.sum()
    dv = (w.sum(1) * np.arange(-2, 3)).sum() / w.sum()
    return tensor_to_image(M, np.array([u + du + 0.5, v + dv + 0.5]))  # centre convention -> corner units


def test_roi_warp_and_back_mapping_round_trip():
    image = _dot_image(480, 640, (300, 200))
    roi = Roi(320.0, 240.0, 300.0, 0.7)
    back = _back_mapped_dot(image, image_from_roi(roi, 256), 256)
    np.testing.assert_allclose(back, [300.0, 200.0], atol=0.6)


def test_letterbox_warp_and_back_mapping_round_trip():
    image = _dot_image(960, 720, (600, 150))
    back = _back_mapped_dot(image, image_from_letterbox(720, 960, 224), 224)
    np.testing.assert_allclose(back, [600.0, 150.0], atol=2.5)  # 4.3 px per tensor pixel


def test_letterbox_centres_the_image():
    M = image_from_letterbox(720, 960, 224)  # scale 224/960: 168 px wide, 28 px bars left and right
    corners = tensor_to_image(M, np.array([[28.0, 0.0], [196.0, 224.0]]))
    np.testing.assert_allclose(corners, [[-0.5, -0.5], [719.5, 959.5]], atol=1e-9)


def test_apply_affine_keeps_leading_shape():
    M = np.array([[2.0, 0.0, 1.0], [0.0, 3.0, -1.0]])
    out = apply_affine(M, np.ones((4, 5, 2)))
    assert out.shape == (4, 5, 2)
    np.testing.assert_allclose(out[0, 0], [3.0, 2.0])
