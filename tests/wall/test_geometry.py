"""Wall-plane coordinates <-> the gravity-aligned wall frame, normals, grid holes."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.errors import ConfigError
from pipeline.wall import WallConfig, grid_holes, hole_uv, plane_to_world, wall_normal, world_to_plane


@pytest.mark.parametrize("tilt", [0.0, 25.0, 40.0, -5.0])
def test_plane_round_trip_and_normal(tilt):
    uv = np.random.default_rng(0).uniform(-2, 4, (20, 2))
    xyz = plane_to_world(uv, tilt)
    assert xyz.shape == (20, 3)
    assert world_to_plane(xyz, tilt) == pytest.approx(uv)
    n = wall_normal(tilt)
    assert np.linalg.norm(n) == pytest.approx(1.0) and xyz @ n == pytest.approx(np.zeros(20), abs=1e-12)
    assert np.linalg.norm(xyz, axis=1) == pytest.approx(np.linalg.norm(uv, axis=1))  # an isometry


def test_overhang_leans_towards_the_climber():
    top = plane_to_world(np.array([[0.0, 1.0]]), 40.0)[0]
    assert top[2] > 0 and top[1] == pytest.approx(np.cos(np.radians(40)))
    assert wall_normal(40.0)[1] < 0  # the overhang's surface faces down and out


def test_shapes_are_checked():
    with pytest.raises(ValueError, match=r"\(N, 2\)"):
        plane_to_world(np.zeros(3), 0.0)
    with pytest.raises(ValueError, match=r"\(N, 3\)"):
        world_to_plane(np.zeros((2, 2)), 0.0)


def test_moonboard_holes():
    grid = WallConfig(grid={"preset": "moonboard"}).grid
    assert hole_uv(grid, "A1") == pytest.approx([0, 0])
    assert hole_uv(grid, "k18") == pytest.approx([2.0, 3.4])
    names, uv = grid_holes(grid)
    assert len(names) == 198 and uv.shape == (198, 2) and names[17] == "A18"


@pytest.mark.parametrize("name", ["L1", "A19", "A0", "AA1", "18A"])
def test_unknown_hole_is_a_config_error(name):
    with pytest.raises(ConfigError, match="not on the grid"):
        hole_uv(WallConfig(grid={}).grid, name)
