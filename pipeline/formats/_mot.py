"""OpenSim storage files (``.mot`` / ``.sto``): a key=value header, ``endheader``, a tab table.

Layout written (as OpenSim's own ``*_ik.mot``)::

    <name>
    version=1
    nRows=<N>
    nColumns=<1 + number of columns>
    inDegrees=yes|no
    endheader
    time<TAB>col1<TAB>...
    <rows>
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pipeline.errors import InputError

__all__ = ["Storage", "read_mot", "write_mot"]


@dataclass(frozen=True)
class Storage:
    """A time table: ``time`` (N,) s, ``data`` (N, C), ``columns`` (C names), header fields."""

    name: str
    time: np.ndarray
    columns: tuple[str, ...]
    data: np.ndarray
    in_degrees: bool


def write_mot(path: Path, storage: Storage) -> None:
    """Write ``storage`` in OpenSim's storage format (``time`` first, tab separated)."""
    n, c = storage.data.shape
    if storage.time.shape != (n,) or len(storage.columns) != c:
        raise ValueError(f"time {storage.time.shape} / columns {len(storage.columns)} do not match data {(n, c)}")
    header = [
        storage.name,
        "version=1",
        f"nRows={n}",
        f"nColumns={c + 1}",
        f"inDegrees={'yes' if storage.in_degrees else 'no'}",
        "endheader",
        "\t".join(("time", *storage.columns)),
    ]
    table = np.column_stack([storage.time, storage.data])
    with open(path, "w") as handle:
        handle.write("\n".join(header) + "\n")
        np.savetxt(handle, table, fmt="%.8f", delimiter="\t")


def read_mot(path: Path) -> Storage:
    """Read an OpenSim ``.mot``/``.sto`` file (any extra header lines are skipped)."""
    lines = Path(path).read_text().splitlines()
    try:
        end = next(i for i, line in enumerate(lines) if line.strip().lower() == "endheader")
    except StopIteration:
        raise InputError(f"{path}: no 'endheader' line; not an OpenSim storage file") from None
    fields = dict(line.split("=", 1) for line in lines[1:end] if "=" in line)
    names = lines[end + 1].split("\t")
    if names[0].strip() != "time":
        raise InputError(f"{path}: the first column must be 'time', found {names[0]!r}")
    table = np.loadtxt(lines[end + 2 :], ndmin=2)
    return Storage(
        name=lines[0].strip(),
        time=table[:, 0],
        columns=tuple(n.strip() for n in names[1:]),
        data=table[:, 1:],
        in_degrees=fields.get("inDegrees", "no").strip() == "yes",
    )
