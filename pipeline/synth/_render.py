"""One frame: wall + holds + climber on a supersampled undistorted canvas, then lens, blur and noise.

The canvas covers every undistorted position the distorted output needs; it is rendered at
``supersample`` times the resolution, area-averaged, remapped through the lens distortion, and
sensor noise is added. A static camera's wall and holds are drawn once and reused.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import cv2
import numpy as np

from pipeline.body import body_data, forward_kinematics
from pipeline.synth._background import WallLook, draw_wall
from pipeline.synth._camera import Camera
from pipeline.synth._figure import Figure, figure_primitives
from pipeline.synth._raycast import Canvas, draw_primitives
from pipeline.synth._scene import RenderSpec

__all__ = ["FrameRenderer", "make_renderer", "render_frame", "render_frame_with_ids"]


@dataclass
class FrameRenderer:
    """Precomputed geometry of the canvas and the scene's looks; ``cache`` keeps a static background."""

    look: WallLook
    figure: Figure | None
    spec: RenderSpec
    size: tuple[int, int]
    K_canvas: np.ndarray  # supersampled canvas intrinsics
    canvas_size: tuple[int, int]  # (w, h) of the 1x canvas
    rays: np.ndarray
    lens_map: tuple[np.ndarray, np.ndarray] | None
    seed: int = 0
    cache: dict = field(default_factory=dict)


def _lens_geometry(K: np.ndarray, dist: np.ndarray, size: tuple[int, int]):
    """Canvas offset/size (1x) and remap maps from distorted output pixels to canvas pixels."""
    w, h = size
    if not np.any(dist):
        return np.zeros(2), size, None
    xs, ys = np.meshgrid(np.arange(w, dtype=np.float64), np.arange(h, dtype=np.float64))
    pts = np.stack([xs.ravel(), ys.ravel()], axis=1).reshape(-1, 1, 2)
    crit = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 40, 1e-6)
    und = cv2.undistortPoints(pts, K, dist, None, None, K, crit).reshape(h, w, 2)
    lo = np.floor(und.reshape(-1, 2).min(axis=0)) - 2
    hi = np.ceil(und.reshape(-1, 2).max(axis=0)) + 2
    offset = -lo
    canvas = (int(hi[0] - lo[0]) + 1, int(hi[1] - lo[1]) + 1)
    maps = ((und[..., 0] + offset[0]).astype(np.float32), (und[..., 1] + offset[1]).astype(np.float32))
    return offset, canvas, maps


def make_renderer(look: WallLook, figure: Figure | None, spec: RenderSpec, K: np.ndarray, dist: np.ndarray,
                  size: tuple[int, int], seed: int = 0) -> FrameRenderer:  # fmt: skip
    """Canvas geometry for output ``size`` (w, h), intrinsics ``K`` and distortion ``dist`` (5,)."""
    offset, canvas_size, maps = _lens_geometry(K, np.asarray(dist, float), size)
    s = spec.supersample
    K_c = K.copy()
    K_c[:2, 2] += offset
    S = np.array([[s, 0, (s - 1) / 2], [0, s, (s - 1) / 2], [0, 0, 1.0]])
    K_ss = S @ K_c
    ws, hs = canvas_size[0] * s, canvas_size[1] * s
    xs, ys = np.meshgrid(np.arange(ws, dtype=np.float64), np.arange(hs, dtype=np.float64))
    rays = np.stack([(xs - K_ss[0, 2]) / K_ss[0, 0], (ys - K_ss[1, 2]) / K_ss[1, 1], np.ones_like(xs)], axis=2)
    rays /= np.linalg.norm(rays, axis=2, keepdims=True)
    rays = rays.astype(np.float32)
    return FrameRenderer(look, figure, spec, size, K_ss, canvas_size, rays, maps, seed)


def _background(r: FrameRenderer, camera: Camera) -> Canvas:
    key = camera.R.tobytes() + camera.t.tobytes()
    if r.cache.get("background", (None,))[0] != key:
        hs, ws = r.rays.shape[:2]
        canvas = Canvas(np.zeros((hs, ws, 3), np.float32), np.full((hs, ws), np.inf), np.zeros((hs, ws), np.int16),
                        r.rays, r.K_canvas)  # fmt: skip
        draw_wall(r.look, canvas, camera.R, camera.t)
        r.cache.pop("background", None)
        r.cache["background"] = (key, canvas)
    bg = r.cache["background"][1]
    return Canvas(bg.colour.copy(), bg.depth.copy(), bg.ids.copy(), bg.rays, bg.K)


def _noise(r: FrameRenderer, shape: tuple[int, ...], rng: np.random.Generator) -> np.ndarray:
    """Unit Gaussian noise of ``shape``: a window at a random offset into a bank 1.25 frames long."""
    n = int(np.prod(shape))
    if "noise" not in r.cache or r.cache["noise"].size < n * 5 // 4:
        r.cache["noise"] = np.random.default_rng([r.seed, 606]).standard_normal(n * 5 // 4, np.float32)
    offset = int(rng.integers(0, n // 4 + 1))
    return r.cache["noise"][offset : offset + n].reshape(shape)


def render_frame(r: FrameRenderer, camera: Camera, qs: list[np.ndarray], noise_rng: np.random.Generator | None
                 ) -> np.ndarray:  # fmt: skip
    """The image (h, w, 3) uint8 BGR of the climber at configurations ``qs`` (one per blur sub-frame).

    ``qs`` empty: the wall alone. ``noise_rng`` None: no sensor noise.
    """
    return render_frame_with_ids(r, camera, qs, noise_rng)[0]


def render_frame_with_ids(r: FrameRenderer, camera: Camera, qs: list[np.ndarray],
                          noise_rng: np.random.Generator | None) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """:func:`render_frame` and the id buffer (h, w) int16 of the middle sub-frame (0 wall, else primitive group)."""
    acc, ids = None, None
    if r.figure is not None and "data" not in r.cache:
        r.cache["data"] = body_data(r.figure.body)
    data = r.cache.get("data")
    for n, q in enumerate(qs or [None]):
        canvas = _background(r, camera)
        if q is not None:
            forward_kinematics(r.figure.body, data, q)
            draw_primitives(canvas, figure_primitives(r.figure, data), camera.R, camera.t, r.look.light_W,
                            r.look.ambient)  # fmt: skip
        acc = canvas.colour if acc is None else acc + canvas.colour
        ids = canvas.ids if n == len(qs) // 2 or ids is None else ids
    image = acc if len(qs) <= 1 else acc / len(qs)
    s = r.spec.supersample
    if s > 1:
        image = cv2.resize(image, r.canvas_size, interpolation=cv2.INTER_AREA)
        ids = np.ascontiguousarray(ids[s // 2 :: s, s // 2 :: s])
    if r.lens_map is not None:
        image = cv2.remap(image, r.lens_map[0], r.lens_map[1], cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
        ids = cv2.remap(ids, r.lens_map[0], r.lens_map[1], cv2.INTER_NEAREST, borderMode=cv2.BORDER_REPLICATE)
    if noise_rng is not None and r.spec.noise_sigma > 0:
        image = cv2.scaleAdd(_noise(r, image.shape, noise_rng), float(r.spec.noise_sigma), image)
    return cv2.convertScaleAbs(image), ids  # rounds and saturates to uint8
