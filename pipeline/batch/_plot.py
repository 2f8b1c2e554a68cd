"""The sweep's figure: cost, total time T and wall time over the grid (a heat map per quantity for a
2-D grid, a curve for a 1-D one), as PNG and SVG. Failed points are blank (a cross on the map)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["plot_sweep"]

_PANELS = (("cost", "cost (log10)"), ("T_s", "T (s)"), ("wall_s", "wall time (s)"))


def plot_sweep(rows: list[dict[str, Any]], grid: dict[str, list[Any]], stem: Path) -> list[Path]:
    """``stem.png`` and ``stem.svg`` for a grid of one or two keys; nothing for more."""
    from matplotlib.figure import Figure  # no pyplot: no global state, any thread

    keys = list(grid)
    if len(keys) not in (1, 2):
        return []
    fig = Figure(figsize=(4.6 * len(_PANELS), 4.0), layout="constrained")
    axes = fig.subplots(1, len(_PANELS))
    for ax, (column, title) in zip(axes, _PANELS, strict=True):
        values = np.array([_number(r.get(column)) for r in rows], dtype=float)
        if column == "cost":
            values = np.log10(np.where(values > 0, values, np.nan))
        if len(keys) == 2:
            _heat_map(fig, ax, values.reshape(len(grid[keys[0]]), len(grid[keys[1]])), grid, keys)
        else:
            ax.plot(range(len(values)), values, "o-")
            ax.set_xticks(range(len(values)), [str(v) for v in grid[keys[0]]])
            ax.set_xlabel(keys[0])
        ax.set_title(title)
    fig.suptitle(f"sweep over {' x '.join(keys)}: {sum(r['status'] == 'ok' for r in rows)} of {len(rows)} points")
    paths = [stem.with_suffix(".png"), stem.with_suffix(".svg")]
    fig.savefig(paths[0], dpi=110)
    fig.savefig(paths[1], metadata={"Date": None})  # no timestamp: the same sweep, the same file
    return paths


def _heat_map(fig, ax, values: np.ndarray, grid: dict[str, list[Any]], keys: list[str]) -> None:
    image = ax.imshow(np.ma.masked_invalid(values), origin="lower", aspect="auto", cmap="viridis")
    fig.colorbar(image, ax=ax, shrink=0.85)
    rows_, cols = values.shape
    ax.set_yticks(range(rows_), [str(v) for v in grid[keys[0]]])
    ax.set_xticks(range(cols), [str(v) for v in grid[keys[1]]])
    ax.set_ylabel(keys[0])
    ax.set_xlabel(keys[1])
    finite = values[np.isfinite(values)]
    middle = float(np.mean([finite.min(), finite.max()])) if finite.size else 0.0
    for i in range(rows_):
        for j in range(cols):
            v = values[i, j]
            text, colour = ("×", "red") if not np.isfinite(v) else (f"{v:.3g}", "white" if v < middle else "black")
            ax.text(j, i, text, ha="center", va="center", fontsize=8, color=colour)


def _number(value: Any) -> float:
    try:
        number = float(value)
    except (TypeError, ValueError):
        return math.nan
    return number
