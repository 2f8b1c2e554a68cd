"""Scoring helpers: hold naming, set-sequence edit distance, set scores, label agreement."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.contacts import label_agreement, name_holds, score_sets, set_edit_distance


def test_name_holds_nearest_within_radius():
    truth = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    got = name_holds(np.array([[0.05, 0.0, 0.0], [0.9, 0.1, 0.0], [0.5, 0.5, 0.0]]), ["a", "b"], truth, radius_m=0.15)
    assert got == ["a", "b", None]
    assert name_holds(np.zeros((0, 3)), ["a", "b"], truth, radius_m=0.1) == []
    assert name_holds(np.zeros((2, 3)), [], np.zeros((0, 3)), radius_m=0.1) == [None, None]
    with pytest.raises(ValueError, match="1 names for 2 truth holds"):
        name_holds(np.zeros((1, 3)), ["a"], truth, radius_m=0.1)


def test_set_edit_distance_and_alignment():
    a = [("x", "y"), ("x", "z"), ("w", "z")]
    assert set_edit_distance(a, a) == (0, [(0, 0), (1, 1), (2, 2)])
    distance, path = set_edit_distance(a[:1] + a[2:], a)  # one set missed
    assert distance == 1 and (None, 1) in path
    distance, _ = set_edit_distance([("x", "y"), ("q", "z"), ("w", "z")], a)  # one set wrong
    assert distance == 1
    assert set_edit_distance([], a)[0] == 3 and set_edit_distance(a, [])[0] == 3


def test_score_sets_counts_exact_sets_and_frame_errors():
    truth = [(("a", "b"), 0.0, 1.0), (("a", "c"), 1.5, 2.0), (("d", "c"), 2.5, 3.0)]
    detected = [(("a", "b"), 0.0, 1.04), (("a", None), 1.5, 2.0), (("d", "c"), 2.42, 3.0)]
    s = score_sets(detected, truth, fps=25.0)
    assert s["edit_distance"] == 1 and s["exact_fraction"] == pytest.approx(2 / 3)
    assert s["end_error_frames_max"] == pytest.approx(1.0) and s["start_error_frames_max"] == pytest.approx(2.0)
    assert s["times_within_2_frames"] == 1.0
    assert np.isnan(score_sets([], [], fps=25.0)["exact_fraction"])


def test_label_agreement_skips_unknown_and_compares_none():
    labels = {0: ["A1", "", None, "B2"], 10: ["A1", "", "C3", None]}
    detected = {0: ["A1", "", "Z9", "C2"], 10: ["A2", None, "C3", "B2"]}
    s = label_agreement(detected, labels, ["RF", "LF", "RH", "LH"])
    assert s["labels"] == 6 and s["agreement"] == pytest.approx(4 / 6)
    assert s["per_limb"]["RF"] == {"labels": 2, "agreement": 0.5} and s["per_limb"]["LF"]["agreement"] == 1.0
    assert s["per_limb"]["RH"]["labels"] == 1 and s["per_limb"]["LH"]["agreement"] == 0.0
