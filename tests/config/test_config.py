"""Config loading: defaults in one place, and errors that name the file, the key and the fix."""

from __future__ import annotations

from pathlib import Path

import pytest

from pipeline.body._config import ClimberConfig
from pipeline.config import PipelineConfig, load_pipeline_config, load_yaml
from pipeline.errors import ConfigError


def test_defaults_resolve_every_section():
    config = load_pipeline_config(None)
    assert config == PipelineConfig()
    assert set(type(config).model_fields) >= {"video", "wall", "climber", "dynamics", "timing", "report"}


def test_unknown_key_names_file_and_key(tmp_path: Path):
    path = tmp_path / "run.yaml"
    path.write_text("climber:\n  mass_kg: 70\n  weight: 70\n")
    with pytest.raises(ConfigError, match=r"(?s)run\.yaml.*climber\.weight: unknown key"):
        load_pipeline_config(path)


def test_wrong_type_names_key_and_value(tmp_path: Path):
    path = tmp_path / "climber.yaml"
    path.write_text("mass_kg: heavy\n")
    with pytest.raises(ConfigError, match=r"(?s)climber\.yaml.*mass_kg: .*number.*'heavy'"):
        load_yaml(path, ClimberConfig)


def test_out_of_range_value_is_rejected(tmp_path: Path):
    path = tmp_path / "climber.yaml"
    path.write_text("height_m: 7\n")
    with pytest.raises(ConfigError, match="height_m"):
        load_yaml(path, ClimberConfig)


def test_missing_file_is_named(tmp_path: Path):
    with pytest.raises(ConfigError, match=r"nope\.yaml: config file not found"):
        load_pipeline_config(tmp_path / "nope.yaml")


def test_not_a_mapping_and_bad_yaml(tmp_path: Path):
    (tmp_path / "list.yaml").write_text("- 1\n- 2\n")
    (tmp_path / "bad.yaml").write_text("a: [1, 2\n")
    with pytest.raises(ConfigError, match="expected a mapping"):
        load_pipeline_config(tmp_path / "list.yaml")
    with pytest.raises(ConfigError, match="not valid YAML"):
        load_pipeline_config(tmp_path / "bad.yaml")


def test_climber_file_overrides_run_config(tmp_path: Path):
    (tmp_path / "run.yaml").write_text("climber:\n  mass_kg: 60\n")
    (tmp_path / "climber.yaml").write_text("mass_kg: 72.5\nheight_m: 1.8\n")
    config = load_pipeline_config(tmp_path / "run.yaml", climber=tmp_path / "climber.yaml")
    assert config.climber.mass_kg == 72.5


@pytest.mark.parametrize("text", ["", "mass_kg: 72.5\n", "sex: female\n"])
def test_a_climber_file_must_give_mass_and_height(tmp_path: Path, text: str):
    """An empty or partial climber.yaml once meant 65 kg / 1.75 m without a word."""
    (tmp_path / "climber.yaml").write_text(text)
    with pytest.raises(ConfigError, match=r"climber file needs .*height_m.*leave --climber out"):
        load_pipeline_config(climber=tmp_path / "climber.yaml")


def test_configs_are_immutable():
    config = PipelineConfig()
    with pytest.raises(Exception, match="frozen"):
        config.climber.mass_kg = 1.0  # type: ignore[misc]


CONFIGS = Path(__file__).parents[2] / "configs"


def test_shipped_examples_validate():
    run = load_pipeline_config(CONFIGS / "run.example.yaml")
    climber = load_yaml(CONFIGS / "climber.example.yaml", ClimberConfig)
    assert run.climber == climber


def test_a_run_folder_reopens_a_wall_config_with_frame_index_keys(tmp_path: Path):
    from pipeline.runner import create_run_folder, open_run_folder

    wall = tmp_path / "wall.yaml"
    wall.write_text(
        "type: planar\nreferences:\n  points:\n"
        + "".join(
            f"  - {{wall_uv_m: [{u}, {v}], pixels: {{0: [{10 + 100 * u}, {200 - 100 * v}]}}}}\n"
            for u, v in ((0, 0), (1, 0), (1, 1), (0, 1))
        )
    )
    config = load_pipeline_config(None, wall=wall)
    clip = tmp_path / "clip.bin"
    clip.write_bytes(b"x")
    create_run_folder(tmp_path / "run", config, {"clip": clip})
    assert open_run_folder(tmp_path / "run").config == config
