"""A run folder: its sources (input files by content hash), its resolved config, its artefacts.

``RUN/run.json`` records the sources, ``RUN/config.yaml`` the effective config (every default
resolved), so that ``climbtime stage`` and ``climbtime status`` can work on the folder alone.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path

import yaml

from pipeline.cache import ArtefactStore, hash_file
from pipeline.config import load_pipeline_config
from pipeline.config._pipeline import PipelineConfig
from pipeline.errors import InputError

__all__ = ["RunFolder", "create_run_folder", "open_run_folder"]

RUN_JSON = "run.json"
CONFIG_YAML = "config.yaml"


@dataclass(frozen=True)
class RunFolder:
    """An opened run folder: where it is, its store, its config and its source files."""

    path: Path
    store: ArtefactStore
    config: PipelineConfig
    sources: dict[str, Path]
    source_keys: dict[str, str]


def create_run_folder(path: Path, config: PipelineConfig, sources: dict[str, Path]) -> RunFolder:
    """Create or update ``path`` for these sources and config (hashing each source file)."""
    path = Path(path)
    path.mkdir(parents=True, exist_ok=True)
    for name, source in sources.items():
        if not Path(source).is_file():
            raise InputError(f"{source}: {name} file not found; check the path")
    keys = {name: hash_file(Path(p))[:16] for name, p in sources.items()}
    record = {"sources": {n: {"path": str(Path(p).resolve()), "sha256_16": keys[n]} for n, p in sources.items()}}
    _write_atomic(path / RUN_JSON, json.dumps(record, indent=2) + "\n")
    _write_atomic(path / CONFIG_YAML, yaml.safe_dump(config.model_dump(mode="json"), sort_keys=False))
    return RunFolder(path, ArtefactStore(path), config, {n: Path(p).resolve() for n, p in sources.items()}, keys)


def open_run_folder(path: Path) -> RunFolder:
    """Open an existing run folder; its sources must still exist and match their recorded hash."""
    path = Path(path)
    if not (path / RUN_JSON).is_file():
        raise InputError(f"{path}: not a run folder (no {RUN_JSON}); create one with `climbtime run`")
    record = json.loads((path / RUN_JSON).read_text())
    config = load_pipeline_config(path / CONFIG_YAML)
    sources = {n: Path(s["path"]) for n, s in record["sources"].items()}
    folder = create_run_folder(path, config, sources)
    for name, entry in record["sources"].items():
        if folder.source_keys[name] != entry["sha256_16"]:
            print(f"note: {sources[name]} changed since the run was created; stages will recompute")
    return folder


def _write_atomic(target: Path, text: str) -> None:
    tmp = target.with_name(f".{target.name}.tmp-{os.getpid()}")
    tmp.write_text(text)
    os.replace(tmp, target)
