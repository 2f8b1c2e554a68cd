"""The report's header: clip, date, climber (and whether defaulted), and how the wall was found."""

from __future__ import annotations

import re

from pipeline.body import ClimberConfig
from pipeline.config import load_pipeline_config
from pipeline.report._header import climber_defaulted, describe_wall, report_header

FRONTO = {
    "type": "fronto_parallel",
    "approximate": True,
    "camera": "static",
    "scale": {"scale_source": "pose", "px_per_m": 177.36},
}
PLANAR = {
    "type": "planar",
    "approximate": False,
    "camera": "moving",
    "plane": {"tilt_deg": 40.0},
    "quality": {"reprojection_error_px_median": 0.4321},
}


def test_the_approximate_wall_says_so_and_where_its_scale_came_from():
    text = describe_wall(FRONTO, {"type": "fronto_parallel"})
    assert text.startswith("APPROXIMATE") and "2D pose" in text and "177 px/m" in text
    assert "assumed vertical" in text and "could not be measured" in text  # issue 17: the tilt is not estimated
    given = {**FRONTO, "scale": {"scale_source": "climber_height_px", "px_per_m": 150.0}}
    assert "climber's height in pixels" in describe_wall(given, {})


def test_a_measured_wall_names_its_references():
    config = {
        "references": {"points": [{}, {}, {}, {}], "markers": {"items": [{}, {}]}, "charuco": None},
        "grid": {"preset": "moonboard"},
    }
    text = describe_wall(PLANAR, config)
    assert "4 measured reference points" in text and "2 ArUco markers" in text and "moonboard grid" in text
    assert "tilt 40°" in text and "0.43 px" in text and "moving camera" in text
    assert "not measured from the video" in text  # given by the wall config
    assert "ChArUco" in describe_wall(PLANAR, {"references": {"charuco": {"squares": [5, 7]}}})
    assert "structure from motion" in describe_wall({"type": "sfm", "approximate": True}, {})


def test_a_climber_is_defaulted_only_when_neither_mass_nor_height_was_given():
    assert climber_defaulted(load_pipeline_config(None).climber)
    assert climber_defaulted(ClimberConfig())
    assert not climber_defaulted(ClimberConfig.model_validate({"mass_kg": 65.0, "height_m": 1.75}))
    assert not climber_defaulted(ClimberConfig(mass_kg=58.0, height_m=1.62))


def test_report_header():
    header = report_header("gym.mp4", ClimberConfig(mass_kg=58.0, height_m=1.62), FRONTO, {})
    assert header.clip == "gym.mp4" and header.mass_kg == 58.0 and not header.climber_defaulted
    assert header.wall_approximate and re.fullmatch(r"\d{4}-\d\d-\d\d \d\d:\d\d UTC", header.made_utc)
    assert header.to_json()["wall"].startswith("APPROXIMATE")
