"""Rendering: the truth lands on the rendered pixels, renders are byte-identical, files have the documented shapes."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import av
import cv2
import numpy as np
import pytest
from synth_scenes import small_scene

from pipeline.synth import build_world, render_scene
from pipeline.synth._figure import make_figure
from pipeline.synth._render import make_renderer, render_frame

ARRAYS = ("t", "q", "K", "camera_R_world", "camera_t_world", "landmarks_W", "landmarks_px", "contacts_px",
          "holds_W", "holds_px", "panel_corners_px", "in_contact", "contact_hold", "com_W")  # fmt: skip


def _masks(scene, k: int):
    """Body and hold masks of frame k (differences between renders with and without them) + the truth arrays."""
    world = build_world(scene)
    figure = make_figure(world.body, scene.appearance)
    cam = world.cameras[k]
    r = make_renderer(world.look, figure, scene.render, cam.K, cam.dist, cam.size)
    bare = make_renderer(dataclasses.replace(world.look, holds=()), None, scene.render, cam.K, cam.dist, cam.size)
    full, wall = render_frame(r, cam, [world.motion.q[k]], None), render_frame(r, cam, [], None)
    no_holds = render_frame(bare, cam, [], None)
    body = np.abs(full.astype(int) - wall).max(axis=2) > 0
    holds = np.abs(wall.astype(int) - no_holds).max(axis=2) > 0
    return full, body, holds


def _distance_to(mask: np.ndarray, px: np.ndarray) -> np.ndarray:
    """Pixel distance from each point (N, 2) to the nearest pixel of ``mask``; NaN for points off the image."""
    dist = cv2.distanceTransform((~mask).astype(np.uint8), cv2.DIST_L2, 5)
    h, w = mask.shape
    out = np.full(len(px), np.nan)
    for n, (x, y) in enumerate(px):
        if np.isfinite(x) and 0 <= round(x) < w and 0 <= round(y) < h:
            out[n] = dist[round(y), round(x)]
    return out


@pytest.mark.parametrize(
    "overrides",
    [{}, {"camera": {"motion": "pan", "position_m": [1.0, 1.0, 3.5], "distortion": [-0.2, 0.05, 0, 0, 0],
                     "shake": {"rotation_deg": 0.5}}, "render": {"supersample": 2, "noise_sigma": 0.0}}],
    ids=["static", "pan_distorted"],
)  # fmt: skip
def test_truth_projections_land_on_the_rendered_body_and_holds(tmp_path: Path, overrides):
    scene = small_scene(**overrides)
    render_scene(scene, tmp_path)
    truth = np.load(tmp_path / "truth.npz", allow_pickle=False)
    worst_body, worst_hold = 0.0, 0.0
    for k in (0, 5):
        _, body, holds = _masks(scene, k)
        points = np.concatenate([truth["landmarks_px"][k], truth["contacts_px"][k]])
        d_body = _distance_to(body, points)
        assert np.isfinite(d_body).sum() >= 20, "the climber should be in view"
        worst_body = max(worst_body, np.nanmax(d_body))
        d_hold = _distance_to(holds, truth["holds_px"][k])
        d_hold = d_hold[(_distance_to(body, truth["holds_px"][k]) > 3) & np.isfinite(d_hold)]  # not behind the body
        assert len(d_hold) >= 4, "some holds should be in view"
        worst_hold = max(worst_hold, d_hold.max())
    assert worst_body <= 1.5, f"a landmark projects {worst_body:.2f} px off the rendered body"
    assert worst_hold <= 1.0, f"a hold projects {worst_hold:.2f} px off its rendered hold"


def test_clip_pixels_are_the_rendered_frames(tmp_path: Path, scene):
    render_scene(scene, tmp_path)
    full, _, _ = _masks(small_scene(render={"noise_sigma": 0.0}), 3)
    with av.open(str(tmp_path / "clip.mp4")) as container:
        frames = [f.to_ndarray(format="bgr24") for f in container.decode(video=0)]
    assert len(frames) == 6 and frames[3].shape == (180, 320, 3)
    assert np.abs(frames[3].astype(int) - full).mean() < 4.0


def test_same_seed_gives_byte_identical_files_and_another_seed_does_not(tmp_path: Path, scene):
    a, b, c = (render_scene(s, tmp_path / n) for s, n in ((scene, "a"), (scene, "b"), (small_scene(seed=6), "c")))
    for name in ("clip.mp4", "truth.npz", "truth.json"):
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes(), name
    assert (tmp_path / "a" / "clip.mp4").read_bytes() != (tmp_path / "c" / "clip.mp4").read_bytes()
    assert a.n_frames == b.n_frames == c.n_frames == 6


def test_truth_files_have_the_documented_shapes(tmp_path: Path, scene):
    render_scene(scene, tmp_path)
    truth = np.load(tmp_path / "truth.npz", allow_pickle=False)
    meta = json.loads((tmp_path / "truth.json").read_text())
    n, n_l, n_h = meta["n_frames"], len(meta["landmarks"]), len(meta["holds"])
    assert set(ARRAYS) <= set(truth.files)
    assert truth["q"].shape == (n, 63) and truth["landmarks_px"].shape == (n, n_l, 2) and n_l == 21
    assert truth["holds_px"].shape == (n, n_h, 2) and truth["contacts_px"].shape == (n, 4, 2)
    assert truth["image_H_wall"].shape == (n, 3, 3) and meta["limbs"] == ["RF", "LF", "RH", "LH"]
    assert truth["landmarks_visible"].shape == (n, n_l) and truth["contacts_visible"].shape == (n, 4)
    assert truth["landmarks_visible"].dtype == bool and 0.5 < truth["contacts_visible"].mean() <= 1.0
    uv = np.column_stack([truth["panel_corners_uv"], np.ones(len(truth["panel_corners_uv"]))])
    mapped = uv @ truth["image_H_wall"][2].T
    np.testing.assert_allclose(mapped[:, :2] / mapped[:, 2:], truth["panel_corners_px"][2], atol=1e-6)


def test_non_planar_wall_and_photo_sweep(tmp_path: Path):
    scene = small_scene(wall={"shape": "dihedral", "fold_deg": 25}, sweep={"views": 3, "width": 160, "height": 120})
    result = render_scene(scene, tmp_path)
    truth = np.load(tmp_path / "truth.npz", allow_pickle=False)
    assert "image_H_wall" not in truth.files and truth["wall_grid_W"].shape[1] == 3
    assert len(result.sweep) == 3 and cv2.imread(str(result.sweep[0])).shape == (120, 160, 3)
    sweep = np.load(tmp_path / "sweep" / "sweep.npz", allow_pickle=False)
    assert sweep["camera_R_world"].shape == (3, 3, 3)
