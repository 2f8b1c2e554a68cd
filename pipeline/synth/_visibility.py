"""Which truth points the camera sees: a point is occluded when another body part covers its pixel.

A point's *owners* are the climber's primitives whose surface is within ``tol`` of it (a joint is
owned by the segments around it, a contact point by its hand or shoe). It is visible in a frame
when it is inside the image and the render's id buffer at its (rounded) pixel is not a body part
other than its owners: its own part, the hold it touches or the wall may show there, but a hand
behind the head or a foot behind the other leg is not visible.
"""

from __future__ import annotations

import numpy as np

from pipeline.synth._raycast import Primitive

__all__ = ["surface_distance", "visible_points"]


def surface_distance(prim: Primitive, points_W: np.ndarray) -> np.ndarray:
    """Approximate signed distance (P,) m from points (P, 3) to the primitive's surface (< 0 inside)."""
    p = np.asarray(points_W, float).reshape(-1, 3)
    if prim.kind == "capsule":
        ab = prim.b - prim.centre
        u = np.clip((p - prim.centre) @ ab / max(ab @ ab, 1e-12), 0.0, 1.0)
        return np.linalg.norm(p - (prim.centre + u[:, None] * ab), axis=1) - prim.radii[0]
    local = ((p - prim.centre) @ prim.axes) / prim.radii
    return (np.linalg.norm(local, axis=1) - 1.0) * float(np.min(prim.radii))


def visible_points(prims: list[Primitive], points_W: np.ndarray, px: np.ndarray, ids: np.ndarray, tol: float
                   ) -> np.ndarray:  # fmt: skip
    """Visibility (P,) bool of points (P, 3) W at pixels ``px`` (P, 2) given the frame's id buffer (h, w)."""
    h, w = ids.shape
    dist = np.stack([surface_distance(prim, points_W) for prim in prims])  # (n_prims, P)
    groups = np.array([prim.group for prim in prims])
    out, body = np.zeros(len(px), bool), set(groups.tolist())
    for i, (x, y) in enumerate(px):
        if not (np.isfinite(x) and np.isfinite(y)):
            continue
        xi, yi = round(x), round(y)
        if 0 <= xi < w and 0 <= yi < h:
            seen = int(ids[yi, xi])
            out[i] = seen not in body or seen in set(groups[dist[:, i] < tol].tolist())
    return out
