"""The pixel-grid overlay used to read reference points off a frame."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.wall._overlay import pixel_grid_overlay


def test_overlay_zooms_crops_and_draws_lines():
    image = np.zeros((100, 120, 3), np.uint8)
    out = pixel_grid_overlay(image, step_px=10, zoom=3, crop=(20, 10, 80, 70))
    assert out.shape == (180, 180, 3)
    assert out[45, 1].max() > 0 and out[45, 3 * 5 + 1].max() == 0  # a line at source x = 20, none at x = 25
    assert out[3 * 30 + 1, :].max() > 0  # source y = 40 (a major line)


@pytest.mark.parametrize(("kwargs", "match"), [({"zoom": 0}, "positive"), ({"crop": (0, 0, 500, 10)}, "crop")])
def test_overlay_errors(kwargs, match):
    with pytest.raises(ValueError, match=match):
        pixel_grid_overlay(np.zeros((100, 120, 3), np.uint8), **kwargs)
