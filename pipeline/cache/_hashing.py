"""Content hashes: of files, of config sections and of cache keys. SHA-256, hex."""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

__all__ = ["hash_file", "hash_json", "stage_key"]

_CHUNK = 1 << 20


def hash_file(path: Path) -> str:
    """SHA-256 of a file's bytes."""
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        while chunk := handle.read(_CHUNK):
            digest.update(chunk)
    return digest.hexdigest()


def hash_json(value: Any) -> str:
    """SHA-256 of the canonical JSON of ``value`` (sorted keys, no whitespace)."""
    text = json.dumps(value, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode()).hexdigest()


def stage_key(stage: str, version: str, input_keys: Mapping[str, str], config: Mapping[str, Any]) -> str:
    """Cache key of a stage output: hash of (stage, code version, input keys, config sections).

    Shortened to 16 hex digits (64 bits): in a shared cache of a million artefacts of one stage the
    chance that two keys collide is about 3e-8.
    """
    payload = {"stage": stage, "version": version, "inputs": dict(input_keys), "config": config}
    return hash_json(payload)[:16]
