"""WallConfig: the documented wall.yaml parses; wrong ones fail naming the key."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from pipeline.config import load_yaml
from pipeline.errors import ConfigError
from pipeline.wall import WallConfig, _config


def _write(tmp_path, text: str):
    path = tmp_path / "wall.yaml"
    path.write_text(text)
    return path


def test_documented_example_parses(tmp_path):
    example = _config.__doc__.split("Example ``wall.yaml``::")[1]
    text = "\n".join(line[4:] for line in example.splitlines() if line.startswith("    "))
    config = load_yaml(_write(tmp_path, text), WallConfig)
    assert config.plane.tilt_deg == 40 and config.grid.columns == "ABCDEFGHIJK" and config.grid.rows == 18
    assert config.references.points[1].pixels == {"12.5s": (400.0, 80.0)}
    assert config.references.markers.items[0].size_m == 0.15


def test_defaults_are_the_fallback():
    config = WallConfig()
    assert config.type == "fronto_parallel" and config.tracking.camera == "static"


@pytest.mark.parametrize(
    ("data", "message"),
    [
        ({"type": "planar"}, "needs references"),
        ({"type": "planar", "references": {"points": [{"hole": "A1", "pixels": {0: [1, 2]}}]}}, "no grid"),
        ({"grid": {"preset": "moonboard", "rows": 12}}, "use preset: custom"),
        ({"references": {"points": [{"wall_uv_m": [0, 0], "hole": "A1", "pixels": {0: [1, 2]}}]}}, "exactly one"),
        ({"references": {"points": [{"wall_uv_m": [0, 0], "pixels": {"soon": [1, 2]}}]}}, "12.5s"),
        ({"references": {"markers": {"items": [{"id": 1, "size_m": 0.1, "centre_uv_m": [0, 0]}] * 2}}}, "unique"),
        ({"references": {"markers": {"dictionary": "DICT_9X9_1"}}}, "dictionary"),
        ({"tracking": {"camera": "drone"}}, "tracking.camera"),
        ({"tilt_deg": 40}, "unknown key"),
    ],
)
def test_bad_wall_yaml_names_the_problem(tmp_path, data, message):
    with pytest.raises(ConfigError, match=message):
        load_yaml(_write(tmp_path, yaml.safe_dump(data)), WallConfig)


def test_custom_grid():
    grid = WallConfig(grid={"preset": "custom", "columns": "ABC", "rows": 4, "spacing_m": [0.25, 0.3]}).grid
    assert grid.spacing_m == (0.25, 0.3)


@pytest.mark.parametrize(
    "path", ["configs/wall.example.yaml", "fixtures/walls/moonboard_bluebird.yaml", "fixtures/demo/wall.yaml"]
)
def test_shipped_wall_yamls_validate(path):
    config = load_yaml(Path(__file__).resolve().parents[2] / path, WallConfig)
    assert config.type == "planar" and (config.references.points or config.references.markers)
