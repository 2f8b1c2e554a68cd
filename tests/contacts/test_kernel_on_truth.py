"""The contacts kernel on perfect limb points: the synthetic clips' true contact points, seen by
their true cameras on the holds' grip plane (what a perfect pose model and wall stage would give).

This separates the kernel (the contact model decoded by Viterbi, holds, sets) from the pose model:
the end-to-end scores of ``scripts/score_contacts.py`` are lower only by what BlazePose adds.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from pipeline.contacts import ContactsConfig, detect_contacts, name_holds, score_sets
from pipeline.wall import plane_to_world

SCENES = Path(__file__).resolve().parents[2] / "fixtures" / "scenes"


def _on_grip_plane(truth: dict, protrusion_m: float) -> np.ndarray:
    """Where each true contact point's camera ray meets the plane ``protrusion_m`` out of the wall (N, 4, 3)."""
    centres = np.einsum("kji,kj->ki", truth["camera_R_world"], -truth["camera_t_world"])
    ray = truth["contacts_W"] - centres[:, None]
    depth = (protrusion_m - centres[:, None, 2]) / ray[..., 2]
    return centres[:, None] + depth[..., None] * ray


def _score(scene: str, config: ContactsConfig) -> dict:
    meta = json.loads((SCENES / scene / "truth.json").read_text())
    if meta.get("motion") != "route" or meta["wall"].get("tilt_deg", 0.0) != 0.0:
        pytest.skip(f"{scene}: no route motion on a vertical wall (re-render with scripts/render_fixtures.py)")
    truth = dict(np.load(SCENES / scene / "truth.npz", allow_pickle=False))
    xyz = _on_grip_plane(truth, config.hold_protrusion_m)
    found = detect_contacts(truth["t"], xyz, np.ones(xyz.shape[:2]), config)
    ids = [h["id"] for h in meta["holds"]]
    names = name_holds(found.holds, ids, plane_to_world(np.array([h["uv_m"] for h in meta["holds"]]), 0.0),
                       radius_m=0.15)  # fmt: skip
    detected = [(tuple(names[h] if h >= 0 else "" for h in s.holds), s.t_start, s.t_end) for s in found.sets]
    return score_sets(detected, [(tuple(s["holds"]), s["t_start"], s["t_end"]) for s in meta["contact_sets"]],
                      fps=float(meta["fps"]))  # fmt: skip


def test_perfect_points_give_every_set_and_pan_tall_ends_within_three_frames():
    """pan_tall: 25 sets, all exact; every set end within 3 frames (2.75 at worst, median 2.0: the
    renderer moves a limb with smoothstep(smoothstep(u)), whose first and last frames barely move,
    and the shipped model, fitted on real clips, calls a limb on a hold until it visibly moves)."""
    score = _score("pan_tall", ContactsConfig())
    assert score["edit_distance"] == 0 and score["exact_fraction"] == 1.0, score
    assert max(score["start_error_frames_max"], score["end_error_frames_max"]) <= 3.0, score
    assert score["time_error_frames_median"] <= 2.1, score


def test_perfect_points_on_static_vertical_miss_only_the_hesitation():
    """static_vertical: 5 sets, all exact; set starts within 3.5 frames. One set end is the release of
    the hesitating left hand (12 cm out and back in 0.35 s before the move): without the video's flow
    the pose points' 5-frame windows see too little of that excursion, and the contact is kept whole
    until the real move, 11 frames late."""
    score = _score("static_vertical", ContactsConfig())
    assert score["edit_distance"] == 0 and score["exact_fraction"] == 1.0, score
    assert score["start_error_frames_max"] <= 3.5 and score["end_error_frames_max"] <= 11.0, score
    assert score["time_error_frames_median"] <= 2.5, score
