"""Heel hooks: a foot on a hold at or above the hips (issue 17)."""

from __future__ import annotations

import numpy as np

from pipeline.contacts._hooks import contact_kinds, hips_px
from pipeline.contacts._intervals import Interval


def test_a_foot_at_or_above_the_hips_is_a_hook():
    holds = np.array([[0.0, 0.5, 0.0], [0.3, 1.2, 0.0], [0.0, 2.0, 0.0]])
    hips_y = np.full(30, 1.0)
    hips_y[:3] = np.nan  # unseen at first: the median of the seen frames
    intervals = [Interval(0, 0, 9, 0.0, 0.3, holds[0]), Interval(1, 0, 29, 0.0, 1.0, holds[1]),
                 Interval(2, 0, 29, 0.0, 1.0, holds[2])]  # fmt: skip
    assert contact_kinds(intervals, np.array([0, 1, 2]), holds, hips_y) == ["foot", "hook", "hand"]
    assert contact_kinds(intervals[1:2], np.array([1]), holds, np.full(30, np.nan)) == ["foot"]  # no hips seen


def test_the_hips_need_both_seen():
    lm = np.zeros((2, 33, 3))
    lm[:, 23, :] = (100, 200, 0.9)
    lm[:, 24, :] = (120, 200, 0.9)
    lm[1, 24, 2] = 0.2
    px = hips_px(lm)
    assert px.shape == (2, 1, 2) and np.allclose(px[0, 0], (110, 200)) and np.isnan(px[1]).all()
