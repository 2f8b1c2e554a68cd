"""Scoring events and support against labels (scripts/score_contacts.py, fit_contact_model.py)."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.contacts._events import (
    boundary_profile,
    events_of,
    match_events,
    score_limbs,
    signed_timing_errors,
    support_agreement,
)
from pipeline.contacts._labels import read_interval_labels


def test_events_skip_the_clip_ends_and_unknown_neighbours():
    on = np.array([1, 1, 0, 0, 1, 1, 1, 0, -1, 1, 1, 0])
    ev = events_of(on)
    assert ev["landing"].tolist() == [4] and ev["release"].tolist() == [1, 6, 10]


def test_matching_is_one_to_one_within_the_tolerance():
    assert match_events(np.array([10, 11]), np.array([10]), 3) == [(10, 10)]
    assert match_events(np.array([10, 20]), np.array([14, 19]), 3) == [(20, 19)]
    assert match_events(np.array([]), np.array([1]), 3) == []


def test_scores_are_perfect_on_the_labels_and_drop_with_shifts():
    lab = np.zeros((100, 1), int)
    lab[10:40], lab[60:90] = 1, 1
    s = score_limbs(lab == 1, lab, ["RH"])
    assert s["RH"]["f1"] == 1.0 and s["all"]["support_agreement"] == 1.0 and s["RH"]["timing_error_frames_median"] == 0
    late = np.roll(lab == 1, 3, axis=0)
    assert score_limbs(late, lab, ["RH"])["RH"]["f1"] == 1.0  # 3 frames: within the tolerance
    later = np.roll(lab == 1, 4, axis=0)
    s = score_limbs(later, lab, ["RH"])
    assert s["RH"]["f1"] == 0.0
    assert s["RH"]["support_agreement"] == pytest.approx(0.84)  # 4 frames wrong at each of the 4 ends


def test_unknown_frames_are_not_scored():
    lab = np.zeros((50, 1), int)
    lab[10:30] = 1
    lab[30:40] = -1
    det = np.zeros((50, 1), bool)
    det[10:35] = True  # released inside the unknown span: neither right nor wrong
    s = score_limbs(det, lab, ["LF"])
    assert s["LF"]["detected"] == 1 and s["LF"]["labelled"] == 1 and s["LF"]["support_frames"] == 40
    assert support_agreement(det[:, 0], lab[:, 0]) == (1.0, 40)


def test_interval_labels_read_and_checked(tmp_path):
    path = tmp_path / "l.csv"
    path.write_text("limb,hold,first_frame,first_unc,last_frame,last_unc\nRH,h1,0,,9,\nRH,unknown,12,,14,\n"
                    "LF,floor,0,,4,1\nLF,h2,6,1,19,\n")  # fmt: skip
    s = read_interval_labels(path, 20)
    assert s[:, 2].tolist() == [1] * 10 + [0, 0, -1, -1, -1] + [0] * 5
    assert s[:, 1].tolist() == [-1] * 5 + [0] + [1] * 14 and s[:, 0].tolist() == [0] * 20
    path.write_text("limb,hold,first_frame,first_unc,last_frame,last_unc\nRH,h1,0,,9,\nRH,h2,9,,12,\n")
    with pytest.raises(ValueError, match="overlap"):
        read_interval_labels(path, 20)
    path.write_text("limb,hold,first_frame,first_unc,last_frame,last_unc\nXX,h1,0,,9,\n")
    with pytest.raises(ValueError, match="bad row"):
        read_interval_labels(path, 20)


def test_event_errors_name_what_the_decoder_did():
    from pipeline.contacts._events import event_errors

    labels = np.zeros(100, int)
    labels[0:30], labels[36:40], labels[50:80], labels[84:100] = 1, 1, 1, 1  # a 4-frame dab at 36-39
    detected = labels == 1
    detected[36:40] = False  # the dab missed
    detected[50:56] = False  # the next landing found 6 frames late
    detected[80:84] = True  # the 4-frame move 80-83 decoded as part of one contact
    detected[65:67] = False  # a contact broken in two
    errors = event_errors(detected, labels, np.full(100, 0.9))
    causes = {(m["kind"], m["frame"]): m["cause"] for m in errors["missed"]}
    assert causes == {("landing", 36): "contact missed", ("release", 39): "contact missed", ("landing", 50): "off by 6",
                      ("release", 79): "moves merged", ("landing", 84): "moves merged"}  # fmt: skip
    assert [(f["kind"], f["frame"], f["inside_labelled_contact"]) for f in errors["false"]] == [
        ("landing", 56, True), ("landing", 67, True), ("release", 64, True)]  # fmt: skip
    assert errors["labelled"] == 6 and errors["detected"] == 4


def test_signed_timing_errors_say_a_shortened_contact():
    lab = np.zeros((100, 1), int)
    lab[20:60] = 1
    short = np.zeros((100, 1), bool)
    short[22:57] = True  # landing 2 late, release 3 early
    assert signed_timing_errors(short, lab) == {"landing": [2], "release": [-3]}
    far = np.zeros((100, 1), bool)
    far[40:45] = True  # 20 frames off: no match
    assert signed_timing_errors(far, lab) == {"landing": [], "release": []}


def test_boundary_profile_steps_where_the_signal_does():
    lab = np.zeros((100, 2), int)
    lab[20:60, 0] = 1
    lab[30:70, 1] = 1
    lab[5:12, 1] = -1  # unknown, but away from the events
    late = np.roll(lab == 1, 2, axis=0).astype(float)  # the signal says on 2 frames after each label
    late[30:33, 1] = np.nan  # unknown frames do not count
    p = boundary_profile(late, lab, radius=3)
    assert p["landing"]["events"] == 2 and p["landing"]["offsets"] == [-3, -2, -1, 0, 1, 2, 3]
    assert p["landing"]["share_on"] == [0, 0, 0, 0, 0, 1, 1]
    assert p["release"]["share_on"] == [1, 1, 1, 1, 1, 1, 0]
    assert boundary_profile((lab == 1).astype(float), lab, radius=3)["release"]["share_on"] == [1, 1, 1, 1, 0, 0, 0]
    edge = np.zeros((10, 1), int)
    edge[2:8] = 1
    assert boundary_profile(edge.astype(float), edge, radius=3)["landing"]["events"] == 0  # too near the clip's start
