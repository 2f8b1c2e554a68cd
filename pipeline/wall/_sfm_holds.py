"""Holds on a reconstructed wall: blobs that stand out from the wall in the photos, triangulated.

Sparse SfM points rarely land on smooth holds, so holds are found in the images: pixels far in
colour from a median-blurred copy (the wall's local tone), opened to drop joints and T-nut holes,
split into blobs. Each blob centre is cast onto the wall planes; casts from several photos that
land together are one hold, placed where their rays meet (least squares), with the normal of the
plane it stands on and its height above it.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from pipeline.wall._sfm import Plane, Reconstruction, image_rays, intersect_planes
from pipeline.wall._sfm_extra import sfm_module

__all__ = ["Hold", "detect_holds", "hold_blobs"]


@dataclass(frozen=True)
class Hold:
    """A hold: centre (3,) m in W, unit normal (3,) of its wall plane, protrusion m, photos it was seen in."""

    centre_W: np.ndarray  # noqa: N815
    normal_W: np.ndarray  # noqa: N815
    protrusion_m: float
    views: int


def hold_blobs(image: np.ndarray, *, contrast: float = 45.0, min_area_px: int = 20) -> np.ndarray:
    """Centres (k, 2) px of blobs (holds) that differ in colour from the surrounding wall in a BGR image."""
    lab = cv2.cvtColor(image, cv2.COLOR_BGR2LAB).astype(np.float32)
    background = cv2.medianBlur(cv2.cvtColor(image, cv2.COLOR_BGR2LAB), 31).astype(np.float32)
    mask = (np.linalg.norm(lab - background, axis=2) > contrast).astype(np.uint8)
    mask = cv2.morphologyEx(mask, cv2.MORPH_OPEN, cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (3, 3)))
    _, _, stats, centres = cv2.connectedComponentsWithStats(mask)
    keep = (stats[1:, cv2.CC_STAT_AREA] >= min_area_px) & (stats[1:, cv2.CC_STAT_AREA] <= image.size // 300)
    return centres[1:][keep]


def detect_holds(
    rec: Reconstruction, photos: Path, planes: list[Plane], *, merge_m: float = 0.05, min_views: int = 3,
    max_gap_m: float = 0.05,
) -> list[Hold]:  # fmt: skip
    """Holds seen in at least ``min_views`` photos of the folder ``photos``, on the reconstruction's wall."""
    rays, hits = [], []
    for name in sorted(rec.world_T_camera):
        image = cv2.imread(str(Path(photos) / name))
        if image is None:
            continue
        origin, directions = image_rays(rec, name, hold_blobs(image))
        hit = intersect_planes(origin, directions, planes, rec.points_W)
        on_wall = np.isfinite(hit).all(axis=1) & _near_cloud(hit, rec.points_W, max_gap_m)
        rays += [(origin, d) for d in directions[on_wall]]
        hits.append(hit[on_wall])
    if not rays:
        return []
    return _group(np.vstack(hits), rays, planes, merge_m=merge_m, min_views=min_views)


def _near_cloud(points: np.ndarray, cloud: np.ndarray, max_gap_m: float) -> np.ndarray:
    from scipy.spatial import cKDTree

    ok = np.isfinite(points).all(axis=1)
    gap = np.full(len(points), np.inf)
    gap[ok] = cKDTree(cloud).query(points[ok])[0]
    return gap <= max_gap_m


def _group(hits: np.ndarray, rays: list, planes: list[Plane], *, merge_m: float, min_views: int) -> list[Hold]:
    o3d = sfm_module("open3d")
    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(hits))
    labels = np.asarray(cloud.cluster_dbscan(eps=merge_m, min_points=min_views))
    holds = []
    for label in range(labels.max() + 1 if labels.size else 0):
        members = np.flatnonzero(labels == label)
        centre = _meet(rays, members)
        plane = min(planes, key=lambda p: abs(p.normal @ centre + p.offset))
        holds.append(Hold(centre, plane.normal, float(plane.normal @ centre + plane.offset), len(members)))
    return holds


def _meet(rays: list, members: np.ndarray) -> np.ndarray:
    """Least-squares point nearest to the rays ``members`` (origin, unit direction)."""
    A, b = np.zeros((3, 3)), np.zeros(3)
    for k in members:
        origin, d = rays[k]
        P = np.eye(3) - np.outer(d, d)
        A += P
        b += P @ origin
    return np.linalg.solve(A, b)
