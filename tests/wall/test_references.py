"""Reference points per frame, marker corners, ArUco detection on a rendered wall."""

from __future__ import annotations

import numpy as np
import pytest
from wall_helpers import MARKERS

from pipeline.errors import ConfigError
from pipeline.synth import look_at_wall, make_wall_texture, render_view, tilted_plane
from pipeline.wall import MarkerDetector, WallConfig, apply_homography, marker_corners_uv
from pipeline.wall._config import CharucoConfig, MarkerConfig, MarkersConfig
from pipeline.wall._references import CharucoDetector, charuco_corners_uv, point_references, resolve_frame

TIMES = [k / 25 for k in range(100)]


def test_resolve_frame_by_index_and_time():
    assert resolve_frame(7, TIMES) == 7
    assert resolve_frame("1.51s", TIMES) == 38  # 1.52 s is the nearest frame
    assert resolve_frame("0s", TIMES) == 0 and resolve_frame("99s", TIMES) == 99
    with pytest.raises(ConfigError, match="outside the clip"):
        resolve_frame(100, TIMES)


def test_point_references_group_by_frame():
    config = WallConfig(
        type="planar", grid={"preset": "moonboard"},
        references={"points": [
            {"hole": "B2", "offset_uv_m": [0.0, -0.1], "pixels": {0: [1, 2], "1s": [3, 4]}},
            {"wall_uv_m": [1.0, 1.0], "pixels": {25: [5, 6]}},
        ]},
    )  # fmt: skip
    refs = point_references(config, TIMES)
    assert sorted(refs) == [0, 25]
    px, uv = refs[25]
    assert px.shape == (2, 2) and uv == pytest.approx(np.array([[0.2, 0.1], [1.0, 1.0]]))


def test_marker_corners_in_aruco_order():
    corners = marker_corners_uv(MarkerConfig(id=0, size_m=0.2, centre_uv_m=(1.0, 2.0)))
    assert corners == pytest.approx(np.array([[0.9, 2.1], [1.1, 2.1], [1.1, 1.9], [0.9, 1.9]]))
    turned = marker_corners_uv(MarkerConfig(id=0, size_m=0.2, centre_uv_m=(0, 0), rotation_deg=90))
    assert turned[0] == pytest.approx([-0.1, -0.1])


def test_markers_detected_at_their_true_pixels():
    texture = make_wall_texture(4.0, 3.2, ppm=150, seed=1, markers=MARKERS)
    camera = look_at_wall([2.0, 1.6, 3.5], yaw_deg=5, pitch_deg=0, f_px=420, size=(480, 360))
    px, uv = MarkerDetector(MarkersConfig(items=MARKERS))(render_view(texture, camera))
    assert px.shape == uv.shape and len(px) >= 16  # at least 4 of the 5 markers, 4 corners each
    assert np.abs(px - apply_homography(camera.image_H_plane(tilted_plane(0.0)), uv)).max() < 0.5


def test_no_markers_found_is_empty():
    px, uv = MarkerDetector(MarkersConfig(items=MARKERS))(np.full((120, 160, 3), 128, np.uint8))
    assert px.shape == (0, 2) and uv.shape == (0, 2)


CHARUCO = CharucoConfig(squares=(5, 4), square_m=0.2, marker_m=0.15, top_left_uv_m=(1.0, 2.4))


def test_charuco_corners_on_the_wall():
    uv = charuco_corners_uv(CHARUCO)
    assert uv.shape == (12, 2)
    assert uv[0] == pytest.approx([1.2, 2.2]) and uv[-1] == pytest.approx([1.8, 1.8])  # top-left inner, bottom-right


def test_charuco_detected_at_true_pixels():
    texture = make_wall_texture(4.0, 3.2, ppm=150, seed=3, charuco=CHARUCO)
    camera = look_at_wall([2.0, 1.6, 3.5], yaw_deg=10, pitch_deg=5, f_px=420, size=(480, 360))
    px, uv = CharucoDetector(CHARUCO)(render_view(texture, camera))
    assert len(px) == 12
    assert np.abs(px - apply_homography(camera.image_H_plane(tilted_plane(0.0)), uv)).max() < 0.5
    assert CharucoDetector(CHARUCO)(np.full((100, 100), 128, np.uint8))[0].shape == (0, 2)


def test_charuco_config_is_checked():
    with pytest.raises(ValueError, match="marker_m < square_m"):
        CharucoConfig(squares=(5, 4), square_m=0.1, marker_m=0.2, top_left_uv_m=(0, 0))
