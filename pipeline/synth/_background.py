"""The wall (texture + shading) and its holds seen by one camera, on an undistorted canvas.

Planar walls are drawn with ``cv2.warpPerspective`` of the texture (the image <- wall map is an
exact homography); other walls by casting one ray per pixel onto the surface and ``cv2.remap``.
A texture pyramid level is picked so that about one texel falls on one pixel.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from pipeline.synth._camera import plane_homography
from pipeline.synth._raycast import Canvas, Primitive, draw_primitives
from pipeline.synth._surface import WallSurface
from pipeline.synth._texture import texture_H_plane

__all__ = ["OUTSIDE_BGR", "WallLook", "draw_wall", "make_wall_look"]

#: Colour where no wall is seen (floor mats, gym), BGR.
OUTSIDE_BGR = (70, 62, 55)


@dataclass(frozen=True)
class WallLook:
    """What the wall looks like: surface, texture pyramid (level 0 = full), hold primitives, light."""

    surface: WallSurface
    pyramid: tuple[np.ndarray, ...]
    holds: tuple[Primitive, ...]
    light_W: np.ndarray  # noqa: N815 (a direction in the wall frame W)
    ambient: float


def make_wall_look(surface: WallSurface, texture: np.ndarray, holds: list[Primitive], light_W, ambient: float
                   ) -> WallLook:  # fmt: skip
    """Precompute the texture pyramid (6 levels) and the unit light direction."""
    light = np.asarray(light_W, float)
    light = light / np.linalg.norm(light)
    if surface.is_planar:  # constant shading: bake it into the texture
        shade = ambient + (1 - ambient) * max(0.0, float(surface.normal(np.zeros((1, 2)))[0] @ light))
        texture = cv2.convertScaleAbs(texture, alpha=shade)
    levels = [texture]
    while len(levels) < 6 and min(levels[-1].shape[:2]) > 32:
        levels.append(cv2.pyrDown(levels[-1]))
    return WallLook(surface, tuple(levels), tuple(holds), light, ambient)


def _level_H(level: int) -> np.ndarray:  # noqa: N802
    """Texel coordinates at pyramid ``level`` from level-0 texel coordinates."""
    k = 0.5**level
    return np.array([[k, 0, 0.5 * k - 0.5], [0, k, 0.5 * k - 0.5], [0, 0, 1.0]])


def _pick_level(texels_per_pixel: float, n_levels: int) -> int:
    return int(np.clip(np.floor(np.log2(max(texels_per_pixel, 1e-9)) + 0.3), 0, n_levels - 1))


def draw_wall(look: WallLook, canvas: Canvas, camera_R_world: np.ndarray, camera_t_world: np.ndarray) -> None:
    """Fill ``canvas`` (colour, depth, ids = 0) with the shaded wall, then ray-cast the holds into it."""
    if look.surface.is_planar:
        _planar(look, canvas, camera_R_world, camera_t_world)
    else:
        _curved(look, canvas, camera_R_world, camera_t_world)
    draw_primitives(canvas, list(look.holds), camera_R_world, camera_t_world, look.light_W, look.ambient)


def _shade(look: WallLook, normals_W: np.ndarray) -> np.ndarray:
    return look.ambient + (1 - look.ambient) * np.clip(normals_W @ look.light_W, 0.0, 1.0)


def _planar(look: WallLook, canvas: Canvas, R: np.ndarray, t: np.ndarray) -> None:
    H = plane_homography(canvas.K, R, t, look.surface.plane_basis())
    canvas_H_tex = H @ np.linalg.inv(texture_H_plane(look.surface.spec))
    h, w = canvas.depth.shape
    centre = np.linalg.inv(canvas_H_tex) @ np.array([(w - 1) / 2, (h - 1) / 2, 1.0])
    J = _jacobian(canvas_H_tex, centre[:2] / centre[2])
    level = _pick_level(1.0 / np.sqrt(max(abs(np.linalg.det(J)), 1e-12)), len(look.pyramid))
    M = canvas_H_tex @ np.linalg.inv(_level_H(level))
    bg = cv2.warpPerspective(look.pyramid[level], M, (w, h), flags=cv2.INTER_LINEAR,
                             borderMode=cv2.BORDER_CONSTANT, borderValue=OUTSIDE_BGR)  # fmt: skip
    canvas.colour[:] = bg
    canvas.depth[:] = np.inf
    canvas.ids[:] = 0


def _jacobian(H: np.ndarray, p: np.ndarray) -> np.ndarray:
    """d(H p)/dp (2, 2) of a homography at point p (2,)."""
    x = H @ np.array([p[0], p[1], 1.0])
    return (H[:2, :2] * x[2] - np.outer(x[:2], H[2, :2])) / x[2] ** 2


def _curved(look: WallLook, canvas: Canvas, R: np.ndarray, t: np.ndarray) -> None:
    h, w = canvas.depth.shape
    dirs_W = canvas.rays.reshape(-1, 3) @ R  # R^T d for each ray
    s, uv = look.surface.intersect(-R.T @ t, dirs_W)
    hit = np.isfinite(s)
    tex = np.column_stack([uv, np.ones(len(uv))]) @ texture_H_plane(look.surface.spec).T
    dist = float(np.median(s[hit])) if hit.any() else 1.0
    level = _pick_level(look.surface.spec.ppm * dist / canvas.K[0, 0], len(look.pyramid))
    tex = tex @ _level_H(level).T
    maps = tex[:, :2].reshape(h, w, 2).astype(np.float32)
    bg = cv2.remap(look.pyramid[level], maps[..., 0], maps[..., 1], cv2.INTER_LINEAR,
                   borderMode=cv2.BORDER_CONSTANT, borderValue=OUTSIDE_BGR)  # fmt: skip
    shade = np.where(hit, _shade(look, look.surface.normal(uv)), 1.0).reshape(h, w, 1)
    colour = bg.astype(np.float32)
    colour[~hit.reshape(h, w)] = OUTSIDE_BGR
    canvas.colour[:] = colour * np.where(hit.reshape(h, w, 1), shade, 1.0)
    canvas.depth[:] = s.reshape(h, w)
    canvas.ids[:] = 0
