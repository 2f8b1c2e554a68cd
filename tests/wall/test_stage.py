"""The wall stage on synthetic clips with exact truth: static camera, hand-held pan, lost tracking, fallback."""

from __future__ import annotations

import json

import numpy as np
import pytest
from wall_helpers import SIZE, exact_pixels, run_wall, wall_errors_m, write_clip

from pipeline.body._config import ClimberConfig
from pipeline.errors import ConfigError, EstimationError
from pipeline.synth import look_at_wall, make_wall_texture, render_view
from pipeline.wall import WallConfig, WallModel, fit_homography, map_points, plane_to_world
from pipeline.wall._chain import Track
from pipeline.wall._config import CharucoConfig
from pipeline.wall._solve import solve_moving

FAST_TRACKING = {"camera": "moving", "max_features": 800}


def _points_config(uv: np.ndarray, pixels: np.ndarray, frame: int = 0, **kwargs) -> WallConfig:
    points = [{"wall_uv_m": list(u), "pixels": {frame: list(p)}} for u, p in zip(uv, pixels, strict=True)]
    return WallConfig(type="planar", references={"points": points}, **kwargs)


def test_static_camera_markers_map_wall_within_1cm(static_clip, tmp_path):
    config = WallConfig(type="planar", references={"markers": {"items": [m.model_dump() for m in static_clip.markers]}})
    out, model = run_wall(config, static_clip.path, tmp_path)
    errors = wall_errors_m(model, static_clip)
    assert model.mapped.all() and not model.approximate
    assert np.nanmax(errors) < 0.01, f"max wall error {np.nanmax(errors) * 100:.2f} cm"
    meta = json.loads((out / "wall.json").read_text())
    assert meta["type"] == "planar" and meta["mapped_frames"] == 50 and len(meta["per_frame"]) == 50
    assert meta["quality"]["reprojection_error_px_max"] < 1.0
    assert len(meta["reference_frames"]) == 50  # markers found in every frame, pooled into one fit


@pytest.fixture(scope="module")
def pan_run(pan_clip, tmp_path_factory):
    """The stage on the pan with references (4 points) in frame 0 only."""
    uv = np.array([[1.0, 0.8], [3.0, 0.9], [1.2, 3.0], [3.2, 2.8]])
    config = _points_config(uv, exact_pixels(pan_clip.cameras[0], uv), tracking=FAST_TRACKING)
    return run_wall(config, pan_clip.path, tmp_path_factory.mktemp("pan_run"))


def test_panning_camera_drift_within_3cm(pan_clip, pan_run):
    out, model = pan_run
    errors = wall_errors_m(model, pan_clip)
    assert model.mapped.all()
    assert np.nanmax(errors) <= 0.03, f"drift {np.nanmax(errors) * 100:.2f} cm at frame {np.nanargmax(errors)}"
    with np.load(out / "mapping.npz", allow_pickle=False) as npz:
        assert npz["wall_H_image"].shape == (250, 3, 3) and npz["inliers"].shape == (250,)
        assert (npz["anchor_frame"] == 0).all() and (npz["inliers"][1:] >= 25).all()
        assert (npz["segment"] == 0).all() and npz["root_H_image"][0] == pytest.approx(np.eye(3))


def test_reanchoring_bounds_drift(pan_clip, pan_run):
    """References at both ends: every frame uses the nearer one, so errors stay at anchor level."""
    with np.load(pan_run[0] / "mapping.npz", allow_pickle=False) as npz:
        track = Track(npz["root_H_image"], npz["segment"], np.arange(250), npz["inliers"], npz["tracking_rmse_px"])
    uv = np.array([[1.0, 0.8], [3.0, 0.9], [1.2, 3.0], [3.2, 2.8]])
    wall_uv = {0: uv, 249: uv + np.array([3.5, 0.0])}
    ends = {t: fit_homography(exact_pixels(pan_clip.cameras[t], wall_uv[t]), wall_uv[t]) for t in (0, 249)}
    mapping = solve_moving(track, ends)
    model = WallModel("planar", False, 0.0, mapping.wall_H_image, mapping.mapped, mapping.reprojection_error_px,
                      mapping.inliers, np.arange(250) / 25, {})  # fmt: skip
    errors = wall_errors_m(model, pan_clip)
    assert set(mapping.anchor_frame) == {0, 249}
    assert (mapping.anchor_frame[:100] == 0).all() and (mapping.anchor_frame[150:] == 249).all()
    assert np.nanmax(errors) <= 0.03 and errors[0] < 1e-3 and errors[-1] < 1e-3


