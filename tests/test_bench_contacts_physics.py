"""The decision rules and the leave-one-clip-out fit of ``scripts/bench_contacts_physics.py``, on
made-up evidence (the pipeline part is what ``--help`` and the benchmark itself exercise)."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "scripts"))
import bench_contacts_physics as bench


def evidence(labels: np.ndarray, force: np.ndarray, stage_on: np.ndarray, climb: np.ndarray) -> dict:
    """One clip's evidence with ``force`` (N, 4) as every force the rules read."""
    keys = [f"all/{a}" for a in bench.PRICE_ALPHA] + [f"{g}/{d}" for g in ("hold", "wall") for d in bench.GATE_M]
    keys += ["without", "without_cones", "all_cones", "stage"]
    ev = {"labels": labels, "stage_on": stage_on, "pins/climb": climb, "pins/speed": np.zeros(labels.shape),
          "pins/to_hold": np.zeros(labels.shape)}  # fmt: skip
    return ev | {f"pins/force/{k}": force for k in keys}


def test_short_runs_are_dropped_per_limb():
    on = np.zeros((12, 4), bool)
    on[1:3, 0] = True  # 2 frames
    on[4:9, 0] = True  # 5 frames
    on[0:12, 3] = True
    kept = bench.drop_short_runs(on, 3)
    assert not kept[1:3, 0].any() and kept[4:9, 0].all() and kept[:, 3].all() and not kept[:, 1:3].any()


def test_stage_or_only_adds_and_the_stage_rules_outside_the_climb():
    n = 10
    stage = np.zeros((n, 4), bool)
    stage[:, 2] = True
    force = np.full((n, 4), np.nan)  # unsolved frames are off
    force[2:8, 0] = 1.0
    climb = np.zeros(n, bool)
    climb[1:9] = True
    ev = evidence(np.zeros((n, 4), int), force, stage, climb)
    p = {"theta": 0.5, "min_run": 1, "alpha": 1.0}
    alone, added = bench.decide(ev, "pins", "physics", p), bench.decide(ev, "pins", "stage_or_physics", p)
    assert alone[2:8, 0].all() and not alone[:, 1].any() and not alone[1:9, 2].any()
    assert alone[0, 2] and alone[9, 2]  # outside the climb proper: the stage's state
    assert added[:, 2].all() and (added >= stage).all() and added[2:8, 0].all()


def test_every_rule_has_at_most_three_parameters():
    for rule in bench.RULES:
        assert 1 <= len(bench.rule_grid(rule)[0]) <= 3, rule


def test_the_held_out_fit_finds_a_force_that_is_the_labels():
    rng = np.random.default_rng(0)
    clips = {}
    for name in ("a", "b", "c"):
        labels = (rng.random((60, 4)) < 0.6).astype(int).repeat(5, axis=0)  # runs of 5 frames
        force = np.where(labels == 1, 0.8, 0.01)
        clips[name] = evidence(labels, force, np.zeros(labels.shape, bool), np.ones(len(labels), bool))
    out = bench.held_out(clips, "pins")
    for name in clips:
        result = out["physics"][name]
        assert result["whole"]["support"] == 1.0 and result["whole"]["f1"] == 1.0
        assert 0.01 < result["params"]["theta"] <= 0.8
        assert result["contacts_class"]["recall"] == 1.0 and result["false_on"]["frames"] == 0
