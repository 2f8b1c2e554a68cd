"""What two runs of a clip must share: the numbers of every linked artefact's data files."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import Any

__all__ = ["run_data"]

#: JSON keys that differ between equal runs: time measurements, when the report was made, and where
#: the clip was read from and what it is called (the report's header and title name its file).
_VOLATILE = ("wall_s", "wall_time_s", "created_utc", "made_utc", "source_path", "clip", "title")


def run_data(run: Path) -> dict[str, Any]:
    """For every stage linked in ``run``: each ``.npz``/``.csv``/``.ply`` file's SHA-256 and each
    JSON file's content without its volatile keys (manifests, which hold times and library
    versions, are left out). Two runs whose data are equal computed the same numbers."""
    found: dict[str, Any] = {}
    for link in sorted(p for p in Path(run).iterdir() if p.is_symlink()):
        folder = link.resolve()
        for path in sorted(p for p in folder.rglob("*") if p.is_file()):
            name = f"{link.name}/{path.relative_to(folder)}"
            if path.suffix in (".npz", ".csv", ".ply"):
                found[name] = hashlib.sha256(path.read_bytes()).hexdigest()
            elif path.suffix == ".json" and path.name != "manifest.json":
                found[name] = _without_volatile(json.loads(path.read_text()))
    return found


def _without_volatile(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _without_volatile(v) for k, v in value.items() if k not in _VOLATILE}
    if isinstance(value, list):
        return [_without_volatile(v) for v in value]
    return value
