"""Scene schema: loading, defaults, and errors that name the file and the key."""

from __future__ import annotations

from pathlib import Path

import pytest

from pipeline.errors import ConfigError
from pipeline.synth import Scene, load_scene

ROOT = Path(__file__).parents[2]


def test_load_resolves_paths_against_the_scene_file(tmp_path: Path):
    path = tmp_path / "s.yaml"
    path.write_text("name: x\nholds: {route: ../r.yaml}\n")
    scene = load_scene(path)
    assert scene.name == "x" and scene.resolve(scene.holds.route) == tmp_path / "../r.yaml"
    assert scene.video.fps == 25 and scene.wall.shape == "planar"


def test_unknown_key_names_file_and_key(tmp_path: Path):
    path = tmp_path / "s.yaml"
    path.write_text("camera: {motoin: pan}\n")
    with pytest.raises(ConfigError, match=r"(?s)s\.yaml.*camera\.motoin: unknown key"):
        load_scene(path)


@pytest.mark.parametrize(
    ("data", "message"),
    [
        ({"motion": {"source": "route"}}, "needs holds.route"),
        ({"wall": {"shape": "dihedral", "tilt_deg": 10}}, "tilt_deg is for planar walls"),
        ({"wall": {"u_range_m": [1, 0]}}, "min < max"),
        ({"video": {"fps": 24}}, "greater than or equal to 25"),
        ({"video": {"width": 2000}}, "less than or equal to 1920"),
    ],
)
def test_invalid_scenes(data, message):
    from pydantic import ValidationError

    with pytest.raises((ValidationError, ConfigError), match=message):
        Scene.model_validate(data)


def test_fixture_scenes_validate():
    scenes = sorted((ROOT / "fixtures/scenes").glob("*.yaml"))
    assert scenes, "fixtures/scenes has no scene files"
    for path in scenes:
        assert load_scene(path).name == path.stem
