"""A fast pan past ArUco markers (motion blur, a climber hiding some): every frame within 2 cm (issue 17).

The clip is ``scripts/measure_pan_mapping.py``'s marker pan (120 frames, rendered once here): markers
in view in every frame, but smeared by the pan and partly hidden, so some frames' own marker fits
are several cm off at the far side of the frame. Mapped frame by frame through their own references
(``tracking.smoothing: none``) they jump; the pose graph holds each of them to its neighbours.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest
from wall_helpers import run_wall

from pipeline.config import load_yaml
from pipeline.wall import WallConfig

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "scripts"))
from measure_pan_mapping import frame_errors_cm, measure, render_marker_pan


@pytest.fixture(scope="module")
def marker_pan(tmp_path_factory) -> Path:
    return render_marker_pan(tmp_path_factory.mktemp("marker_pan"), frames=120, subframes=4, seed=5)


@pytest.fixture(scope="module")
def measured(marker_pan) -> dict:
    return measure(marker_pan, load_yaml(marker_pan / "wall.yaml", WallConfig))


def test_without_smoothing_some_frames_jump_beyond_2cm(measured):
    chain = measured["chain"]
    assert measured["reference_frames"] == 120 and chain["frames"] == 120
    assert chain["median_cm"] < 0.6 and chain["frames_over_2cm"] >= 3 and chain["max_cm"] > 4.0, chain


def test_pose_graph_keeps_every_frame_within_2cm(measured):
    graph = measured["pose_graph"]
    assert graph["frames"] == 120 and graph["max_cm"] <= 2.0 and graph["frames_over_2cm"] == 0, graph
    assert graph["median_cm"] < measured["chain"]["median_cm"]
    assert measured["pose_graph_info"]["converged"]


def test_the_stage_smooths_by_default(marker_pan, measured, tmp_path):
    out, model = run_wall(load_yaml(marker_pan / "wall.yaml", WallConfig), marker_pan / "clip.mp4", tmp_path)
    meta = json.loads((marker_pan / "truth.json").read_text())
    with np.load(marker_pan / "truth.npz", allow_pickle=False) as npz:
        errors = frame_errors_cm(model.wall_H_image, model.mapped, npz["wall_H_image"], meta)
    assert model.mapped.all() and np.nanmax(errors) == pytest.approx(measured["pose_graph"]["max_cm"], abs=1e-3)
    smoothing = json.loads((out / "wall.json").read_text())["quality"]["smoothing"]
    assert smoothing["method"] == "pose_graph" and smoothing["links"] == 119
