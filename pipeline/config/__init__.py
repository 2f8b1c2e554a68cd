"""Typed, validated configs: the strict base model, YAML loading, and the pipeline's nested config.

``PipelineConfig`` nests every stage's config model, and those import ``StrictModel`` from here,
so it is loaded lazily (PEP 562) to keep the import graph acyclic.
"""

from typing import Any

from pipeline.config._base import RESOURCE_SETTING, StrictModel
from pipeline.config._load import load_yaml, read_yaml_mapping, validate_section

__all__ = [
    "RESOURCE_SETTING",
    "PipelineConfig",
    "StrictModel",
    "load_climber_file",
    "load_pipeline_config",
    "load_yaml",
    "read_yaml_mapping",
    "validate_section",
]


def __getattr__(name: str) -> Any:
    if name in ("PipelineConfig", "load_climber_file", "load_pipeline_config"):
        from pipeline.config import _pipeline

        return getattr(_pipeline, name)
    raise AttributeError(f"module 'pipeline.config' has no attribute {name!r}")
