"""The vectorised heatmap refinement equals the landmark-by-landmark loop it replaced, bit for bit."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.pose2d import refine_from_heatmap
from pipeline.pose2d._models import LANDMARK_SIDE


def _loop(xy: np.ndarray, heatmap: np.ndarray, kernel: int = 7, min_conf: float = 0.5) -> np.ndarray:
    """The former implementation: one window at a time."""
    sigmoid = lambda v: 0.5 * (1.0 + np.tanh(0.5 * np.asarray(v, np.float64)))  # noqa: E731
    h, w, _ = heatmap.shape
    out, off = np.array(xy, float), (kernel - 1) // 2
    for k, (c, r) in enumerate((out / LANDMARK_SIDE * [w, h]).astype(int)):
        if not (0 <= c < w and 0 <= r < h):
            continue
        r0, c0 = max(0, r - off), max(0, c - off)
        win = sigmoid(heatmap[r0 : r + off + 1, c0 : c + off + 1, k])
        if win.max() >= min_conf:
            total = win.sum()
            col = (win.sum(0) * np.arange(c0, c0 + win.shape[1])).sum() / total
            row = (win.sum(1) * np.arange(r0, r0 + win.shape[0])).sum() / total
            out[k] = [col / w * LANDMARK_SIDE, row / h * LANDMARK_SIDE]
    return out


@pytest.mark.parametrize("seed", range(20))
def test_equals_the_loop_inside_at_edges_and_outside(seed):
    rng = np.random.default_rng(seed)
    xy = rng.uniform(-20.0, LANDMARK_SIDE + 20.0, (39, 2))  # some windows cut by the edge, some off the map
    xy[:4] = [[0.0, 0.0], [255.9, 255.9], [12.0, 128.0], [128.0, 243.0]]
    heatmap = rng.normal(0.0, 3.0, (64, 64, 39)).astype(np.float32)
    heatmap[..., 5] = -20.0  # nowhere confident: left alone
    out = refine_from_heatmap(xy, heatmap)
    assert out.shape == (39, 2)
    np.testing.assert_array_equal(out, _loop(xy, heatmap))
    np.testing.assert_array_equal(out[5], xy[5])


def test_nothing_confident_changes_nothing():
    xy = np.full((39, 2), 100.0)
    np.testing.assert_array_equal(refine_from_heatmap(xy, np.full((64, 64, 39), -9.0, np.float32)), xy)
