"""Validation on the shared real data (skipped when ../shared/data is absent)."""

from pathlib import Path

import numpy as np
import pytest

from pipeline.dynamics.validation import opensim_walk, parkour_folder, parkour_sequence
from pipeline.errors import InputError

DATA = Path(__file__).resolve().parents[2] / ".." / "shared" / "data"
OPENSIM, PARKOUR = DATA / "opensim-gait2354", DATA / "parkour-dev"


@pytest.mark.skipif(not OPENSIM.is_dir(), reason="../shared/data/opensim-gait2354 is absent")
def test_walking_meets_the_issue_targets():
    r = opensim_walk(OPENSIM)
    assert r["frames"] == 73 and r["contact_states"].startswith("kinematics")
    assert r["mean_force_error_pct_bw"] <= 6.0 and r["rms_force_error_pct_bw"] <= 8.0
    assert r["floor_mean_pct_bw"] < r["mean_force_error_pct_bw"] + 2.0
    assert r["infeasible_frames"] <= 5 and r["infeasible_max_root_residual"] < 10.0
    assert r["ik_rms_marker_error_m"] < 0.025 and abs(r["mass_kg"] - 72.6) < 1e-6


@pytest.mark.skipif(not PARKOUR.is_dir(), reason="../shared/data/parkour-dev is absent")
def test_parkour_sequence_scores():
    r = parkour_sequence(PARKOUR / "kv01_PKFC.npz")
    assert len(r["mean_linear_force_error_N"]) == 4 and np.isfinite(r["mean_linear_force_error_N"]).all()
    assert max(r["mean_linear_force_error_N"]) < 300.0  # N; a broken fit or frame mix-up gives far more
    assert r["frames_scored"] == 34 and r["contact_state_agreement_with_forces"] > 0.7


def test_parkour_folder_errors(tmp_path):
    with pytest.raises(InputError, match=r"no \.npz"):
        parkour_folder(tmp_path)
    np.savez(tmp_path / "x.npz", fps=25.0)
    with pytest.raises(InputError, match="missing arrays"):
        parkour_folder(tmp_path)


def test_walk_missing_files(tmp_path):
    with pytest.raises(InputError, match="missing"):
        opensim_walk(tmp_path)
