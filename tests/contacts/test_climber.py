"""Climber gating: a wall with nobody on it is refused with a clear error and no contacts artefact."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from pipeline.body import ClimberConfig
from pipeline.contacts import check_climber_seen, check_climber_size, climber_frames, climber_torso_m
from pipeline.errors import EstimationError
from pipeline.synth import load_scene, render_empty_wall

ROOT = Path(__file__).resolve().parents[2]


def test_climber_frames_need_a_person_and_a_limb_seen():
    lm = np.zeros((4, 33, 3))
    lm[:, :, 2] = 0.9
    lm[1] = np.nan  # nobody
    lm[2, :, 2] = 0.1  # a "person" whose limbs the model does not see (an empty wall's false find)
    assert climber_frames(lm).tolist() == [True, False, False, True]
    assert check_climber_seen(lm, min_share=0.5) == 0.5
    with pytest.raises(EstimationError, match=r"no climber found.*50%.*--climber-box"):
        check_climber_seen(lm, min_share=0.6)


def test_an_empty_wall_exits_non_zero_and_writes_no_contacts(tmp_path):
    clip = render_empty_wall(load_scene(ROOT / "fixtures" / "scenes" / "static_vertical.yaml"), tmp_path / "empty.mp4",
                             frames=30)  # fmt: skip
    out = tmp_path / "run"
    run = subprocess.run([sys.executable, "-m", "pipeline", "run", str(clip), "--wall", str(ROOT / "fixtures" / "demo"
                          / "wall.yaml"), "--out", str(out)], capture_output=True, text=True, timeout=300)  # fmt: skip
    assert run.returncode == 4, run.stdout + run.stderr  # the input cannot support an answer
    assert "no climber found" in run.stderr and "--climber-box" in run.stderr, run.stderr
    assert "Traceback" not in run.stderr
    assert not (out / "contacts").exists()
    assert not any((out / ".cache" / "contacts").glob("*/manifest.json"))


def test_a_person_of_the_wrong_size_is_not_the_climber():
    expected = climber_torso_m(ClimberConfig())
    assert 0.45 < expected < 0.52  # mid-shoulders to mid-hips of a 1.75 m body
    assert check_climber_size(1.05 * expected, expected, 1.75) == pytest.approx(1.05)
    assert np.isnan(check_climber_size(float("nan"), expected, 1.75))  # nothing mapped: nothing to check
    with pytest.raises(EstimationError, match=r"no climber found.*0\.32 m.*--climber"):
        check_climber_size(0.32, expected, 1.75)
    with pytest.raises(EstimationError, match="no climber found"):
        check_climber_size(2.0 * expected, expected, 1.75)
