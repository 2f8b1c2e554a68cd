"""Session fixtures of the wall tests: the synthetic clips (rendered once)."""

from __future__ import annotations

import numpy as np
import pytest
from wall_helpers import MARKERS, SIZE, SyntheticClip, render_clip

from pipeline.synth import look_at_wall


@pytest.fixture(scope="session")
def pan_clip(tmp_path_factory) -> SyntheticClip:
    """10 s at 25 fps: a hand-held pan (44 deg of yaw, sway, pitch wobble) over an 8 x 4 m wall."""
    n = 250
    cameras = [
        look_at_wall(
            [4.0 + 0.3 * np.sin(k / 40), 1.6, 4.5], yaw_deg=22 - 44 * k / (n - 1), pitch_deg=3 * np.sin(k / 30),
            f_px=420, size=SIZE,
        )
        for k in range(n)
    ]  # fmt: skip
    return render_clip(tmp_path_factory.mktemp("pan") / "pan.mp4", cameras, seed=2)


@pytest.fixture(scope="session")
def static_clip(tmp_path_factory) -> SyntheticClip:
    """2 s, static camera, oblique view (15 deg yaw, 8 deg pitch) of a 4 x 3.2 m wall with 5 ArUco markers."""
    camera = look_at_wall([2.6, 1.2, 3.8], yaw_deg=15, pitch_deg=8, f_px=420, size=SIZE)
    path = tmp_path_factory.mktemp("static") / "static.mp4"
    return render_clip(path, [camera] * 50, seed=1, markers=MARKERS, wall_size_m=(4.0, 3.2))
