"""The manifest written beside every artefact: what produced it, from what, and its file hashes."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, ValidationError

from pipeline.errors import ArtefactError

__all__ = ["MANIFEST_NAME", "Manifest", "read_manifest"]

MANIFEST_NAME = "manifest.json"


class Manifest(BaseModel):
    """Provenance of one artefact. ``files`` maps each file (relative path) to its SHA-256."""

    model_config = ConfigDict(extra="forbid")

    stage: str
    key: str
    version: str
    inputs: dict[str, str]
    config: dict[str, Any]
    libraries: dict[str, str]
    wall_time_s: float
    created_utc: str
    files: dict[str, str]

    def write(self, folder: Path) -> None:
        (folder / MANIFEST_NAME).write_text(self.model_dump_json(indent=2) + "\n")


def read_manifest(folder: Path) -> Manifest:
    """Read ``folder/manifest.json``; an unreadable or malformed manifest is an ArtefactError."""
    path = folder / MANIFEST_NAME
    try:
        return Manifest.model_validate(json.loads(path.read_text()))
    except (OSError, ValueError, ValidationError) as exc:
        raise ArtefactError(f"{path}: unreadable manifest ({exc.__class__.__name__})") from exc
