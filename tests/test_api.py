"""The Python API: run a clip, read the stages' results as typed objects."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pipeline.api import LOADERS, open_run, run_clip
from pipeline.errors import ArtefactError, ConfigError

DEMO = Path(__file__).resolve().parents[1] / "pipeline" / "demo"


def test_run_a_clip_and_read_every_stage(tmp_path):
    run = run_clip(DEMO / "clip.mp4", tmp_path / "run", wall=DEMO / "wall.yaml", climber=DEMO / "climber.yaml")
    results = {stage: run.load(stage) for stage in LOADERS}
    assert len(results["contacts"].t) == results["video"].frames and results["wall"].mapped.all()
    route, keyposes = results["keyposes"]
    assert keyposes.q.shape == (route.n_keys, 63)
    assert np.isfinite(results["dynamics"].f).any() and results["timing"]["T_s"] > 0
    assert run.report.name == "index.html" and run.report.is_file()
    again = open_run(tmp_path / "run")
    np.testing.assert_array_equal(again.load("bodyfit").q, results["bodyfit"].q)
    with pytest.raises(ConfigError, match="no loader"):
        run.load("nonsense")
    with pytest.raises(ArtefactError, match="no verified 'video' artefact"):
        type(run)(tmp_path).load("video")
