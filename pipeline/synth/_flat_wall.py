"""A flat textured wall seen by a known pinhole camera: quick synthetic views with exact truth.

Used by the wall and contacts tests (and ``scripts/bench_wall.py``) to check those stages against
ground truth without the full synthetic world. The wall texture is an image of the wall plane:
texel (x, y) = (u ppm, (H - v) ppm) for wall-plane coordinates (u, v) m of a wall H m high. The
wall plane passes through the origin of W, tilted by ``tilt_deg`` about the x axis (top towards +z).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import cv2
import numpy as np

from pipeline.synth._camera import Camera, look_at, pinhole
from pipeline.synth._paint import fbm, paint_aruco, paste_tile

if TYPE_CHECKING:
    from pipeline.wall._config import CharucoConfig, MarkerConfig

__all__ = ["WallTexture", "look_at_wall", "make_wall_texture", "render_view", "tilted_plane"]


@dataclass(frozen=True)
class WallTexture:
    """The wall's image: (H, W, 3) uint8 BGR at ``ppm`` texels per metre; ``texture_H_plane`` (3, 3)."""

    image: np.ndarray
    ppm: float

    @property
    def texture_H_plane(self) -> np.ndarray:  # noqa: N802
        h = self.image.shape[0]
        return np.array([[self.ppm, 0, -0.5], [0, -self.ppm, h - 0.5], [0, 0, 1.0]])


def tilted_plane(tilt_deg: float) -> np.ndarray:
    """Plane basis (3, 3) of the wall through the origin tilted by ``tilt_deg``: ``X = B (u, v, 1)``."""
    theta = np.radians(tilt_deg)
    return np.column_stack([[1.0, 0, 0], [0, np.cos(theta), np.sin(theta)], [0.0, 0, 0]])


def look_at_wall(
    position_W: np.ndarray, *, yaw_deg: float, pitch_deg: float, f_px: float, size: tuple[int, int]
) -> Camera:
    """A distortion-free camera at ``position_W`` (3,) m facing the wall (-z), turned by yaw (left +)
    and pitch (up +), no roll (:func:`pipeline.synth.look_at`); focal length ``f_px``, centred."""
    yaw, pitch = np.radians(yaw_deg), np.radians(pitch_deg)
    forward = np.array([-np.sin(yaw) * np.cos(pitch), np.sin(pitch), -np.cos(yaw) * np.cos(pitch)])
    position = np.asarray(position_W, float)
    R, t = look_at(position, position + forward)
    return Camera(pinhole(f_px, size), R, t, np.zeros(5), size)


def make_wall_texture(
    width_m: float, height_m: float, *, ppm: float = 200.0, seed: int = 0, markers: Iterable[MarkerConfig] = (),
    dictionary: str = "DICT_4X4_50", charuco: CharucoConfig | None = None,
) -> WallTexture:  # fmt: skip
    """Plywood-like texture: noise, wood grain, 1.22 x 2.44 m panel joints, holds, markers, a ChArUco board."""
    rng = np.random.default_rng(seed)
    w, h = round(width_m * ppm), round(height_m * ppm)
    base = 0.7 * fbm(rng, h, w, cells=(4, 16, 64, 256, 1024), decay=0.75) + 0.12 * _grain(rng, h, w) + 0.1
    image = np.stack([base * 150 + 40, base * 185 + 50, base * 215 + 40], axis=2)
    image = np.clip(image, 0, 255).astype(np.uint8)
    _panel_joints(image, ppm)
    _holds(image, rng, n=int(width_m * height_m * 3))
    texture = WallTexture(image, ppm)
    for marker in markers:
        _draw_marker(texture, marker, dictionary)
    if charuco is not None:
        _draw_charuco(texture, charuco)
    return texture


def render_view(texture: WallTexture, camera: Camera, *, tilt_deg: float = 0.0, supersample: int = 2) -> np.ndarray:
    """The camera's image (h, w, 3) uint8 of the textured wall (supersampled, then area-averaged)."""
    w, h = camera.size
    S = np.diag([supersample, supersample, 1.0])
    S[:2, 2] = (supersample - 1) / 2
    big_H_tex = S @ camera.image_H_plane(tilted_plane(tilt_deg)) @ np.linalg.inv(texture.texture_H_plane)
    big = cv2.warpPerspective(texture.image, big_H_tex, (w * supersample, h * supersample), flags=cv2.INTER_LINEAR)
    return cv2.resize(big, (w, h), interpolation=cv2.INTER_AREA)


def _grain(rng: np.random.Generator, h: int, w: int) -> np.ndarray:
    warp = cv2.resize(rng.random((8, 32)).astype(np.float32), (w, h), interpolation=cv2.INTER_CUBIC)
    y = np.arange(h, dtype=np.float32)[:, None]
    return 0.5 + 0.5 * np.sin(y * 0.35 + warp * 40.0)


def _panel_joints(image: np.ndarray, ppm: float) -> None:
    h, w = image.shape[:2]
    for x in np.arange(1.22 * ppm, w, 1.22 * ppm):
        cv2.line(image, (int(x), 0), (int(x), h), (30, 40, 45), max(1, int(0.006 * ppm)))
    for y in np.arange(h - 2.44 * ppm, 0, -2.44 * ppm):
        cv2.line(image, (0, int(y)), (w, int(y)), (30, 40, 45), max(1, int(0.006 * ppm)))


def _holds(image: np.ndarray, rng: np.random.Generator, n: int) -> None:
    h, w = image.shape[:2]
    for _ in range(n):
        centre = (int(rng.uniform(0, w)), int(rng.uniform(0, h)))
        axes = (int(rng.uniform(0.02, 0.06) * w / 4), int(rng.uniform(0.02, 0.06) * w / 4))
        colour = tuple(int(c) for c in rng.integers(0, 256, 3))
        cv2.ellipse(image, centre, axes, float(rng.uniform(0, 180)), 0, 360, colour, -1, cv2.LINE_AA)
        cv2.ellipse(image, centre, axes, 0, 0, 360, (20, 20, 20), 2, cv2.LINE_AA)


def _draw_marker(texture: WallTexture, marker: MarkerConfig, dictionary: str) -> None:
    from pipeline.wall._references import marker_corners_uv

    corners = marker_corners_uv(marker)
    paint_aruco(texture.image, texture.texture_H_plane, marker.id, corners, size_m=marker.size_m, ppm=texture.ppm,
                dictionary=dictionary)  # fmt: skip


def _draw_charuco(texture: WallTexture, config: CharucoConfig) -> None:
    """Paint a ChArUco board (with a white margin) at its wall position."""
    from pipeline.wall._references import charuco_board

    nx, ny = config.squares
    px_per_square = max(8, round(config.square_m * texture.ppm)) * 2
    board = charuco_board(config).generateImage((nx * px_per_square, ny * px_per_square), marginSize=0)
    border = px_per_square // 2
    tile = cv2.copyMakeBorder(board, border, border, border, border, cv2.BORDER_CONSTANT, value=255)
    w_b, h_b = nx * px_per_square, ny * px_per_square
    src = np.array([[0, 0], [w_b, 0], [w_b, h_b], [0, h_b]], np.float32) + border - 0.5
    a = np.radians(config.rotation_deg)
    rot = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    local = np.array([[0, 0], [nx, 0], [nx, -ny], [0, -ny]], float) * config.square_m
    paste_tile(
        texture.image, texture.texture_H_plane, tile, src, local @ rot.T + np.asarray(config.top_left_uv_m, float)
    )
