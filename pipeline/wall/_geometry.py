"""Wall-plane coordinates, the gravity-aligned wall frame W, and named grid holes."""

from __future__ import annotations

import re

import numpy as np

from pipeline.errors import ConfigError
from pipeline.wall._config import GridConfig

__all__ = [
    "MAX_WALL_TILT_DEG",
    "grid_holes",
    "hole_uv",
    "plane_to_world",
    "wall_normal",
    "wall_rotation",
    "world_to_plane",
]

_HOLE = re.compile(r"^([A-Za-z])(\d+)$")


def plane_to_world(uv: np.ndarray, tilt_deg: float) -> np.ndarray:
    """Wall-plane coordinates (N, 2) m -> points in the wall frame W (N, 3) m.

    ``X_W = (u, v cos θ, v sin θ)`` for an overhang of θ = ``tilt_deg`` (see ``_config``).

    >>> plane_to_world(np.array([[1.0, 2.0]]), 0.0)
    array([[1., 2., 0.]])
    """
    uv = np.asarray(uv, float)
    if uv.ndim != 2 or uv.shape[1] != 2:
        raise ValueError(f'Parameter "uv" must have shape (N, 2), got {uv.shape}')
    theta = np.radians(tilt_deg)
    return np.stack([uv[:, 0], uv[:, 1] * np.cos(theta), uv[:, 1] * np.sin(theta)], axis=1)


def world_to_plane(xyz: np.ndarray, tilt_deg: float) -> np.ndarray:
    """Inverse of :func:`plane_to_world` for points on the plane: (N, 3) m -> (N, 2) m."""
    xyz = np.asarray(xyz, float)
    if xyz.ndim != 2 or xyz.shape[1] != 3:
        raise ValueError(f'Parameter "xyz" must have shape (N, 3), got {xyz.shape}')
    theta = np.radians(tilt_deg)
    return np.stack([xyz[:, 0], xyz[:, 1] * np.cos(theta) + xyz[:, 2] * np.sin(theta)], axis=1)


#: Beyond this (degrees from vertical) the wall is a roof: "up along the wall" is no longer defined.
MAX_WALL_TILT_DEG = 80.0


def wall_rotation(normal: np.ndarray) -> np.ndarray:
    """R (3, 3), W <- V, of the wall with outward ``normal`` (3,) in W (any length > 0).

    Raises
    ------
    ConfigError
        A zero normal, or a wall tilted more than ``MAX_WALL_TILT_DEG`` from vertical.
    """
    n = np.asarray(normal, float)
    norm = float(np.linalg.norm(n))
    if not np.isfinite(norm) or norm < 1e-9:
        raise ConfigError(f"wall_normal {tuple(n)} is not a direction; give the wall's outward normal, e.g. [0, 0, 1]")
    n = n / norm
    up = np.array([0.0, 1.0, 0.0]) - n[1] * n
    if np.linalg.norm(up) < np.sin(np.deg2rad(90.0 - MAX_WALL_TILT_DEG)):
        raise ConfigError(f"wall_normal {tuple(np.round(n, 3))} is more than {MAX_WALL_TILT_DEG:.0f}° from "
                          "horizontal: a roof is not modelled; give a wall's outward normal")  # fmt: skip
    up /= np.linalg.norm(up)
    return np.column_stack([np.cross(up, n), up, n])


def wall_normal(tilt_deg: float) -> np.ndarray:
    """Unit normal (3,) of the wall plane in W, pointing out of the wall towards the climber."""
    theta = np.radians(tilt_deg)
    return np.array([0.0, -np.sin(theta), np.cos(theta)])


def hole_uv(grid: GridConfig, name: str) -> np.ndarray:
    """Wall-plane coordinates (2,) m of a grid hole named ``<column><row>``, e.g. ``"K18"``.

    Raises
    ------
    ConfigError
        If the name is not a hole of ``grid``.
    """
    match = _HOLE.match(name.strip())
    col = match and grid.columns.upper().find(match.group(1).upper())
    if not match or col < 0 or not 1 <= int(match.group(2)) <= grid.rows:
        raise ConfigError(
            f"wall.yaml: hole {name!r} is not on the grid (columns {grid.columns[0]}-{grid.columns[-1]}, "
            f"rows 1-{grid.rows}); check references.points[].hole"
        )
    row = int(match.group(2))
    du, dv = grid.spacing_m
    return np.array([grid.origin_uv_m[0] + col * du, grid.origin_uv_m[1] + (row - 1) * dv])


def grid_holes(grid: GridConfig) -> tuple[list[str], np.ndarray]:
    """All hole names (column-major: A1, A2, ...) and their wall-plane coordinates (H, 2) m."""
    names = [f"{c}{r}" for c in grid.columns for r in range(1, grid.rows + 1)]
    return names, np.array([hole_uv(grid, n) for n in names])
