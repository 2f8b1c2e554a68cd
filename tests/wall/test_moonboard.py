"""The real MoonBoard clip: a homography from 5 hand-typed grid points re-projects the other holes within 3 px."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest
from wall_helpers import run_wall

from pipeline.config import load_yaml
from pipeline.wall import WallConfig, apply_homography, hole_uv, map_points

ROOT = Path(__file__).resolve().parents[2]
CLIP = ROOT.parent / "shared" / "data" / "clips" / "moonboard_bluebird.mp4"
WALL_YAML = ROOT / "fixtures" / "walls" / "moonboard_bluebird.yaml"
HOLES_CSV = ROOT / "fixtures" / "walls" / "moonboard_bluebird_holes.csv"

pytestmark = pytest.mark.skipif(not CLIP.is_file(), reason="../shared/data/clips/moonboard_bluebird.mp4 is absent")


def _held_out(config: WallConfig) -> tuple[list[str], np.ndarray, np.ndarray]:
    typed = {p.hole for p in config.references.points}
    rows = [r for r in csv.DictReader(HOLES_CSV.open()) if r["hole"] not in typed]
    offset = np.asarray(config.references.points[0].offset_uv_m)
    uv = np.array([hole_uv(config.grid, r["hole"]) + offset for r in rows])
    return [r["hole"] for r in rows], uv, np.array([[float(r["x_px"]), float(r["y_px"])] for r in rows])


def test_moonboard_grid_reprojects_within_3px(tmp_path):
    config = load_yaml(WALL_YAML, WallConfig)
    out, model = run_wall(config, CLIP, tmp_path)
    names, uv, pixels = _held_out(config)
    assert len(names) >= 100
    errors = np.linalg.norm(apply_homography(np.linalg.inv(model.wall_H_image[0]), uv) - pixels, axis=1)
    assert errors.max() <= 3.0, f"worst hole {names[int(errors.argmax())]}: {errors.max():.2f} px"
    assert model.mapped.all() and np.allclose(model.wall_H_image, model.wall_H_image[0])
    meta = json.loads((out / "wall.json").read_text())
    assert meta["plane"]["tilt_deg"] == 40 and len(meta["holds"]) == 198


def test_moonboard_holes_land_on_the_tilted_plane(tmp_path):
    config = load_yaml(WALL_YAML, WallConfig)
    _, model = run_wall(config, CLIP, tmp_path)
    _, uv, pixels = _held_out(config)
    xyz = map_points(model, 100, pixels).xyz
    assert np.allclose(xyz @ model.normal, 0.0, atol=1e-9)  # on the plane through the origin
    assert np.abs(xyz[:, :2] - uv * [1, np.cos(np.radians(40))]).max() < 0.03  # within 3 cm of the grid
