"""The warnings box: each warning appears when its condition holds and not otherwise, ranked most
serious first, and says what it means and how to fix it."""

from __future__ import annotations

import numpy as np

from pipeline.report._cautions import (
    LEVELS,
    Caution,
    climber_caution,
    detection_caution,
    force_caution,
    observed_cautions,
    optimum_cautions,
    ranked,
    trimmed_caution,
    unseen_caution,
    wall_caution,
)

MASS = 65.0
WEIGHT = MASS * 9.81
CLIMB = {
    "n_sets": 12,
    "first": 3,
    "last": 10,
    "left_out": [{"set": s, "reason": "before the start"} for s in (1, 2)]
    + [{"set": s, "reason": "after the climber left the wall"} for s in (11, 12)],
}


def _still(n: int = 60) -> tuple[np.ndarray, np.ndarray]:
    t = np.arange(n) / 30
    return t, np.tile([0.5, 1.2, 0.3], (n, 1))


def test_approximate_wall_is_a_serious_warning_with_a_fix():
    caution = wall_caution(True)
    assert caution.level == "serious" and "Approximate wall" in caution.title
    assert "scale error" in caution.means and "--wall" in caution.fix
    assert wall_caution(False) is None
    sfm = wall_caution(True, "sfm")
    assert "unknown" in sfm.title and "known_distance" in sfm.fix


def test_low_pose_detection_rate():
    detected = np.r_[np.ones(50, bool), np.zeros(50, bool)]
    caution = detection_caution(detected)
    assert caution is not None and "50 %" in caution.means
    assert detection_caution(np.r_[np.ones(95, bool), np.zeros(5, bool)]) is None


def test_forces_above_three_body_weights_while_still_are_implausible():
    t, com = _still()
    forces = np.zeros((len(t), 4, 3))
    forces[:, 0, 1] = 0.5 * WEIGHT
    assert force_caution(t, forces, com, MASS) is None  # half the weight on a foot: fine
    forces[20:26, 2, 1] = 14.0 * WEIGHT  # a hand "pulling" 14 body weights, the body at rest
    caution = force_caution(t, forces, com, MASS)
    assert caution is not None and caution.level == "serious"
    assert "14.0 body weights" in caution.means and "6 frames (10 %)" in caution.means
    assert f"{t[20]:.2f} s" in caution.means


def test_large_forces_in_a_dynamic_moment_are_not_flagged():
    t, com = _still()
    com = com.copy()
    com[:, 1] += 0.5 * 3.0 * 9.81 * t**2  # the centre of mass accelerating up at 3 g throughout: a jump
    forces = np.zeros((len(t), 4, 3))
    forces[:, 0, 1] = 4.0 * WEIGHT
    assert force_caution(t, forces, com, MASS) is None


def test_observed_and_optimum_cautions_only_when_their_condition_holds():
    none = np.zeros(100, bool)
    assert [c for c in observed_cautions(none, ~none, none) if c is not None] == []
    unsupported = np.r_[np.ones(40, bool), np.zeros(60, bool)]
    over = np.r_[np.ones(20, bool), np.zeros(80, bool)]
    fitted = np.r_[np.ones(70, bool), np.zeros(30, bool)]
    found = observed_cautions(unsupported, fitted, over)
    assert [c.title for c in found] == [
        "Unsupported frames in the observed dynamics",
        "Joint torques beyond a climber's strength",
        "Observed motion bridged over unseen frames",
    ]
    assert "40 %" in found[0].means and "20 %" in found[1].means and "30 %" in found[2].means
    assert optimum_cautions(0.01, 5.0, 10.0) == [None, None]
    reach, slow = optimum_cautions(0.9, 48.3, 11.1)
    assert "90 cm" in reach.means and "--climber" in reach.fix and "48.3 s" in slow.means


def test_default_climber_and_unseen_climber():
    caution = climber_caution(True, 65.0, 1.75)
    assert "65 kg" in caution.means and "1.75 m" in caution.means and "--climber" in caution.fix
    assert climber_caution(False, 65.0, 1.75) is None
    t = np.arange(100) / 30
    seen = np.ones(100, bool)
    assert unseen_caution(t, seen) is None
    seen[40:70] = False
    assert "1.3-2.3 s" in unseen_caution(t, seen).means


def test_trimmed_contact_sets_say_why_the_headline_has_fewer_sets():
    caution = trimmed_caution(CLIMB, 8)
    assert caution.title == "8 of 12 contact sets analysed" and caution.level == "note"
    assert "sets 1-2 before the start" in caution.means and "sets 11-12 after the climber left" in caution.means
    assert trimmed_caution(None, 8) is None and trimmed_caution({**CLIMB, "left_out": []}, 12) is None


def test_ranked_puts_the_most_serious_first_and_drops_absent_ones():
    note = Caution("note", "n", "m", "f")
    caution = Caution("caution", "c", "m", "f")
    serious = [Caution("serious", f"s{k}", "m", "f") for k in range(2)]
    order = ranked([note, None, caution, serious[0], None, serious[1]])
    assert [c.title for c in order] == ["s0", "s1", "c", "n"]
    assert ranked([None, None]) == ()
    assert [c.level for c in order] == sorted((c.level for c in order), key=LEVELS.index)
    assert order[0].text == "s0: m Fix: f" and order[0].to_json()["level"] == "serious"
