"""Limb points off the wall plane: the camera ray of a hand or foot meets the hold, not the wall.

A hand or foot on a hold touches the hold's grip point, ``protrusion`` out of the wall (route files
and the synthetic renderer put hold points 4 cm out). A homography maps a pixel to where its camera
ray meets the wall plane, which lies behind the limb: the point slides away from the camera's foot
point on the wall by ``protrusion / distance`` of its distance from it (1-2 cm for a hand 1.2 m above
a camera 4 m from the wall). Knowing the camera centre ``C`` (wall-plane coordinates ``(u, v)`` and
distance ``w`` from the plane), the ray through the plane point ``Q`` meets the plane at height
``d`` at ``Q + (C_uv - Q) d / w``.

The centre comes from the homography ``image_H_wall ∝ K [r1 r2 t]`` with a pinhole ``K`` (square
pixels, principal point at the image centre) whose focal length is estimated from the homographies
themselves (Zhang 2000: ``r1 ⟂ r2`` and ``|r1| = |r2|`` give ``f``); a clip whose homographies do
not constrain ``f`` (a camera facing the wall square on) uses the prior field of view.
"""

from __future__ import annotations

import numpy as np

from pipeline.wall import WallModel, plane_to_world
from pipeline.wall._camera import focal_length_px, plane_poses

__all__ = ["camera_centres", "focal_length_px", "map_off_wall", "off_wall"]


def camera_centres(wall_H_image: np.ndarray, mapped: np.ndarray, size: tuple[int, int], focal_px: float) -> np.ndarray:
    """Camera centre of every frame (N, 3): wall-plane ``(u, v)`` m and distance from the plane m.

    From ``image_H_wall = inv(wall_H_image) ∝ K [r1 r2 t]``, ``K`` with ``focal_px`` and the
    principal point at the image centre (``size`` (width, height) px); NaN for unmapped frames.
    """
    out = np.full((len(wall_H_image), 3), np.nan)
    ok = mapped & np.isfinite(wall_H_image).all(axis=(1, 2))
    if not ok.any():
        return out
    R, t = plane_poses(wall_H_image[ok], size, focal_px)  # camera_R_plane (not re-orthonormalised); centre -R^T t
    centre = -np.einsum("nji,nj->ni", R, t)
    centre[:, 2] = np.abs(centre[:, 2])  # the camera is on the climber's side of the wall
    out[ok] = centre
    return out


def off_wall(uv: np.ndarray, centres: np.ndarray, protrusion_m: float) -> np.ndarray:
    """Where the camera rays through wall-plane points ``uv`` (N, K, 2) meet the plane ``protrusion_m``
    out of the wall, in plane coordinates (N, K, 2) m; ``centres`` (N, 3) from :func:`camera_centres`."""
    c = centres[:, None, :]
    return uv + (c[..., :2] - uv) * (protrusion_m / c[..., 2:3])


def map_off_wall(wall: WallModel, limbs_px: np.ndarray, size: tuple[int, int], protrusion_m: float,
                 prior_hfov_deg: float) -> np.ndarray:  # fmt: skip
    """Limb pixels (N, K, ≥2) of every frame -> points ``protrusion_m`` out of a planar wall (N, K, 3) m in W.

    Each pixel's camera ray (centre from :func:`camera_centres`, focal length from
    :func:`focal_length_px` of the clip's homographies, ``size`` (width, height) px) is met with the
    plane ``protrusion_m`` out of the wall; NaN where the frame is unmapped.

    Raises
    ------
    ValueError
        If ``limbs_px`` is not (N, K, ≥2) for the wall's N frames.
    """
    H = wall.wall_H_image
    if limbs_px.ndim != 3 or limbs_px.shape[2] < 2 or len(limbs_px) != len(H):
        raise ValueError(f"limb pixels must be (N, K, >=2) for the wall's N={len(H)} frames, got {limbs_px.shape}")
    uv = np.einsum("nij,nkj->nki", H, np.concatenate([limbs_px[..., :2], np.ones((*limbs_px.shape[:-1], 1))], -1))
    uv = uv[..., :2] / uv[..., 2:3]
    centres = camera_centres(H, wall.mapped, size, focal_length_px(H, wall.mapped, size, prior_hfov_deg))
    uv = off_wall(uv, centres, protrusion_m)
    xyz = plane_to_world(uv.reshape(-1, 2), wall.tilt_deg).reshape((*uv.shape[:-1], 3))
    xyz = xyz + protrusion_m * wall.normal
    xyz[~wall.mapped] = np.nan
    return xyz
