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

from pipeline.errors import ConfigError
from pipeline.route._schema import Route

__all__ = ["MAX_WALL_TILT_DEG", "route_in_wall_frame", "route_turned_onto", "wall_rotation"]

#: Beyond this the wall is a roof: "up along the wall" is no longer defined.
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


def route_in_wall_frame(route: Route) -> tuple[Route, np.ndarray, np.ndarray]:
    """``route`` with its holds (positions, normals) and CoM hints in the wall's frame V (its
    ``wall_normal`` then (0, 0, 1), its ``wall_point`` 0); R, W <- V, and the origin o of V in W."""
    R, o = wall_rotation(route.wall_normal), np.asarray(route.wall_point, float)
    to_v = lambda p: tuple(float(c) for c in R.T @ (np.asarray(p, float) - o))  # noqa: E731
    turn = lambda v: tuple(float(c) for c in R.T @ np.asarray(v, float))  # noqa: E731
    holds = [h.model_copy(update={"position": to_v(h.position), "normal": None if h.normal is None else turn(h.normal)})
             for h in route.holds]  # fmt: skip
    sets = [cs.model_copy(update={"com": None if cs.com is None else to_v(cs.com)}) for cs in route.contact_sets]
    update = {"holds": tuple(holds), "contact_sets": tuple(sets), "wall_normal": (0.0, 0.0, 1.0),
              "wall_point": (0.0, 0.0, 0.0)}  # fmt: skip
    return route.model_copy(update=update), R, o


def route_turned_onto(route: Route, normal: np.ndarray) -> Route:
    """``route`` turned from its wall onto the wall through the same point with outward ``normal``:
    its holds (positions, normals) and CoM hints go with the wall (e.g. a vertical boulder set on
    a 40° board: ``normal = pipeline.wall.wall_normal(40)``)."""
    on_wall, _, o = route_in_wall_frame(route)
    R = wall_rotation(normal)
    to_w = lambda p: tuple(float(c) for c in R @ np.asarray(p, float) + o)  # noqa: E731
    turn = lambda v: tuple(float(c) for c in R @ np.asarray(v, float))  # noqa: E731
    holds = [h.model_copy(update={"position": to_w(h.position), "normal": None if h.normal is None else turn(h.normal)})
             for h in on_wall.holds]  # fmt: skip
    sets = [cs.model_copy(update={"com": None if cs.com is None else to_w(cs.com)}) for cs in on_wall.contact_sets]
    update = {"holds": tuple(holds), "contact_sets": tuple(sets), "wall_normal": tuple(R[:, 2]),
              "wall_point": tuple(o)}  # fmt: skip
    return route.model_copy(update=update)
