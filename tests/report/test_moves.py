"""The per-move table: observed vs optimal durations, dwell, latency/hesitation/contact flags."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.report import ObservedSets, move_table, totals


def _observed() -> ObservedSets:
    holds = (
        ("f1", "f2", "h1", "h2"),  # all on
        ("f1", "f2", None, "h2"),  # RH moving
        ("f1", "f2", "h3", "h2"),  # RH placed
        (None, "f2", "h3", None),  # RF and LH released together
        ("f3", "f2", "h3", None),  # RF placed while LH still off: 2 contacts where 3 were available
    )
    t_start = np.array([0.0, 1.2, 2.0, 3.5, 4.0])
    t_end = np.array([1.2, 2.0, 3.5, 4.0, 5.0])
    return ObservedSets(tuple("ABCDE"), holds, t_start, t_end)


def test_durations_differences_and_totals():
    opt = np.array([0.0, 0.4, 0.9, 1.3, 1.8])
    rows = move_table(_observed(), opt, energy_optimal=np.ones(4), energy_observed=2 * np.ones(4))
    assert [r.move for r in rows] == ["A→B", "B→C", "C→D", "D→E"]
    np.testing.assert_allclose([r.observed_s for r in rows], [1.2, 0.8, 1.5, 0.5])
    np.testing.assert_allclose([r.difference_s for r in rows], [0.8, 0.3, 1.1, 0.0])
    assert rows[0].limbs == "RH" and rows[2].limbs == "RF+LH"
    tot = totals(rows)
    assert tot["observed_s"] == pytest.approx(4.0) and tot["optimal_s"] == pytest.approx(1.8)
    assert tot["observed_over_3_s"] == pytest.approx(4.0 / 3) and tot["energy_observed"] == 8.0


def test_flags():
    opt = np.array([0.0, 0.4, 0.9, 1.3, 1.8])
    rows = move_table(_observed(), opt, energy_optimal=np.ones(4), latency_threshold_s=1.0, hesitation_threshold_s=0.5)
    assert "latency" in rows[0].flags and "latency" in rows[2].flags and "latency" not in rows[1].flags
    assert rows[3].supports == 2 and rows[3].available_supports == 3 and "2 contacts of 3" in rows[3].flags
    assert rows[1].supports == 3 and rows[1].available_supports == 3
    slow = move_table(
        _observed(),
        np.array([0.0, 0.1, 0.2, 0.3, 0.4]),
        energy_optimal=np.ones(4),
        latency_threshold_s=1.0,
        hesitation_threshold_s=0.5,
    )
    assert "hesitation?" in slow[1].flags  # 0.8 s observed vs 0.1 s optimal, from a set in the air
    assert slow[1].dwell_s == 0.0 and rows[0].dwell_s == pytest.approx(1.2)
    assert np.isnan(slow[0].energy_observed)


def test_shapes_are_checked():
    with pytest.raises(ValueError, match="expected 5 optimal key times"):
        move_table(_observed(), np.zeros(4), energy_optimal=np.ones(4))


def test_moves_name_the_holds_each_limb_goes_to():
    opt = np.array([0.0, 0.4, 0.9, 1.3, 1.8])
    names = {"h3": "F12", "f3": "B4"}
    rows = move_table(_observed(), opt, energy_optimal=np.ones(4), hold_names=names)
    assert [r.holds for r in rows] == ["RH off", "RH → F12", "RF off, LH off", "RF → B4"]
    unnamed = move_table(_observed(), opt, energy_optimal=np.ones(4))
    assert unnamed[1].holds == "RH → #h3" and unnamed[3].holds == "RF → #f3"  # the hold id when unnamed
    assert rows[1].to_json()["holds"] == "RH → F12"
