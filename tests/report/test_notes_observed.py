"""The report says when the observed forces are not the climber's."""

import numpy as np

from pipeline.report._notes import observed_physics_notes


def test_many_unsupported_frames_get_a_caution_and_few_do_not():
    fitted = np.ones(100, bool)
    quiet = observed_physics_notes(np.r_[np.ones(5, bool), np.zeros(95, bool)], fitted)
    assert quiet == ()
    loud = observed_physics_notes(np.r_[np.ones(40, bool), np.zeros(60, bool)], fitted)
    assert len(loud) == 1 and "40 %" in loud[0] and "not the climber's" in loud[0]


def test_frames_bridged_without_landmarks_get_a_caution():
    unsupported = np.zeros(50, bool)
    fitted = np.r_[np.ones(30, bool), np.zeros(20, bool)]
    (note,) = observed_physics_notes(unsupported, fitted)
    assert "40 %" in note and "not measured" in note


def test_torques_beyond_what_a_climber_can_produce_get_a_caution():
    frames = np.zeros(20, bool)
    over = np.r_[np.ones(5, bool), np.zeros(15, bool)]
    (note,) = observed_physics_notes(frames, ~frames, over)
    assert "25 %" in note and "maximal voluntary torque" in note
    assert observed_physics_notes(frames, ~frames, np.zeros(20, bool)) == ()
