"""``climbtime render``: a tiny scene end to end, asserting on the files it writes; a bad scene fails clearly."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from typer.testing import CliRunner

from pipeline.cli import app

runner = CliRunner()

SCENE = """name: tiny
seed: 2
holds: {extra: 5}
motion: {source: test, duration_s: 0.16}
video: {width: 160, height: 96, fps: 25, preset: ultrafast}
sweep: {views: 2, width: 96, height: 64}
"""


def test_render_writes_clip_truth_and_sweep(tmp_path: Path):
    scene = tmp_path / "tiny.yaml"
    scene.write_text(SCENE)
    result = runner.invoke(app, ["render", str(scene), "--out", str(tmp_path / "out"), "--seed", "3"])
    assert result.exit_code == 0, result.output
    meta = json.loads((tmp_path / "out" / "truth.json").read_text())
    assert meta["n_frames"] == 4 and meta["seed"] == 3 and meta["width"] == 160
    truth = np.load(tmp_path / "out" / "truth.npz", allow_pickle=False)
    assert truth["q"].shape == (4, 63)
    assert sorted(p.name for p in (tmp_path / "out" / "sweep").iterdir()) == [
        "photo_000.jpg", "photo_001.jpg", "sweep.json", "sweep.npz"]  # fmt: skip


def test_render_rejects_a_bad_scene(tmp_path: Path):
    scene = tmp_path / "bad.yaml"
    scene.write_text("video: {fps: 10}\n")
    result = runner.invoke(app, ["render", str(scene), "--out", str(tmp_path / "out")])
    assert result.exit_code != 0
    assert "video.fps" in str(result.exception)
