"""The ``video`` stage: probe the clip into ``video.json``."""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path

from pipeline.cache import Artefact
from pipeline.video._config import VideoConfig
from pipeline.video._probe import VideoInfo, probe_video

__all__ = ["load_video", "run_stage"]

VIDEO_JSON = "video.json"


def run_stage(config: VideoConfig, *, inputs: Mapping[str, Artefact], out: Path) -> None:
    """Write ``out/video.json``: the fields of :class:`VideoInfo` (timestamps in seconds)."""
    info = probe_video(inputs["clip"].path, apply_rotation=config.apply_rotation)
    (out / VIDEO_JSON).write_text(json.dumps(info.to_json(), indent=1) + "\n")


def load_video(artefact: Artefact) -> VideoInfo:
    """The :class:`VideoInfo` stored by the ``video`` stage."""
    data = json.loads(artefact.file(VIDEO_JSON).read_text())
    data["timestamps_s"] = tuple(data["timestamps_s"])
    return VideoInfo(**data)
