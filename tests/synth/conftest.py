"""Fixtures of the synth tests."""

from __future__ import annotations

import pytest
from synth_scenes import small_scene

from pipeline.synth import Scene


@pytest.fixture
def scene() -> Scene:
    """The small default test scene."""
    return small_scene()
