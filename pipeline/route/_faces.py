"""Walls of several planar faces (a dihedral): how far a point is in front of them, and which face a hold is on.

The faces (``Route.planes``: the wall plane, then ``Route.faces``) meet in concave corners, so
the space in front of the wall is the intersection of the half-spaces in front of each face: a
point's clearance is its smallest distance in front of any face. Arêtes (convex corners) would
need the union instead, and are not modelled.
"""

from __future__ import annotations

import numpy as np

from pipeline.route._schema import Route

__all__ = ["concave_faces", "height_in_front", "hold_faces", "lowest_plane", "wall_faces"]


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


def concave_faces(
    normals: np.ndarray, offsets: np.ndarray, sizes: np.ndarray, cloud: np.ndarray, tol_m: float = 0.03
) -> tuple[int, list[int]]:
    """Which of a wall's fitted planes the physics may take as faces meeting in concave corners.

    The planes are ``normals[i] · X + offsets[i] = 0`` (an SfM wall's, outward towards the cameras),
    ``sizes`` their inlier counts and ``cloud`` (P, 3) the points they were fitted to. Two faces meet
    in a concave corner (an open book) when the points of each, away from the other, lie in front of
    the other (median more than ``tol_m``); at an arête (a volume's edge, a bulge) they lie behind,
    and the space in front of the wall is no longer the intersection of the faces' half-spaces that
    ``height_in_front`` measures, so such a plane is left out.

    Returns
    -------
    main : int
        The largest plane (the route's ``wall_normal``).
    faces : list of int
        The other planes, largest first, each in a concave corner with the main plane and with every
        face kept before it.
    """
    normals, offsets, cloud = np.asarray(normals, float), np.asarray(offsets, float), np.asarray(cloud, float)
    height = cloud @ normals.T + offsets  # (P, n_p): signed distance in front of each plane
    near = np.abs(height) < tol_m
    order = [int(i) for i in np.argsort(-np.asarray(sizes), kind="stable")]
    main, kept = order[0], []

    def in_front(a: int, b: int) -> bool:  # b's own points, away from a, in front of a
        own = near[:, b] & ~near[:, a]
        return bool(own.sum() >= 10 and np.median(height[own, a]) > tol_m)

    for i in order[1:]:
        if all(in_front(j, i) and in_front(i, j) for j in (main, *kept)):
            kept.append(i)
    return main, kept


def wall_faces(wall) -> tuple[dict, ...]:
    """The route ``faces`` (``Face`` fields) of a wall artefact (``pipeline.wall.WallModel``): an SfM
    wall's planes in concave corners with its largest (``concave_faces``; the largest is the route's
    ``wall_normal``, as ``WallModel.normal``), a dihedral's second face; none for a planar wall."""
    surface = getattr(wall, "surface", None)
    if surface is None or len(surface.planes) < 2:
        return ()
    normals = np.array([p.normal for p in surface.planes], float)
    offsets = np.array([p.offset for p in surface.planes], float)
    _, faces = concave_faces(normals, offsets, np.array([p.inliers for p in surface.planes]), surface.cloud)
    # a plane n · X + offset = 0 holds the point -offset n
    return tuple({"normal": tuple(normals[i]), "point": tuple(-offsets[i] * normals[i]), "name": f"SfM face {i + 1}"}
                 for i in faces)  # fmt: skip
