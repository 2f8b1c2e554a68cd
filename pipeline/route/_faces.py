"""Walls of several planar faces (a dihedral): how far a point is in front of them, and which face a hold is on.

The faces (``Route.planes``: the wall plane, then ``Route.faces``) meet in concave corners, so
the space in front of the wall is the intersection of the half-spaces in front of each face: a
point's clearance is its smallest distance in front of any face. Arêtes (convex corners) would
need the union instead, and are not modelled.
"""

from __future__ import annotations

import numpy as np

from pipeline.route._schema import Route

__all__ = ["height_in_front", "hold_faces", "lowest_plane"]


def lowest_plane(p: np.ndarray, normals: np.ndarray, offsets: np.ndarray) -> tuple[float, np.ndarray]:
    """Distance (m) of the point ``p`` (3,) in front of the face it is least in front of, and that
    face's outward normal (3,); ``normals`` (n_p, 3), ``offsets`` (n_p,) from ``Route.planes``."""
    gaps = normals @ p - offsets
    i = int(np.argmin(gaps))
    return float(gaps[i]), normals[i]


def height_in_front(
    p: np.ndarray, Jp: np.ndarray, planes: tuple[np.ndarray, np.ndarray] | None
) -> tuple[float, np.ndarray]:
    """How far ``p`` (3,) is in front of the wall — the plane z = 0 when ``planes`` is None, else the
    face it is least in front of — and that distance's Jacobian row from ``Jp`` (3, n), the point's."""
    if planes is None:
        return p[2], Jp[2]
    gap, n = lowest_plane(p, *planes)
    return gap, n @ Jp


def hold_faces(route: Route) -> np.ndarray:
    """Outward normal (n_h, 3) of the face each hold is on: the plane nearest its contact point."""
    normals, offsets = route.planes()
    gaps = np.abs(route.hold_positions() @ normals.T - offsets)
    return normals[gaps.argmin(axis=1)]
