"""Small scenes shared by the synth tests (fast: 320 x 180, a few frames); the fixture is in conftest."""

from __future__ import annotations

from pathlib import Path

from pipeline.synth import Scene

ROOT = Path(__file__).parents[2]


def small_scene(**overrides) -> Scene:
    """A 320 x 180, 6-frame scene on the vertical_44 route's wall; ``overrides`` replace top-level sections."""
    data = {
        "name": "small",
        "seed": 5,
        "holds": {"route": str(ROOT / "fixtures/routes/vertical_44.yaml"), "extra": 6},
        "motion": {"source": "test", "duration_s": 0.24},
        "camera": {"position_m": [0.3, 1.4, 4.0], "look_at_m": [0.0, 1.4, 0.0]},
        "video": {"width": 320, "height": 180, "fps": 25, "preset": "ultrafast"},
        "render": {"noise_sigma": 1.0},
    }
    data.update(overrides)
    return Scene.model_validate(data)
