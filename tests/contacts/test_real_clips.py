"""The contacts stage on the real clips, against their labels made by eye (fixtures/labels/).

These are in-sample scores: the shipped model was fitted on these clips too. The held-out scores
(each clip scored by a model fitted without it) come from ``scripts/fit_contact_model.py`` and are
in pipeline/contacts/README.md; the floors here are the in-sample scores measured on 2026-12-21,
less a margin for the last bits of decoding and flow, so that a change that loses contacts fails.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from pipeline.cache import Artefact
from pipeline.config import load_pipeline_config
from pipeline.contacts import LIMBS, load_contacts
from pipeline.contacts._events import score_limbs
from pipeline.contacts._labels import read_interval_labels
from pipeline.runner import create_run_folder, run_stages

ROOT = Path(__file__).resolve().parents[2]
CLIPS = ROOT.parent / "shared" / "data" / "clips"
LABELS = ROOT / "fixtures" / "labels"
#: clip: (wall.yaml or None, event F1 floor, support agreement floor)
FLOORS = {
    "gym_bouldering": (None, 0.65, 0.88),
    "moonboard_bluebird": (ROOT / "fixtures" / "walls" / "moonboard_bluebird.yaml", 0.60, 0.86),
    "cypher": (None, 0.29, 0.74),  # measured 0.31, 0.76 on 2026-12-24 (0.28, 0.74 before the short-move join)
}


@pytest.mark.parametrize("clip", sorted(FLOORS))
def test_real_clip_contacts_agree_with_the_labels(clip, tmp_path):
    path = CLIPS / f"{clip}.mp4"
    if not path.is_file():
        pytest.skip(f"{path} is absent (../shared/data is not here)")
    wall, f1_floor, support_floor = FLOORS[clip]
    run = create_run_folder(tmp_path / "run", load_pipeline_config(wall=wall), {"clip": path})
    _, blocked = run_stages(run, only={"video", "wall", "pose2d", "contacts"})
    assert not blocked
    contacts = load_contacts(Artefact("contacts", "", tmp_path / "run" / "contacts"))
    score = score_limbs(contacts.hold_per_frame >= 0, read_interval_labels(LABELS / f"{clip}_intervals.csv",
                                                                            len(contacts.t)), LIMBS)["all"]  # fmt: skip
    assert score["f1"] >= f1_floor and score["support_agreement"] >= support_floor, score
    assert score["timing_error_frames_median"] <= 2.0, score
