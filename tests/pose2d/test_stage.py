"""The pose2d stage end to end on a tiny clip written here: an empty scene gives detected=False."""

from __future__ import annotations

import json
from fractions import Fraction
from pathlib import Path

import av
import numpy as np
import pytest

from pipeline.cache import Artefact
from pipeline.errors import ArtefactError
from pipeline.pose2d import POSE2D_JSON, POSE2D_NPZ, Pose2dConfig, load_pose2d, model_hashes, run_stage
from pipeline.video import VideoConfig
from pipeline.video import run_stage as run_video


def _empty_scene_clip(path: Path, n: int = 8, size=(160, 120)) -> Path:
    """A textured wall with nobody on it: a smooth gradient plus fixed-seed noise."""
    w, h = size
    rng = np.random.default_rng(7)
    base = np.linspace(40, 200, w, dtype=np.float32)[None, :, None] * np.ones((h, 1, 3), np.float32)
    with av.open(str(path), "w") as container:
        stream = container.add_stream("libx264", rate=Fraction(25))
        stream.width, stream.height, stream.pix_fmt = w, h, "yuv420p"
        for _ in range(n):
            image = np.clip(base + rng.normal(0, 12, base.shape), 0, 255).astype(np.uint8)
            container.mux(stream.encode(av.VideoFrame.from_ndarray(image, format="rgb24")))
        container.mux(stream.encode())
    return path


@pytest.fixture(scope="module")
def empty_run(tmp_path_factory):
    root = tmp_path_factory.mktemp("pose2d")
    clip = _empty_scene_clip(root / "empty.mp4")
    (root / "video").mkdir()
    run_video(VideoConfig(), inputs={"clip": Artefact("source:clip", "c", clip)}, out=root / "video")
    (root / "pose2d").mkdir()
    cfg = Pose2dConfig(select_window_s=0.2)
    run_stage(cfg, inputs={"video": Artefact("video", "v", root / "video")}, out=root / "pose2d")
    return Artefact("pose2d", "p", root / "pose2d")


def test_empty_scene_is_not_detected(empty_run):
    pose = load_pose2d(empty_run)
    assert pose.frames == 8 and (pose.width, pose.height) == (160, 120)
    assert not pose.detected.any()
    assert np.isnan(pose.landmarks[..., :2]).all() and (pose.landmarks[..., 2] == 0).all()
    assert np.isnan(pose.limbs[..., :2]).all() and np.isnan(pose.roi).all()
    assert not pose.visible.any()
    np.testing.assert_allclose(np.diff(pose.t), 1 / 25, atol=1e-6)


def test_summary_names_models_and_rate(empty_run):
    summary = json.loads(empty_run.file(POSE2D_JSON).read_text())
    assert summary["frames"] == 8 and summary["detected_frames"] == 0 and summary["detection_rate"] == 0.0
    assert summary["models"] == model_hashes()
    assert summary["limb_order"] == ["RF", "LF", "RH", "LH"]


def test_npz_has_no_pickles(empty_run):
    with np.load(empty_run.file(POSE2D_NPZ), allow_pickle=False) as data:
        assert all(data[k].dtype != object for k in data.files)


def test_load_rejects_missing_and_misshapen(tmp_path, empty_run):
    with pytest.raises(ArtefactError, match=r"no file 'pose2d\.npz'"):
        load_pose2d(Artefact("pose2d", "x", tmp_path))
    with np.load(empty_run.file(POSE2D_NPZ), allow_pickle=False) as data:
        arrays = {k: data[k] for k in data.files}
    arrays["limbs"] = arrays["limbs"][:, :3]
    np.savez(tmp_path / POSE2D_NPZ, **arrays)
    with pytest.raises(ArtefactError, match="'limbs' has shape"):
        load_pose2d(Artefact("pose2d", "x", tmp_path))


def test_runs_through_the_stage_framework(tmp_path):
    from pipeline.cache import StageSpec
    from pipeline.config import PipelineConfig
    from pipeline.runner import create_run_folder, run_stages
    from pipeline.stages import stage_named

    stages = (
        stage_named("video"),
        StageSpec("pose2d", inputs=("video",), sections=("pose2d",), version="t", run=run_stage),
    )
    clip = _empty_scene_clip(tmp_path / "wall.mp4", n=5)
    run = create_run_folder(tmp_path / "run", PipelineConfig(), {"clip": clip})
    outcomes, blocked = run_stages(run, stages=stages)
    assert not blocked and [(o.name, o.action) for o in outcomes] == [("video", "computed"), ("pose2d", "computed")]
    pose = load_pose2d(Artefact("pose2d", outcomes[1].key, tmp_path / "run" / "pose2d"))
    assert pose.frames == 5 and not pose.detected.any()
    again, _ = run_stages(run, stages=stages)
    assert [o.action for o in again] == ["cached", "cached"]
