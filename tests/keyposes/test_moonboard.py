"""The MoonBoard clip at 40°: every keypose on its holds, the whole body in front of the board (issue 17).

The clip runs up to the trajectory stage with its wall file (the 40° board). Measured: every limb
within 1.7 mm of its hold; every body frame of every keypose at least 2.98 cm in front of the
board (the IK's clearance is 3 cm), and 2.96 cm along the path; the keyposes' CoM 0.28-0.42 m out
of the board, and never more than 0.11 m nearer the board than the hands (0.28 m with the thesis'
target). Skips without ``../shared/data``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from pipeline.body import body_data, build_body_model, com, contact_points
from pipeline.cache import Artefact
from pipeline.config import load_pipeline_config
from pipeline.keyposes import load_keyposes
from pipeline.runner import create_run_folder, run_stages

ROOT = Path(__file__).resolve().parents[2]
CLIP = ROOT.parent / "shared" / "data" / "clips" / "moonboard_bluebird.mp4"
WALL = ROOT / "fixtures" / "walls" / "moonboard_bluebird.yaml"


@pytest.fixture(scope="module")
def moonboard(tmp_path_factory):
    if not CLIP.is_file():
        pytest.skip(f"{CLIP} is absent (../shared/data is not here)")
    out = tmp_path_factory.mktemp("moonboard") / "run"
    run = create_run_folder(out, load_pipeline_config(wall=WALL), {"clip": CLIP})
    _, blocked = run_stages(run, only={"video", "wall", "pose2d", "contacts", "keyposes", "trajectory"})
    assert not blocked
    route, kp = load_keyposes(Artefact("keyposes", "", out / "keyposes"))
    with np.load(out / "trajectory" / "path.npz") as z:
        path_q = z["q"]
    return route, kp, path_q


def _least_gap(body, q: np.ndarray, normal: np.ndarray, offset: float) -> float:
    """The least distance of any body frame in front of the board over the poses ``q``, m."""
    data = body_data(body)
    on_body = [i for i, f in enumerate(body.model.frames) if f.parentJoint > 0]
    least = np.inf
    for qk in q:
        pin.framesForwardKinematics(body.model, data, qk)
        least = min(least, min(normal @ data.oMf[i].translation for i in on_body) - offset)
    return float(least)


def test_moonboard_keyposes_reach_their_holds_with_the_body_in_front_of_the_board(moonboard):
    route, kp, path_q = moonboard
    normal = np.asarray(route.wall_normal)
    np.testing.assert_allclose(np.degrees(np.arccos(normal[2])), 40.0, atol=1e-6)  # the board's tilt reached the route
    offset = float(normal @ np.asarray(route.wall_point))
    assert route.n_keys >= 10 and np.nanmax(kp.distance) <= 0.02  # every limb on its hold within 2 cm
    body = build_body_model(route.climber)
    assert _least_gap(body, kp.q, normal, offset) >= 0.02
    assert _least_gap(body, path_q, normal, offset) >= 0.02
    data = body_data(body)
    out = com(body, data, kp.q) @ normal - offset
    assert out.min() >= 0.15, out
    hands, on = contact_points(body, data, kp.q)[:, 2:, 2], ~np.isnan(kp.targets[:, 2:, 0])
    with_hands = on.any(axis=1)
    hands_z = np.array([h[o].mean() for h, o in zip(hands[with_hands], on[with_hands], strict=True)])
    assert (com(body, data, kp.q[with_hands])[:, 2] - hands_z).min() > -0.15  # hanging from the hands
