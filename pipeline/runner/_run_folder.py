"""A run folder: its sources (input files by content hash), its resolved config, its artefacts.

``RUN/run.json`` records the sources, ``RUN/config.yaml`` the effective config (every default
resolved), so that ``climbtime stage`` and ``climbtime status`` can work on the folder alone.
While a command writes the folder it holds ``RUN/.lock`` (``run_folder_lock``): a second command
on the same folder waits for it, then finds the first's artefacts cached. ``climbtime status``
only reads (``open_run_folder(..., read_only=True)``), so it works on a read-only folder.
"""

from __future__ import annotations

import fcntl
import json
import logging
import os
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import yaml

from pipeline.cache import ArtefactStore, SharedCache, hash_file
from pipeline.config import load_pipeline_config
from pipeline.config._pipeline import PipelineConfig
from pipeline.errors import InputError

__all__ = ["RunFolder", "create_run_folder", "open_run_folder", "output_folder", "run_folder_lock"]

_log = logging.getLogger(__name__)

RUN_JSON = "run.json"
CONFIG_YAML = "config.yaml"
LOCK_NAME = ".lock"


@dataclass(frozen=True)
class RunFolder:
    """An opened run folder: where it is, its store, its config and its source files."""

    path: Path
    store: ArtefactStore
    config: PipelineConfig
    sources: dict[str, Path]
    source_keys: dict[str, str]


def create_run_folder(path: Path, config: PipelineConfig, sources: dict[str, Path],
                      shared: SharedCache | None = None) -> RunFolder:  # fmt: skip
    """Create or update ``path`` for these sources and config (hashing each source file); its
    store takes artefacts from and gives them to ``shared``, a shared cache, if given."""
    path = Path(path)
    keys = _source_keys(sources)  # before anything is created: a missing clip leaves no folder behind
    output_folder(path)
    record = {"sources": {n: {"path": str(Path(p).resolve()), "sha256_16": keys[n]} for n, p in sources.items()}}
    _write_atomic(path / RUN_JSON, json.dumps(record, indent=2) + "\n")
    _write_atomic(path / CONFIG_YAML, yaml.safe_dump(config.model_dump(mode="json"), sort_keys=False))
    return RunFolder(path, ArtefactStore(path, shared), config, {n: Path(p).resolve() for n, p in sources.items()},
                     keys)  # fmt: skip


def output_folder(path: Path) -> Path:
    """``path`` as an output folder, created if needed; a file in its place is an InputError."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise InputError(f"{path}: --out is a file, not a folder; choose another --out")
    path.mkdir(parents=True, exist_ok=True)
    return path


def _source_keys(sources: dict[str, Path]) -> dict[str, str]:
    for name, source in sources.items():
        if not Path(source).is_file():
            raise InputError(f"{source}: {name} file not found; check the path")
    return {name: hash_file(Path(p))[:16] for name, p in sources.items()}


@contextmanager
def run_folder_lock(path: Path, on_wait: Callable[[str], None] | None = None) -> Iterator[None]:
    """Hold ``path/.lock`` (created with the folder) while the block runs; if another process
    holds it, call ``on_wait`` with a message and wait for it."""
    path = Path(path)
    output_folder(path)
    with open(path / LOCK_NAME, "a+") as handle:
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            if on_wait is not None:
                on_wait(f"waiting for another climbtime command writing {path} to finish")
            fcntl.flock(handle, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)


def open_run_folder(path: Path, *, read_only: bool = False) -> RunFolder:
    """Open an existing run folder; its sources must still exist and match their recorded hash.
    ``read_only``: nothing is written (``climbtime status``)."""
    path = Path(path)
    if not (path / RUN_JSON).is_file():
        raise InputError(f"{path}: not a run folder (no {RUN_JSON}); create one with `climbtime run`")
    try:
        record = json.loads((path / RUN_JSON).read_text())
        sources = {n: Path(s["path"]) for n, s in record["sources"].items()}
    except (ValueError, KeyError, TypeError, AttributeError) as exc:
        raise InputError(f"{path / RUN_JSON}: not a run record ({exc}); run `climbtime run` into a new --out") from None
    config = load_pipeline_config(path / CONFIG_YAML)
    if read_only:
        folder = RunFolder(path, ArtefactStore(path), config, {n: p.resolve() for n, p in sources.items()},
                           _source_keys(sources))  # fmt: skip
    else:
        folder = create_run_folder(path, config, sources)
    for name, entry in record["sources"].items():
        if folder.source_keys[name] != entry["sha256_16"]:
            _log.warning("%s changed since the run was created; stages will recompute", sources[name])
    return folder


def _write_atomic(target: Path, text: str) -> None:
    tmp = target.with_name(f".{target.name}.tmp-{os.getpid()}")
    tmp.write_text(text)
    os.replace(tmp, target)