def _cut_clip(path):
    """20 frames of one wall, then a cut to an unrelated wall: tracking is lost at frame 20."""
    camera = look_at_wall([2.0, 1.5, 4.0], yaw_deg=0, pitch_deg=0, f_px=420, size=SIZE)
    views = [render_view(make_wall_texture(4.0, 3.0, ppm=150, seed=s), camera) for s in (3, 4)]
    write_clip(path, [views[k >= 20] for k in range(40)])
    return camera


def test_lost_tracking_is_flagged_unmapped_not_guessed(tmp_path):
    camera = _cut_clip(tmp_path / "cut.mp4")
    uv = np.array([[1.0, 0.8], [3.0, 0.9], [1.2, 2.6], [3.2, 2.5]])
    config = _points_config(uv, exact_pixels(camera, uv), tracking=FAST_TRACKING)
    out, model = run_wall(config, tmp_path / "cut.mp4", tmp_path)
    assert model.mapped[:20].all() and not model.mapped[20:].any()
    assert np.isnan(model.wall_H_image[20:]).all()
    meta = json.loads((out / "wall.json").read_text())
    assert meta["unmapped_frames"] == list(range(20, 40))
    assert "no usable reference frame" in meta["per_frame"][25]["unmapped_reason"]
    points = map_points(model, 25, np.array([[10.0, 20.0]]))
    assert not points.mapped and np.isnan(points.xyz).all()
    assert map_points(model, 5, exact_pixels(camera, uv)).xyz == pytest.approx(plane_to_world(uv, 0.0), abs=0.01)


def test_fronto_parallel_fallback_is_flagged_approximate(static_clip, tmp_path):
    config = WallConfig(type="fronto_parallel", fronto_parallel={"climber_height_px": 175.0})
    out, model = run_wall(config, static_clip.path, tmp_path, ClimberConfig(height_m=1.75))
    meta = json.loads((out / "wall.json").read_text())
    assert model.approximate and meta["approximate"] and "APPROXIMATE" in meta["note"]
    w, h = SIZE
    feet, head = map_points(model, 0, np.array([[w / 2, h - 0.5], [w / 2, h - 175.5]])).xyz
    assert head - feet == pytest.approx([0.0, 1.75, 0.0])  # 175 px = the climber's 1.75 m
    assert map_points(model, 0, np.zeros((1, 2))).approximate


def test_fronto_parallel_without_scale_is_a_config_error(static_clip, tmp_path):
    with pytest.raises(ConfigError, match="climber_height_px"):
        run_wall(WallConfig(type="fronto_parallel"), static_clip.path, tmp_path)


def test_bad_references_raise_estimation_error(static_clip, tmp_path):
    uv = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [3.0, 0.0]])  # collinear
    with pytest.raises(EstimationError, match="collinear"):
        run_wall(_points_config(uv, uv * 100 + 5), static_clip.path, tmp_path)


def test_sfm_of_a_static_clip_fails_clearly(static_clip, tmp_path):
    """SfM needs viewpoints that differ: from one tripod position there is nothing to reconstruct."""
    with pytest.raises(EstimationError, match="SfM registered fewer than 3 photos"):
        run_wall(WallConfig(type="sfm", sfm={"every_n_frames": 10}), static_clip.path, tmp_path)


def test_static_camera_charuco_board(tmp_path):
    """A 1 x 0.8 m ChArUco board alone ties a static camera to the wall: within 1 cm up to 0.3 m around it."""
    board = {"squares": [5, 4], "square_m": 0.2, "marker_m": 0.15, "top_left_uv_m": [1.0, 2.4]}
    camera = look_at_wall([2.0, 1.6, 3.5], yaw_deg=10, pitch_deg=5, f_px=420, size=SIZE)
    texture = make_wall_texture(4.0, 3.2, ppm=150, seed=3, charuco=CharucoConfig(**board))
    write_clip(tmp_path / "c.mp4", [render_view(texture, camera)] * 10)
    _, model = run_wall(WallConfig(type="planar", references={"charuco": board}), tmp_path / "c.mp4", tmp_path)
    uv = np.stack(np.meshgrid(np.linspace(0.7, 2.3, 9), np.linspace(1.3, 2.7, 9)), -1).reshape(-1, 2)  # board ± 0.3 m
    xyz = map_points(model, 5, exact_pixels(camera, uv)).xyz
    assert model.mapped.all() and np.abs(xyz[:, :2] - uv).max() < 0.01 and np.abs(xyz[:, 2]).max() < 1e-9
