"""The wall model: map_points, its errors, and load_wall's checks."""

from __future__ import annotations

import json

import numpy as np
import pytest

from pipeline.cache import Artefact
from pipeline.errors import ArtefactError
from pipeline.wall import WallModel, apply_homography, load_wall, map_points, plane_to_world


def _model(tilt: float = 40.0) -> WallModel:
    H = np.array([[0.01, 0.0, -1.0], [0.0, -0.01, 3.0], [0.0, 0.0, 1.0]])
    wall_H = np.stack([H, np.full((3, 3), np.nan)])
    return WallModel(
        "planar", False, tilt, wall_H, np.array([True, False]), np.array([0.2, np.nan]), np.array([4, 0]),
        np.array([0.0, 0.04]), {},
    )  # fmt: skip


def test_map_points_onto_the_tilted_plane():
    model = _model()
    pixels = np.array([[100.0, 300.0], [250.0, 20.0], [np.nan, 5.0]])
    points = map_points(model, 0, pixels)
    assert points.mapped and not points.approximate and points.xyz.shape == (3, 3)
    expected = plane_to_world(apply_homography(model.wall_H_image[0], pixels[:2]), 40.0)
    assert points.xyz[:2] == pytest.approx(expected)
    assert points.xyz[:2] @ model.normal == pytest.approx([0.0, 0.0], abs=1e-12)
    assert np.isnan(points.xyz[2]).all()
    assert model.map_points(0, pixels[:1]).xyz == pytest.approx(points.xyz[:1])


def test_unmapped_frame_gives_nan_and_flag():
    points = map_points(_model(), 1, np.zeros((4, 2)))
    assert not points.mapped and points.xyz.shape == (4, 3) and np.isnan(points.xyz).all()


def test_map_points_errors():
    with pytest.raises(IndexError, match="outside"):
        map_points(_model(), 2, np.zeros((1, 2)))
    with pytest.raises(ValueError, match="pixels"):
        map_points(_model(), 0, np.zeros(2))


def test_load_wall_rejects_other_formats(tmp_path):
    (tmp_path / "wall.json").write_text(json.dumps({"format": "other/9", "type": "planar"}))
    with pytest.raises(ArtefactError, match="format"):
        load_wall(Artefact("wall", "k", tmp_path))
    (tmp_path / "wall.json").unlink()
    with pytest.raises(ArtefactError, match=r"wall\.json"):
        load_wall(Artefact("wall", "k", tmp_path))
