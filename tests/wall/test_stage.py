"""The wall stage on synthetic clips with exact truth: static camera, hand-held pan, lost tracking, fallback."""

from __future__ import annotations

import json

import numpy as np
from wall_helpers import exact_pixels, run_wall, wall_errors_m

from pipeline.wall import WallConfig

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


def test_panning_camera_drift_within_3cm(pan_clip, tmp_path):
    uv = np.array([[1.0, 0.8], [3.0, 0.9], [1.2, 3.0], [3.2, 2.8]])  # references in frame 0 only
    config = _points_config(uv, exact_pixels(pan_clip.cameras[0], uv), tracking=FAST_TRACKING)
    out, model = run_wall(config, pan_clip.path, tmp_path)
    errors = wall_errors_m(model, pan_clip)
    assert model.mapped.all()
    assert np.nanmax(errors) <= 0.03, f"drift {np.nanmax(errors) * 100:.2f} cm at frame {np.nanargmax(errors)}"
    with np.load(out / "mapping.npz", allow_pickle=False) as npz:
        assert npz["wall_H_image"].shape == (250, 3, 3) and npz["inliers"].shape == (250,)
        assert (npz["anchor_frame"] == 0).all() and (npz["inliers"][1:] >= 25).all()


def test_reanchoring_bounds_drift(pan_clip, tmp_path):
    """References at both ends: every frame uses the nearer one, so errors stay at anchor level."""
    uv0 = np.array([[1.0, 0.8], [3.0, 0.9], [1.2, 3.0], [3.2, 2.8]])
    uv1 = uv0 + np.array([3.5, 0.0])
    points = [
        {"wall_uv_m": list(u), "pixels": {0: list(p)}}
        for u, p in zip(uv0, exact_pixels(pan_clip.cameras[0], uv0), strict=True)
    ]
    points += [
        {"wall_uv_m": list(u), "pixels": {"9.96s": list(p)}}
        for u, p in zip(uv1, exact_pixels(pan_clip.cameras[249], uv1), strict=True)
    ]
    config = WallConfig(type="planar", references={"points": points}, tracking=FAST_TRACKING)
    _, model = run_wall(config, pan_clip.path, tmp_path)
    errors = wall_errors_m(model, pan_clip)
    with np.load(tmp_path / "wall" / "mapping.npz") as npz:
        anchors = npz["anchor_frame"]
    assert set(anchors) == {0, 249} and anchors[0] == 0 and anchors[-1] == 249
    assert np.nanmax(errors) <= 0.03 and errors[0] < 1e-3 and errors[-1] < 1e-3
