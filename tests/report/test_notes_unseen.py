"""The report says where the video did not show the climber."""

from __future__ import annotations

import numpy as np

from pipeline.report._notes import unseen_notes


def test_unseen_spans_are_listed_and_short_gaps_are_not():
    t = np.arange(100) / 30
    seen = np.ones(100, bool)
    assert unseen_notes(t, seen) == ()
    seen[10:13] = False  # 0.07 s: a glitch, no note
    seen[40:70] = False  # 1 s
    (note,) = unseen_notes(t, seen)
    assert "1.3-2.3 s" in note and "0.3-0.4" not in note and "not seen" in note
