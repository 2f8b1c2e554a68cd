"""The whole pipeline's config: one typed section per stage, nested as the pipeline is."""

from __future__ import annotations

from pathlib import Path

from pydantic import Field

from pipeline.body._config import ClimberConfig
from pipeline.bodyfit._config import BodyFitConfig
from pipeline.config._base import StrictModel
from pipeline.config._load import read_yaml_mapping, validate_section
from pipeline.contacts._config import ContactsConfig
from pipeline.dynamics._config import DynamicsConfig
from pipeline.errors import ConfigError
from pipeline.keyposes._config import KeyposesConfig
from pipeline.pose2d._config import Pose2dConfig
from pipeline.report._config import ReportConfig
from pipeline.timing._config import TimingConfig
from pipeline.trajectory._config import TrajectoryConfig
from pipeline.video._config import VideoConfig
from pipeline.wall._config import WallConfig

__all__ = ["PipelineConfig", "load_pipeline_config"]


class PipelineConfig(StrictModel):
    """Every setting of a run. A section's defaults are those of its model, defined there only."""

    video: VideoConfig = Field(default_factory=VideoConfig)
    wall: WallConfig = Field(default_factory=WallConfig)
    climber: ClimberConfig = Field(default_factory=ClimberConfig)
    pose2d: Pose2dConfig = Field(default_factory=Pose2dConfig)
    contacts: ContactsConfig = Field(default_factory=ContactsConfig)
    keyposes: KeyposesConfig = Field(default_factory=KeyposesConfig)
    trajectory: TrajectoryConfig = Field(default_factory=TrajectoryConfig)
    bodyfit: BodyFitConfig = Field(default_factory=BodyFitConfig)
    dynamics: DynamicsConfig = Field(default_factory=DynamicsConfig)
    timing: TimingConfig = Field(default_factory=TimingConfig)
    report: ReportConfig = Field(default_factory=ReportConfig)


#: What a given climber.yaml must state.
_GIVEN_CLIMBER_KEYS = ("mass_kg", "height_m")


def load_pipeline_config(
    config: Path | None = None, *, wall: Path | None = None, climber: Path | None = None
) -> PipelineConfig:
    """Merge a run config with optional ``wall.yaml`` / ``climber.yaml`` files (which win).

    Each file is validated on its own so that an error names the file it is in.
    """
    data = read_yaml_mapping(config) if config is not None else {}
    resolved = validate_section(PipelineConfig, data, source=str(config or "<defaults>"))
    updates = {}
    for name, path in (("wall", wall), ("climber", climber)):
        if path is not None:
            model = type(getattr(resolved, name))
            updates[name] = (load_climber_file(path) if name == "climber"
                             else validate_section(model, read_yaml_mapping(path), source=str(path)))  # fmt: skip
    return resolved.model_copy(update=updates)


def load_climber_file(path: Path) -> ClimberConfig:
    """A ``climber.yaml``, which must state the mass and the height: a climber file that says
    nothing must not silently mean the default 65 kg, 1.75 m."""
    data = read_yaml_mapping(path)
    missing = [k for k in _GIVEN_CLIMBER_KEYS if k not in data]
    if missing:
        raise ConfigError(f"{path}: a climber file needs {' and '.join(missing)} (e.g. mass_kg: 62, "
                          "height_m: 1.70); leave --climber out for the defaults (65 kg, 1.75 m)")  # fmt: skip
    return validate_section(ClimberConfig, data, source=str(path))
