"""The wall's texture: plywood panels (1.22 m x 2.44 m) with dark joints, T-nut holes, ArUco markers.

The texture is an image of the wall plane: texel (x, y) has its centre at
``u = u_min + (x + 0.5) / ppm``, ``v = v_max - (y + 0.5) / ppm`` (see :func:`texture_H_plane`).
"""

from __future__ import annotations

import cv2
import numpy as np

from pipeline.synth._paint import fbm, paint_aruco
from pipeline.synth._scene_wall import PANEL_SIZE_M, MarkerItem, SceneWall

__all__ = ["make_texture", "panel_corners_uv", "texture_H_plane"]

_JOINT_M = 0.008  # width of the dark gap between panels, m
_TNUT_PITCH_M = 0.2  # T-nut hole grid, m
_JOINT_BGR = (38, 45, 52)


def texture_H_plane(spec: SceneWall) -> np.ndarray:  # noqa: N802
    """Homography (3, 3): wall-plane (u, v) m -> texel (x, y)."""
    p = spec.ppm
    return np.array([[p, 0.0, -spec.u_range_m[0] * p - 0.5], [0.0, -p, spec.v_range_m[1] * p - 0.5], [0, 0, 1.0]])


def panel_corners_uv(spec: SceneWall) -> np.ndarray:
    """Panel corners inside the wall (incl. its border), shape (P, 2), (u, v) m, row-major from bottom-left."""
    us = _grid_lines(spec.panel_origin[0], PANEL_SIZE_M[0], spec.u_range_m)
    vs = _grid_lines(spec.panel_origin[1], PANEL_SIZE_M[1], spec.v_range_m)
    return np.array([(u, v) for v in vs for u in us], dtype=float)


def _grid_lines(origin: float, pitch: float, span: tuple[float, float]) -> np.ndarray:
    k0, k1 = np.ceil((span[0] - origin) / pitch - 1e-9), np.floor((span[1] - origin) / pitch + 1e-9)
    return np.round(origin + np.arange(k0, k1 + 1) * pitch, 9)


def make_texture(spec: SceneWall, seed: int) -> np.ndarray:
    """The wall texture, (H, W, 3) uint8 BGR, deterministic in ``seed``."""
    rng = np.random.default_rng([seed, 101])
    w = round((spec.u_range_m[1] - spec.u_range_m[0]) * spec.ppm)
    h = round((spec.v_range_m[1] - spec.v_range_m[0]) * spec.ppm)
    image = _plywood(rng, h, w, spec)
    _tnuts(image, spec, rng)
    _joints(image, spec)
    for marker in spec.markers.items if spec.markers else ():
        _marker(image, spec, marker)
    return image


def _plywood(rng: np.random.Generator, h: int, w: int, spec: SceneWall) -> np.ndarray:
    """Per-panel tone and vertical grain over multi-scale noise."""
    noise = fbm(rng, h, w, cells=(3, 12, 48, 192, 768), decay=0.6)
    warp = cv2.resize(rng.random((max(2, h // 60), max(2, w // 60))).astype(np.float32), (w, h),
                      interpolation=cv2.INTER_CUBIC)  # fmt: skip
    x = np.arange(w, dtype=np.float32)[None, :] / spec.ppm
    grain = 0.5 + 0.5 * np.sin(x * 170.0 + warp * 25.0 + noise * 5.0)
    base = 0.6 * noise + 0.07 * grain
    panel = _panel_index(h, w, spec)
    tone = rng.uniform(-0.08, 0.08, panel.max() + 1).astype(np.float32)[panel]
    base = base + tone
    bgr = np.stack([base * 120 + 95, base * 150 + 120, base * 170 + 150], axis=2)
    return np.clip(bgr, 0, 255).astype(np.uint8)


def _panel_index(h: int, w: int, spec: SceneWall) -> np.ndarray:
    u = spec.u_range_m[0] + (np.arange(w) + 0.5) / spec.ppm
    v = spec.v_range_m[1] - (np.arange(h) + 0.5) / spec.ppm
    iu = np.floor((u - spec.panel_origin[0]) / PANEL_SIZE_M[0]).astype(int)
    iv = np.floor((v - spec.panel_origin[1]) / PANEL_SIZE_M[1]).astype(int)
    iu, iv = iu - iu.min(), iv - iv.min()
    return iv[:, None] * (iu.max() + 1) + iu[None, :]


def _to_texel(spec: SceneWall, uv: np.ndarray) -> np.ndarray:
    uv1 = np.column_stack([uv, np.ones(len(uv))])
    return (uv1 @ texture_H_plane(spec).T)[:, :2]


def _joints(image: np.ndarray, spec: SceneWall) -> None:
    thick = max(1, round(_JOINT_M * spec.ppm))
    h, w = image.shape[:2]
    for u in _grid_lines(spec.panel_origin[0], PANEL_SIZE_M[0], spec.u_range_m):
        x = round(_to_texel(spec, np.array([[u, 0.0]]))[0, 0])
        cv2.line(image, (x, 0), (x, h - 1), _JOINT_BGR, thick)
    for v in _grid_lines(spec.panel_origin[1], PANEL_SIZE_M[1], spec.v_range_m):
        y = round(_to_texel(spec, np.array([[0.0, v]]))[0, 1])
        cv2.line(image, (0, y), (w - 1, y), _JOINT_BGR, thick)


def _tnuts(image: np.ndarray, spec: SceneWall, rng: np.random.Generator) -> None:
    """Staggered grid of dark T-nut holes (a few missing), radius 7 mm."""
    radius = max(1, round(0.007 * spec.ppm))
    us = np.arange(spec.u_range_m[0] + 0.1, spec.u_range_m[1], _TNUT_PITCH_M)
    vs = np.arange(spec.v_range_m[0] + 0.1, spec.v_range_m[1], _TNUT_PITCH_M)
    for j, v in enumerate(vs):
        pts = np.column_stack([us + (0.1 if j % 2 else 0.0), np.full(len(us), v)])
        keep = rng.random(len(pts)) > 0.1
        for x, y in _to_texel(spec, pts[keep]):
            cv2.circle(image, (round(x), round(y)), radius, (25, 28, 32), -1, cv2.LINE_AA)


def _marker(image: np.ndarray, spec: SceneWall, marker: MarkerItem) -> None:
    """An upright ArUco marker with a white quiet zone, drawn exactly at its wall position."""
    cu, cv_, half = *marker.centre_uv_m, marker.size_m / 2
    corners_uv = np.array([[cu - half, cv_ + half], [cu + half, cv_ + half], [cu + half, cv_ - half],
                           [cu - half, cv_ - half]])  # fmt: skip
    name = spec.markers.dictionary if spec.markers else "DICT_4X4_50"
    paint_aruco(image, texture_H_plane(spec), marker.id, corners_uv, size_m=marker.size_m, ppm=spec.ppm,
                dictionary=name)  # fmt: skip
