"""Analytic ray casting of ellipsoids and capsules into a z-buffer (camera frame, rays from the origin).

A :class:`Primitive` lives in the wall frame W; :func:`draw_primitives` transforms it into the
camera frame, bounds it in the image, intersects the unit rays of its pixels, shades (Lambert)
and keeps the nearest hit per pixel.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["Canvas", "Primitive", "capsule_hits", "draw_primitives", "ellipsoid_hits"]


@dataclass(frozen=True)
class Primitive:
    """An ellipsoid (``axes`` columns = its axes in W, ``radii``) or a capsule (``a``-``b``, ``radii[0]``).

    ``clip`` (point, normal) in W keeps only hits on the normal's side (holds: above the wall).
    ``group`` is the id written into the canvas' id buffer (0 = wall).
    """

    kind: str
    centre: np.ndarray
    radii: np.ndarray
    colour: np.ndarray  # BGR, 0-255 floats
    group: int
    axes: np.ndarray = field(default_factory=lambda: np.eye(3))
    b: np.ndarray | None = None
    clip: tuple[np.ndarray, np.ndarray] | None = None

    def spheres(self) -> list[tuple[np.ndarray, float]]:
        """Bounding spheres (centre W, radius) whose union covers the primitive."""
        if self.kind == "capsule":
            return [(self.centre, float(self.radii[0])), (self.b, float(self.radii[0]))]
        return [(self.centre, float(np.max(self.radii)))]

    def bounding_radius(self) -> float:
        if self.kind == "capsule":
            return float(np.linalg.norm(self.b - self.centre) / 2 + self.radii[0])
        return float(np.max(self.radii))

    def bounding_centre(self) -> np.ndarray:
        return (self.centre + self.b) / 2 if self.kind == "capsule" else self.centre


@dataclass
class Canvas:
    """Working images of one render: colour (H, W, 3) float32, depth (H, W), group ids (H, W) int16."""

    colour: np.ndarray
    depth: np.ndarray
    ids: np.ndarray
    rays: np.ndarray  # (H, W, 3) unit rays in the camera frame
    K: np.ndarray


def ellipsoid_hits(D: np.ndarray, c: np.ndarray, A: np.ndarray, r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Distances (M,) (inf: miss) and unit normals (M, 3) of rays ``s D`` (M, 3) with an ellipsoid.

    ``c`` centre (3,), ``A`` (3, 3) columns = axes, ``r`` (3,) radii, all in the rays' frame.
    """
    o = -(A.T @ c) / r
    d = (D @ A) / r
    a = np.einsum("ij,ij->i", d, d)
    b = d @ o
    disc = b * b - a * (o @ o - 1.0)
    s = np.where(disc >= 0, (-b - np.sqrt(np.maximum(disc, 0))) / a, np.inf)
    s = np.where(s > 1e-6, s, np.inf)
    local = o + np.where(np.isfinite(s), s, 0)[:, None] * d
    n = (local / r) @ A.T
    return s, n / np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-12)


def capsule_hits(D: np.ndarray, a: np.ndarray, b: np.ndarray, r: float) -> tuple[np.ndarray, np.ndarray]:
    """Distances (M,) and unit normals (M, 3) of unit rays ``s D`` with the capsule a-b of radius r."""
    ba, oa = b - a, -a
    baba, baoa, oaoa = ba @ ba, ba @ oa, oa @ oa
    bard, rdoa = D @ ba, D @ oa
    k2 = baba - bard * bard
    k1 = baba * rdoa - baoa * bard
    k0 = baba * oaoa - baoa * baoa - r * r * baba
    h = k1 * k1 - k2 * k0
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.where(h >= 0, (-k1 - np.sqrt(np.maximum(h, 0))) / k2, np.inf)
    y = baoa + s * bard
    body = np.isfinite(s) & (y > 0) & (y < baba)
    cap = np.where((baoa + np.where(np.isfinite(s), s, 0) * bard) <= 0, 0.0, 1.0)[:, None]
    oc = -(a[None, :] + cap * ba[None, :])  # origin minus the cap centre, per ray
    bc, cc = np.einsum("ij,ij->i", D, oc), np.einsum("ij,ij->i", oc, oc) - r * r
    hc = bc * bc - cc
    s_cap = np.where(hc > 0, -bc - np.sqrt(np.maximum(hc, 0)), np.inf)
    s = np.where(body, s, s_cap)
    s = np.where(s > 1e-6, s, np.inf)
    p = np.where(np.isfinite(s), s, 0)[:, None] * D
    t = np.clip(((p - a) @ ba) / baba, 0.0, 1.0)
    n = p - (a + t[:, None] * ba)
    return s, n / np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-12)


