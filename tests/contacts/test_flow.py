"""The limbs' image flow: a textured patch moving on a still wall, mapped with the homographies."""

from __future__ import annotations

import numpy as np

from pipeline.contacts import limb_flow_speeds

PX_PER_M = 200.0


def _frames(n: int, speed_px: float, start: int):
    """A noise-textured wall, and a textured square that moves right by ``speed_px`` per frame from frame ``start``."""
    rng = np.random.default_rng(0)
    wall = (rng.random((240, 320, 3)) * 80 + 80).astype(np.uint8)
    block = (rng.random((30, 30, 3)) * 255).astype(np.uint8)
    for k in range(n):
        image = wall.copy()
        x = 100 + round(speed_px * max(0, k - start))
        image[100:130, x : x + 30] = block
        yield k, k / 30, image


def test_a_still_limb_reads_still_and_a_moving_one_at_its_speed():
    n = 30
    t = np.arange(n) / 30
    H = np.tile(np.diag([1 / PX_PER_M, 1 / PX_PER_M, 1.0]), (n, 1, 1))  # wall metres from pixels
    limbs = np.zeros((n, 4, 3))
    limbs[:, :, :2] = [60.0, 200.0]  # three limbs on bare wall
    limbs[:, 0, :2] = np.stack([115 + 4.0 * np.maximum(0, np.arange(n) - 15), np.full(n, 115)], 1)  # on the block
    speeds = limb_flow_speeds(_frames(n, 4.0, 15), t, H, limbs, (320, 240), radius_m=0.04)
    assert np.all(speeds[2:14, 0] < 0.02)  # at rest: < 2 cm/s
    np.testing.assert_allclose(np.median(speeds[18:28, 0]), 4.0 / PX_PER_M * 30, rtol=0.1)  # 0.6 m/s
    assert np.all(speeds[1:-1, 1:] < 0.02) and np.isnan(speeds[0]).sum() == 0
