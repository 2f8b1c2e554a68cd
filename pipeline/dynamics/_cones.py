"""Polyhedral friction cones as facet-normal rows (thesis §3.3.2, eq. 3.7 / 4.14)."""

from __future__ import annotations

import numpy as np

from pipeline.errors import InputError
from pipeline.wall._geometry import wall_rotation

__all__ = ["cone_facets", "foot_normal", "hook_normal"]


def foot_normal(tilt_deg: float = 30.0, wall_normal: np.ndarray = (0.0, 0.0, 1.0)) -> np.ndarray:
    """Unit foot-contact normal: "up along the wall" tilted ``tilt_deg`` towards the wall's outward
    ``wall_normal`` (W; default a vertical wall, +z), as a foothold's standing surface faces.

    In the wall's own frame (``pipeline.wall.wall_rotation``) it is (0, cos t, sin t), the
    thesis' normal on a vertical wall; on a board overhanging by θ it turns with the board,
    (0, cos(t + θ), sin(t + θ)) in W, so a foot pushes out of the board more than up.
    """
    t = np.deg2rad(tilt_deg)
    return wall_rotation(wall_normal) @ np.array([0.0, np.cos(t), np.sin(t)])


def hook_normal(tilt_deg: float = 30.0, wall_normal: np.ndarray = (0.0, 0.0, 1.0)) -> np.ndarray:
    """Unit cone axis of a heel hook: "up along the wall" tilted ``tilt_deg`` *into* the wall.

    A heel hooked over a hold at hip height presses down on it and pulls the body towards it:
    the hold's reaction on the heel points up and into the wall, where a foot standing on a hold
    (``foot_normal``) can only push up and out. Same friction cone, mirrored about the wall's
    plane; toe hooks (a toe under a hold, pulling up) are not modelled.
    """
    t = np.deg2rad(tilt_deg)
    return wall_rotation(wall_normal) @ np.array([0.0, np.cos(t), -np.sin(t)])


def cone_facets(normal: np.ndarray, mu: float | np.ndarray, n_facets: int = 8) -> np.ndarray:
    """Outward unit normals of the facets of a pyramid inscribed in a Coulomb cone.

    A force f (N) is inside the cone iff ``cone_facets(...) @ f <= 0``; each row's value is the
    force's distance outside that facet (N), so ``max(0, max(F f))`` is the cone violation.

    Parameters
    ----------
    normal : ndarray, shape (..., 3)
        Contact normal (pointing from the hold into the limb, i.e. the direction of a push).
    mu : float or ndarray, shape (...)
        Friction coefficient (> 0), one per normal or one for all.
    n_facets : int
        3 to 8 facets.

    Returns
    -------
    ndarray, shape (..., n_facets, 3)
    """
    if not 3 <= n_facets <= 8:
        raise InputError(f"friction cone: n_facets must be 3..8, got {n_facets}")
    mu = np.asarray(mu, dtype=float)
    if not np.all(mu > 0.0):
        raise InputError(f"friction cone: mu must be > 0, got {mu.min()}")
    n = np.asarray(normal, dtype=float)
    n = n / np.linalg.norm(n, axis=-1, keepdims=True)
    helper = np.where(np.abs(n[..., :1]) < 0.9, [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    t1 = np.cross(n, helper)
    t1 /= np.linalg.norm(t1, axis=-1, keepdims=True)
    t2 = np.cross(n, t1)
    phi = 2.0 * np.pi * (np.arange(n_facets) + 0.5) / n_facets
    d = np.cos(phi)[:, None] * t1[..., None, :] + np.sin(phi)[:, None] * t2[..., None, :]
    rows = d - (mu[..., None, None] * np.cos(np.pi / n_facets)) * n[..., None, :]
    return rows / np.linalg.norm(rows, axis=-1, keepdims=True)
