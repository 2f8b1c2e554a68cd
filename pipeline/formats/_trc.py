"""OpenSim/Motion Analysis marker files (``.trc``), read and written.

Layout (as OpenSim's ``subject01_walk1.trc``)::

    PathFileType  4  (X/Y/Z)  <file name>
    DataRate  CameraRate  NumFrames  NumMarkers  Units  OrigDataRate  OrigDataStartFrame  OrigNumFrames
    <values>
    Frame#  Time  M1 <TAB><TAB>  M2 ...
            X1  Y1  Z1  X2  Y2  Z2 ...
    <blank line>
    1  0.000  x y z ...
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pipeline.errors import InputError

__all__ = ["MarkerTrajectories", "read_trc", "write_trc"]

_UNIT_TO_M = {"mm": 1e-3, "cm": 1e-2, "m": 1.0}


@dataclass(frozen=True)
class MarkerTrajectories:
    """Markers over time: ``time`` (N,) s, ``positions`` (N, M, 3) in metres (NaN = missing)."""

    names: tuple[str, ...]
    time: np.ndarray
    positions: np.ndarray
    rate_hz: float


def write_trc(path: Path, markers: MarkerTrajectories, *, units: str = "mm") -> None:
    """Write markers as a TRC file in ``units`` (mm by default, as OpenSim's examples)."""
    n, m, _ = markers.positions.shape
    scale = 1.0 / _UNIT_TO_M[units]
    lines = [
        f"PathFileType\t4\t(X/Y/Z)\t{Path(path).name}",
        "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames",
        f"{markers.rate_hz:.2f}\t{markers.rate_hz:.2f}\t{n}\t{m}\t{units}\t{markers.rate_hz:.2f}\t1\t{n}",
        "Frame#\tTime\t" + "\t\t\t".join(markers.names) + "\t\t",
        "\t\t" + "\t".join(f"{a}{k + 1}" for k in range(m) for a in "XYZ"),
        "",
    ]
    flat = np.where(np.isnan(markers.positions), np.nan, markers.positions * scale).reshape(n, 3 * m)
    for k in range(n):
        values = "\t".join("" if np.isnan(v) else f"{v:.6f}" for v in flat[k])
        lines.append(f"{k + 1}\t{markers.time[k]:.6f}\t{values}\t")  # OpenSim's rows end with a tab
    Path(path).write_text("\n".join(lines) + "\n")


def read_trc(path: Path) -> MarkerTrajectories:
    """Read a TRC file into metres; empty cells (occluded markers) become NaN."""
    lines = Path(path).read_text().splitlines()
    if len(lines) < 6 or not lines[0].startswith("PathFileType"):
        raise InputError(f"{path}: not a TRC file (first line should start with 'PathFileType')")
    meta = dict(zip(lines[1].split("\t"), lines[2].split("\t"), strict=False))
    units = meta.get("Units", "mm").strip()
    if units not in _UNIT_TO_M:
        raise InputError(f"{path}: unknown Units {units!r}; expected one of {sorted(_UNIT_TO_M)}")
    names = tuple(n.strip() for n in lines[3].split("\t")[2:] if n.strip())
    rows = [r for r in lines[5:] if r.strip()]
    table = np.array([[float(v) if v.strip() else np.nan for v in _cells(r, 2 + 3 * len(names))] for r in rows])
    positions = table[:, 2:].reshape(len(rows), len(names), 3) * _UNIT_TO_M[units]
    return MarkerTrajectories(names, table[:, 1], positions, float(meta.get("DataRate", "nan")))


def _cells(row: str, width: int) -> list[str]:
    cells = row.split("\t")
    return (cells + [""] * width)[:width]
