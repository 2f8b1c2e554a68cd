"""Synthetic wall clips with exact truth: a textured plywood wall seen by a known pinhole camera.

Used by the tests (and usable by the synthetic-world renderer) to check the wall stage against
ground truth. The wall texture is an image of the wall plane: texel (x, y) = (u ppm, (H - v) ppm)
for wall-plane coordinates (u, v) m of a wall H m high. A camera is ``(K, camera_R_world,
camera_t_world)``; a wall point X_W projects to ``K (R X_W + t)``.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from pipeline.synth import write_mp4
from pipeline.wall._config import CharucoConfig, MarkerConfig

__all__ = ["Camera", "WallTexture", "look_at_wall", "make_wall_texture", "render_view", "write_clip"]


@dataclass(frozen=True)
class Camera:
    """A pinhole camera: intrinsics K (3, 3), rotation camera_R_world (3, 3), translation (3,) m, size (w, h)."""

    K: np.ndarray
    R: np.ndarray
    t: np.ndarray
    size: tuple[int, int]

    def image_H_plane(self, tilt_deg: float) -> np.ndarray:  # noqa: N802
        """Homography (3, 3): wall-plane (u, v) m -> pixels of this camera."""
        theta = np.radians(tilt_deg)
        e_u, e_v = np.array([1.0, 0, 0]), np.array([0, np.cos(theta), np.sin(theta)])
        H = self.K @ np.column_stack([self.R @ e_u, self.R @ e_v, self.t])
        return H / H[2, 2]


@dataclass(frozen=True)
class WallTexture:
    """The wall's image: (H, W, 3) uint8 BGR at ``ppm`` texels per metre; ``texture_H_plane`` (3, 3)."""

    image: np.ndarray
    ppm: float

    @property
    def texture_H_plane(self) -> np.ndarray:  # noqa: N802
        h = self.image.shape[0]
        return np.array([[self.ppm, 0, -0.5], [0, -self.ppm, h - 0.5], [0, 0, 1.0]])


def look_at_wall(
    position_W: np.ndarray, *, yaw_deg: float, pitch_deg: float, f_px: float, size: tuple[int, int]
) -> Camera:
    """A camera at ``position_W`` (3,) m facing the wall (-z), turned by yaw (left +) and pitch (up +)."""
    camera_axes_W = np.array([[1.0, 0, 0], [0, -1.0, 0], [0, 0, -1.0]]).T  # columns: x right, y down, z forward
    yaw, pitch = np.radians(yaw_deg), np.radians(pitch_deg)
    R_yaw = np.array([[np.cos(yaw), 0, np.sin(yaw)], [0, 1, 0], [-np.sin(yaw), 0, np.cos(yaw)]])
    R_pitch = np.array([[1, 0, 0], [0, np.cos(pitch), -np.sin(pitch)], [0, np.sin(pitch), np.cos(pitch)]])
    world_R_camera = R_yaw @ R_pitch @ camera_axes_W
    K = np.array([[f_px, 0, size[0] / 2 - 0.5], [0, f_px, size[1] / 2 - 0.5], [0, 0, 1]])
    R = world_R_camera.T
    return Camera(K, R, -R @ np.asarray(position_W, float), size)


def make_wall_texture(
    width_m: float, height_m: float, *, ppm: float = 200.0, seed: int = 0, markers: Iterable[MarkerConfig] = (),
    dictionary: str = "DICT_4X4_50", charuco: CharucoConfig | None = None,
) -> WallTexture:  # fmt: skip
    """Plywood-like texture: noise, wood grain, 1.22 x 2.44 m panel joints, holds, markers, a ChArUco board."""
    rng = np.random.default_rng(seed)
    w, h = round(width_m * ppm), round(height_m * ppm)
    base = 0.7 * _fbm(rng, h, w) + 0.12 * _grain(rng, h, w) + 0.1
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
    big_H_tex = S @ camera.image_H_plane(tilt_deg) @ np.linalg.inv(texture.texture_H_plane)
    big = cv2.warpPerspective(texture.image, big_H_tex, (w * supersample, h * supersample), flags=cv2.INTER_LINEAR)
    return cv2.resize(big, (w, h), interpolation=cv2.INTER_AREA)


def write_clip(path: Path, frames: Iterable[np.ndarray], *, fps: int = 25, crf: int = 16) -> None:
    """Encode BGR frames (h, w, 3) uint8 as an H.264 MP4, bit-exact from run to run.

    The synthetic world's encoder (:func:`pipeline.synth.write_mp4`: one x264 thread, no macroblock
    tree, whose code reads uninitialised heap memory: 4 different clips in 6 runs with it).
    """
    write_mp4(Path(path), frames, fps=fps, crf=crf, preset="medium")


def _fbm(rng: np.random.Generator, h: int, w: int) -> np.ndarray:
    out = np.zeros((h, w), np.float32)
    for octave, cells in enumerate((4, 16, 64, 256, 1024)):
        small = rng.random((max(2, h * cells // max(h, w)), cells)).astype(np.float32)
        out += cv2.resize(small, (w, h), interpolation=cv2.INTER_CUBIC) * 0.75**octave
    return (out - out.min()) / (out.max() - out.min())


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
    """Paint an ArUco marker (with a white quiet zone) upright at its wall position."""
    from pipeline.wall._references import marker_corners_uv

    dic = cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, dictionary))
    cells = dic.markerSize + 2  # whole pixels per bit cell, else generateImageMarker makes the cells uneven
    side = cells * max(2, round(marker.size_m * texture.ppm / cells))
    tile = cv2.aruco.generateImageMarker(dic, marker.id, side)
    border = side // 4
    tile = cv2.copyMakeBorder(tile, border, border, border, border, cv2.BORDER_CONSTANT, value=255)
    src = np.array([[0, 0], [side, 0], [side, side], [0, side]], np.float32) + border - 0.5
    _paste_tile(texture, tile, src, marker_corners_uv(marker))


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
    _paste_tile(texture, tile, src, local @ rot.T + np.asarray(config.top_left_uv_m, float))


def _paste_tile(texture: WallTexture, tile: np.ndarray, src: np.ndarray, uv: np.ndarray) -> None:
    """Warp ``tile`` (its corners ``src`` (4, 2), px) onto the texture at the wall points ``uv`` (4, 2), m."""
    dst = (np.hstack([uv, np.ones((4, 1))]) @ texture.texture_H_plane.T)[:, :2].astype(np.float32)
    M = cv2.getPerspectiveTransform(src, dst)
    h, w = texture.image.shape[:2]
    warped = cv2.warpPerspective(tile, M, (w, h), flags=cv2.INTER_AREA, borderValue=0)
    area = cv2.warpPerspective(np.full_like(tile, 255), M, (w, h), flags=cv2.INTER_NEAREST, borderValue=0) > 0
    texture.image[area] = warped[area, None]
