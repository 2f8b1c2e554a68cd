"""The wall stage on the synthetic-world renderer's scenes (fixtures/scenes, exact truth, a climber in view)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from wall_helpers import run_wall

from pipeline.config import load_yaml
from pipeline.wall import WallConfig, apply_homography, map_points

ROOT = Path(__file__).resolve().parents[2]
SCENES = ROOT / "fixtures" / "scenes"


def _truth(scene: str) -> dict[str, np.ndarray]:
    path = SCENES / scene / "truth.npz"
    if not path.is_file():
        pytest.skip(f"{path} is absent (re-create it with scripts/render_fixtures.py)")
    with np.load(path, allow_pickle=False) as npz:
        return {k: npz[k] for k in npz.files}


def _visible_grid(truth: dict, frame: int, size: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    """Wall-grid points (G, 3) W seen in ``frame`` and their exact pixels (G, 2)."""
    px = apply_homography(truth["image_H_wall"][frame], truth["wall_grid_uv"])
    inside = np.all((px >= 0) & (px <= np.array(size) - 1), axis=1)
    return truth["wall_grid_W"][inside], px[inside]


def test_static_vertical_panel_corners_and_markers_within_1cm(tmp_path):
    truth = _truth("static_vertical")
    config = load_yaml(ROOT / "fixtures" / "demo" / "wall.yaml", WallConfig)
    _, model = run_wall(config, SCENES / "static_vertical" / "clip.mp4", tmp_path)
    assert model.mapped.all()
    for frame in (0, 74):
        xyz_true, px = _visible_grid(truth, frame, (640, 360))
        error = np.linalg.norm(map_points(model, frame, px).xyz - xyz_true, axis=1)
        assert len(px) > 500 and error.max() < 0.01, f"frame {frame}: {error.max() * 100:.2f} cm"


def _overhang_config(*, corners: bool) -> WallConfig:
    scene = yaml.safe_load((SCENES / "overhang.yaml").read_text())
    points = []
    if corners:  # the thesis's references: panel corners, clicked exactly (pixels of frame 0 from the truth)
        truth = _truth("overhang")
        points = [
            {"wall_uv_m": uv.tolist(), "pixels": {0: px.tolist()}}
            for uv, px in zip(truth["panel_corners_uv"], truth["panel_corners_px"][0], strict=True)
            if np.all((px >= 0) & (px <= [639, 359]))
        ]
    return WallConfig(
        type="planar", plane={"tilt_deg": scene["wall"]["tilt_deg"]},
        references={"points": points, "markers": {"items": scene["wall"]["markers"]["items"]}},
    )  # fmt: skip


@pytest.mark.parametrize(("corners", "max_cm", "median_cm"), [(True, 1.5, 0.3), (False, 5.0, 1.0)])
def test_overhang_on_the_tilted_plane(tmp_path, corners, max_cm, median_cm):
    """Panel corners + markers: ~1 cm at the far image corner. Markers alone (two 20 px ones in view) are weaker."""
    truth = _truth("overhang")
    _, model = run_wall(_overhang_config(corners=corners), SCENES / "overhang" / "clip.mp4", tmp_path)
    xyz_true, px = _visible_grid(truth, 0, (640, 360))
    error = np.linalg.norm(map_points(model, 0, px).xyz - xyz_true, axis=1) * 100
    assert model.mapped.all() and error.max() < max_cm and np.median(error) < median_cm, f"{error.max():.2f} cm"
