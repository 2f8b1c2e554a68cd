"""The wall's own frame: where a tilted wall is the plane z = 0 and "up" runs along it.

W is gravity-aligned (x right, y up, z out of a vertical wall). A planar wall through the point o
(``Route.wall_point``; W's origin for planar walls) with outward normal n (an overhang:
n = (0, −sin θ, cos θ)) has its own frame V, with axes x_V = y_V × n, y_V = up along the wall (+y
projected onto the plane), z_V = n; ``wall_rotation`` is the rotation R whose columns are those
axes, so a point is ``p_W = R p_V + o``. The kinematic stages (keyposes, trajectory) solve in V,
where every wall is the vertical plane z = 0 they were built for, and hand their results back in
W; gravity, and so the dynamics, stays in W.
"""

from __future__ import annotations

import numpy as np

from pipeline.route._schema import Route
from pipeline.wall._geometry import MAX_WALL_TILT_DEG, wall_rotation

__all__ = ["MAX_WALL_TILT_DEG", "route_in_wall_frame", "route_turned_onto", "wall_rotation"]


def route_in_wall_frame(route: Route) -> tuple[Route, np.ndarray, np.ndarray]:
    """``route`` with its holds (positions, normals) and CoM hints in the wall's frame V (its
    ``wall_normal`` then (0, 0, 1), its ``wall_point`` 0); R, W <- V, and the origin o of V in W."""
    R, o = wall_rotation(route.wall_normal), np.asarray(route.wall_point, float)
    exact = {"wall_normal": (0.0, 0.0, 1.0), "wall_point": (0.0, 0.0, 0.0)}  # by construction, not by rounding
    return _moved(route, R.T, -R.T @ o).model_copy(update=exact), R, o


def route_turned_onto(route: Route, normal: np.ndarray) -> Route:
    """``route`` turned from its wall onto the wall through the same point with outward ``normal``:
    its holds (positions, normals) and CoM hints go with the wall (e.g. a vertical boulder set on
    a 40° board: ``normal = pipeline.wall.wall_normal(40)``)."""
    on_wall, _, o = route_in_wall_frame(route)
    return _moved(on_wall, wall_rotation(normal), o)


def _moved(route: Route, rotation: np.ndarray, shift: np.ndarray) -> Route:
    """``route`` with every point p moved to ``rotation @ p + shift`` and every direction turned by
    ``rotation``: holds, their normals, CoM hints, the wall's point and normal, its other faces."""
    point = lambda p: tuple(float(c) for c in rotation @ np.asarray(p, float) + shift)  # noqa: E731
    turn = lambda v: tuple(float(c) for c in rotation @ np.asarray(v, float))  # noqa: E731
    maybe = lambda v, f: None if v is None else f(v)  # noqa: E731
    holds = [h.model_copy(update={"position": point(h.position), "normal": maybe(h.normal, turn)}) for h in route.holds]
    sets = [cs.model_copy(update={"com": maybe(cs.com, point)}) for cs in route.contact_sets]
    faces = [f.model_copy(update={"normal": turn(f.normal), "point": point(f.point)}) for f in route.faces]
    update = {"holds": tuple(holds), "contact_sets": tuple(sets), "wall_normal": turn(route.wall_normal),
              "wall_point": point(route.wall_point), "faces": tuple(faces)}  # fmt: skip
    return route.model_copy(update=update)
