"""The clips of a batch: given on the command line, or as a CSV list with per-clip inputs.

A list (``clips.csv``) has a ``clip`` column and optionally ``name`` (the run folder's name),
``wall``, ``climber`` and ``config`` (YAML files of that clip). Relative paths are relative to the
list's own folder, so a list travels with its clips; an empty cell takes the command line's
default (``--wall`` ...), if any.
"""

from __future__ import annotations

import csv
import re
from dataclasses import dataclass
from pathlib import Path

from pipeline.batch._errors import UsageError
from pipeline.errors import InputError

__all__ = ["LIST_COLUMNS", "ClipJob", "clip_jobs", "read_clip_list"]

#: The columns a clip list may have (``clip`` is required).
LIST_COLUMNS = ("clip", "name", "wall", "climber", "config")

_SAFE_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._+-]*$")


@dataclass(frozen=True)
class ClipJob:
    """One clip of a batch: its inputs (absolute paths) and its run folder's name under ``--out``."""

    name: str
    clip: Path
    wall: Path | None = None
    climber: Path | None = None
    config: Path | None = None


def read_clip_list(path: Path) -> list[dict[str, Path | str | None]]:
    """The rows of a clip list, paths resolved against the list's folder.

    Raises
    ------
    InputError
        The list is missing or not a CSV with a ``clip`` column, has an unknown column, or a row
        without a clip.
    """
    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: clip list not found; check the path")
    try:
        with path.open(newline="", encoding="utf-8") as handle:
            reader = csv.DictReader(handle)
            columns = [c.strip() for c in reader.fieldnames or []]
            rows = list(reader)
    except (UnicodeDecodeError, csv.Error) as exc:
        raise InputError(f"{path}: not a CSV text file ({exc}); save it as UTF-8 CSV") from None
    unknown = [c for c in columns if c not in LIST_COLUMNS]
    if "clip" not in columns or unknown:
        problem = "; ".join(([] if "clip" in columns else ["no 'clip' column"])
                            + ([f"unknown column(s) {unknown}"] if unknown else []))  # fmt: skip
        raise InputError(f"{path}: {problem}; a clip list has the columns {', '.join(LIST_COLUMNS)} (clip required)")
    found = []
    for line, row in enumerate(rows, start=2):
        cells = {k.strip(): (v or "").strip() for k, v in row.items() if k is not None}
        if None in row:
            raise InputError(f"{path}, line {line}: more cells than columns; quote a path that holds a comma")
        if not cells.get("clip"):
            raise InputError(f"{path}, line {line}: no clip; every row needs a clip path")
        found.append({k: (cells.get(k) or None) if k == "name" else _resolved(cells.get(k), path.parent)
                      for k in LIST_COLUMNS})  # fmt: skip
    if not found:
        raise InputError(f"{path}: the clip list has no rows; add one clip per line under the header")
    return found


def clip_jobs(
    clips: list[Path],
    *,
    clip_list: Path | None = None,
    wall: Path | None = None,
    climber: Path | None = None,
    config: Path | None = None,
) -> list[ClipJob]:
    """The batch's clips: ``clips`` (with the given wall, climber and config), then the rows of
    ``clip_list`` (their own files, else those given). Run folder names are the clips' file names
    without suffix, made unique ('clip', 'clip-2', ...) unless a row names its own.

    Raises
    ------
    UsageError
        No clip at all (exit 2).
    InputError
        An unsafe or duplicate run folder name, or a bad clip list.
    """
    rows = [{"clip": Path(c).resolve(), "name": None} for c in clips]
    rows += read_clip_list(clip_list) if clip_list is not None else []
    if not rows:
        raise UsageError("no clips: give CLIP files or --list clips.csv")
    defaults = {"wall": wall, "climber": climber, "config": config}
    names = _names(rows)
    return [
        ClipJob(name=name, clip=Path(row["clip"]),
                **{k: Path(row[k]) if row.get(k) else (Path(v).resolve() if v else None) for k, v in defaults.items()})
        for name, row in zip(names, rows, strict=True)
    ]  # fmt: skip


def _resolved(cell: str | None, base: Path) -> Path | None:
    if not cell:
        return None
    path = Path(cell).expanduser()
    return (path if path.is_absolute() else base / path).resolve()


def _names(rows: list[dict]) -> list[str]:
    """A run folder name per row: its own ``name``, else its clip's stem, numbered when repeated."""
    given = [row.get("name") for row in rows]
    for name in filter(None, given):
        if not _SAFE_NAME.match(name):
            raise InputError(f"run folder name {name!r}: use letters, digits and . _ + - (no '/', not starting "
                             "with '.')")  # fmt: skip
    taken = set(filter(None, given))
    if len(taken) < len(list(filter(None, given))):
        raise InputError(f"the clip list names a run folder twice ({sorted(n for n in taken if given.count(n) > 1)}); "
                         "every clip needs its own run folder")  # fmt: skip
    names = []
    for row, name in zip(rows, given, strict=True):
        if name is None:
            stem = re.sub(r"[^A-Za-z0-9._+-]", "_", Path(row["clip"]).stem).lstrip(".") or "clip"
            name, k = stem, 1
            while name in taken:
                k += 1
                name = f"{stem}-{k}"
            taken.add(name)
        names.append(name)
    return names
