"""The committed fixture clips: present, small, consistent with their truth, re-creatable."""

from __future__ import annotations

import json
from pathlib import Path

import av
import numpy as np
import pytest

from pipeline.synth import load_scene, render_scene

SCENES = Path(__file__).parents[2] / "fixtures" / "scenes"
NAMES = sorted(p.stem for p in SCENES.glob("*.yaml"))
STALE = "the committed fixture is stale (body/keyposes/trajectory changed?): run scripts/render_fixtures.py"


@pytest.mark.parametrize("name", NAMES)
def test_fixture_clip_matches_its_truth(name):
    folder = SCENES / name
    meta = json.loads((folder / "truth.json").read_text())
    truth = np.load(folder / "truth.npz", allow_pickle=False)
    assert (folder / "clip.mp4").stat().st_size <= 2_000_000
    with av.open(str(folder / "clip.mp4")) as container:
        stream = container.streams.video[0]
        frames = sum(1 for _ in container.decode(stream))
        assert (stream.width, stream.height) == (meta["width"], meta["height"])
    assert frames == meta["n_frames"] == len(truth["t"])
    scene = load_scene(SCENES / f"{name}.yaml")
    assert meta["seed"] == scene.seed and meta["fps"] == scene.video.fps
    if scene.sweep.views:
        assert len(list((folder / "sweep").glob("photo_*.jpg"))) == scene.sweep.views


def test_static_vertical_fixture_is_recreated_by_its_scene(tmp_path: Path):
    scene = load_scene(SCENES / "static_vertical.yaml")
    render_scene(scene, tmp_path)
    committed = np.load(SCENES / "static_vertical" / "truth.npz", allow_pickle=False)
    fresh = np.load(tmp_path / "truth.npz", allow_pickle=False)
    assert committed.files == fresh.files
    for name in committed.files:
        if committed[name].dtype.kind in "fc":
            np.testing.assert_allclose(fresh[name], committed[name], atol=1e-6, err_msg=f"{name}: {STALE}")
        else:
            np.testing.assert_array_equal(fresh[name], committed[name], err_msg=f"{name}: {STALE}")
    with av.open(str(tmp_path / "clip.mp4")) as a, av.open(str(SCENES / "static_vertical" / "clip.mp4")) as b:
        fa = next(a.decode(video=0)).to_ndarray(format="bgr24").astype(int)
        fb = next(b.decode(video=0)).to_ndarray(format="bgr24").astype(int)
    assert np.abs(fa - fb).mean() < 1.0