def _bbox(centre: np.ndarray, radius: float, K: np.ndarray, shape: tuple[int, int]) -> tuple[int, int, int, int] | None:
    """Pixel box (x0, y0, x1, y1) covering a sphere (camera frame); None when off-screen/behind."""
    h, w = shape
    z_near = centre[2] - radius
    if centre[2] + radius <= 0.05:
        return None
    if z_near <= 0.05:
        return 0, 0, w, h
    xs = [(centre[0] + sx * radius) / z for sx in (-1, 1) for z in (z_near, centre[2] + radius)]
    ys = [(centre[1] + sy * radius) / z for sy in (-1, 1) for z in (z_near, centre[2] + radius)]
    x0, x1 = K[0, 0] * min(xs) + K[0, 2], K[0, 0] * max(xs) + K[0, 2]
    y0, y1 = K[1, 1] * min(ys) + K[1, 2], K[1, 1] * max(ys) + K[1, 2]
    box = (
        max(0, int(np.floor(x0))),
        max(0, int(np.floor(y0))),
        min(w, int(np.ceil(x1)) + 1),
        min(h, int(np.ceil(y1)) + 1),
    )
    return box if box[2] > box[0] and box[3] > box[1] else None


def _union(boxes: list) -> tuple[int, int, int, int] | None:
    boxes = [b for b in boxes if b is not None]
    if not boxes:
        return None
    return min(b[0] for b in boxes), min(b[1] for b in boxes), max(b[2] for b in boxes), max(b[3] for b in boxes)


def draw_primitives(canvas: Canvas, prims: list[Primitive], camera_R_world: np.ndarray, camera_t_world: np.ndarray,
                    light_W: np.ndarray, ambient: float) -> None:  # fmt: skip
    """Ray-cast ``prims`` into ``canvas`` (nearest hit wins), Lambert-shaded by ``light_W`` (unit, W)."""
    R, t = camera_R_world, camera_t_world
    light = R @ light_W
    for prim in prims:
        box = _union([_bbox(R @ c + t, r, canvas.K, canvas.depth.shape) for c, r in prim.spheres()])
        if box is None:
            continue
        x0, y0, x1, y1 = box
        D = canvas.rays[y0:y1, x0:x1].reshape(-1, 3)
        s, n = _hits(prim, D, R, t)
        if prim.clip is not None:
            p0, nc = R @ prim.clip[0] + t, R @ prim.clip[1]
            s = np.where((np.where(np.isfinite(s), s, 0.0)[:, None] * D - p0) @ nc >= -1e-9, s, np.inf)
        zbuf = canvas.depth[y0:y1, x0:x1].reshape(-1)
        win = s < zbuf
        if not win.any():
            continue
        shade = ambient + (1 - ambient) * np.clip(n[win] @ light, 0.0, 1.0)
        _write(canvas, box, win, s[win], prim.colour[None, :] * shade[:, None], prim.group)


def _hits(prim: Primitive, D: np.ndarray, R: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    f = np.float32
    if prim.kind == "capsule":
        return capsule_hits(D, (R @ prim.centre + t).astype(f), (R @ prim.b + t).astype(f), f(prim.radii[0]))
    return ellipsoid_hits(D, (R @ prim.centre + t).astype(f), (R @ prim.axes).astype(f), prim.radii.astype(f))


def _write(canvas: Canvas, box: tuple[int, int, int, int], win: np.ndarray, s: np.ndarray, bgr: np.ndarray,
           group: int) -> None:  # fmt: skip
    x0, y0, x1, _y1 = box
    bw = x1 - x0
    idx = np.flatnonzero(win)
    ys, xs = y0 + idx // bw, x0 + idx % bw
    canvas.depth[ys, xs] = s
    canvas.colour[ys, xs] = bgr
    canvas.ids[ys, xs] = group
