"""The wall model other stages load: per-frame image -> wall mapping, and ``map_points``."""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from pipeline.cache import Artefact
from pipeline.errors import ArtefactError
from pipeline.wall._geometry import plane_to_world, wall_normal
from pipeline.wall._homography import apply_homography
from pipeline.wall._sfm import Plane
from pipeline.wall._sfm_extra import sfm_module
from pipeline.wall._sfm_register import ClipRegistration, map_points_sfm

__all__ = ["FORMAT", "MAPPING_NPZ", "WALL_JSON", "PointsOnWall", "SfmSurface", "WallModel", "load_wall", "map_points"]

WALL_JSON, MAPPING_NPZ, FORMAT = "wall.json", "mapping.npz", "climbtime.wall/1"


class PointsOnWall(NamedTuple):
    """Image points mapped onto the wall.

    xyz : (N, 3) float, metres, in the wall frame W (NaN where the frame is unmapped).
    mapped : bool, whether the frame had a mapping at all.
    approximate : bool, True for the fronto-parallel fallback (scale from the climber's height).
    """

    xyz: np.ndarray
    mapped: bool
    approximate: bool


@dataclass(frozen=True)
class SfmSurface:
    """An SfM wall: its faces, its point cloud (P, 3) W, and the clip's per-frame camera poses."""

    planes: list[Plane]
    cloud: np.ndarray
    registration: ClipRegistration


@dataclass(frozen=True)
class WallModel:
    """A planar wall and its per-frame homographies (N frames).

    Attributes
    ----------
    type : "planar", "fronto_parallel" or "sfm"
    approximate : bool
        True when no reference tied the images to the wall (fronto-parallel fallback).
    tilt_deg : float
        Overhang of the plane; plane coords (u, v) -> W by :func:`plane_to_world`.
    wall_H_image : (N, 3, 3)
        Pixels (x, y) of frame t -> wall-plane coordinates (u, v) m; NaN where unmapped.
    mapped : (N,) bool
    reprojection_error_px : (N,) float
        RMS reprojection error of the references at the frame's anchor, px.
    inliers : (N,) int
        Reference inliers (anchor frames) or feature inliers of the frame's tracking link.
    timestamps_s : (N,) float
    holds : dict[str, (3,) array]
        Known holds (grid holes, or SfM holds), name -> position in W, m.
    surface : SfmSurface or None
        SfM walls only (then ``wall_H_image`` is NaN and points are ray-cast onto the faces).
    """

    type: str
    approximate: bool
    tilt_deg: float
    wall_H_image: np.ndarray  # noqa: N815
    mapped: np.ndarray
    reprojection_error_px: np.ndarray
    inliers: np.ndarray
    timestamps_s: np.ndarray
    holds: dict[str, np.ndarray]
    surface: SfmSurface | None = None

    @property
    def normal(self) -> np.ndarray:
        """Unit wall normal (3,) in W, out of the wall (SfM: the largest face's)."""
        if self.surface is not None:
            return max(self.surface.planes, key=lambda p: p.inliers).normal
        return wall_normal(self.tilt_deg)

    @property
    def point(self) -> np.ndarray:
        """A point (3,) of the wall plane of :attr:`normal`, W, m (planar walls: W's origin)."""
        if self.surface is not None:
            plane = max(self.surface.planes, key=lambda p: p.inliers)
            return -plane.offset * np.asarray(plane.normal, float)
        return np.zeros(3)

    def map_points(self, frame_index: int, pixels: np.ndarray) -> PointsOnWall:
        """See :func:`map_points`."""
        return map_points(self, frame_index, pixels)


def map_points(model: WallModel, frame_index: int, pixels: np.ndarray) -> PointsOnWall:
    """Map pixel positions (N, 2) (x, y) of frame ``frame_index`` onto the wall.

    Returns :class:`PointsOnWall`: ``xyz`` (N, 3) m in W, NaN when the frame is unmapped (then
    ``mapped`` is False) or a pixel is NaN.

    Raises
    ------
    IndexError
        If ``frame_index`` is not a frame of the clip.
    ValueError
        If ``pixels`` is not (N, 2).
    """
    n = len(model.mapped)
    if not 0 <= int(frame_index) < n:
        raise IndexError(f"frame {frame_index} is outside the wall mapping's frames 0..{n - 1}")
    pixels = np.asarray(pixels, float)
    if pixels.ndim != 2 or pixels.shape[1] != 2:
        raise ValueError(f'Parameter "pixels" must have shape (N, 2), got {pixels.shape}')
    if not model.mapped[frame_index]:
        return PointsOnWall(np.full((len(pixels), 3), np.nan), False, model.approximate)
    if model.surface is not None:
        xyz = map_points_sfm(model.surface.registration, frame_index, pixels, model.surface.planes, model.surface.cloud)
        return PointsOnWall(xyz, True, model.approximate)
    uv = apply_homography(model.wall_H_image[frame_index], pixels)
    return PointsOnWall(plane_to_world(uv, model.tilt_deg), True, model.approximate)


def load_wall(artefact: Artefact) -> WallModel:
    """Load the ``wall`` stage's artefact (``wall.json`` + ``mapping.npz``) into a :class:`WallModel`."""
    meta = json.loads(artefact.file(WALL_JSON).read_text())
    if meta.get("format") != FORMAT:
        raise ArtefactError(
            f"{artefact.path}/{WALL_JSON}: format {meta.get('format')!r}, expected {FORMAT!r}; re-run wall"
        )
    if meta["type"] == "sfm":
        return _load_sfm(artefact, meta)
    with np.load(artefact.file(MAPPING_NPZ), allow_pickle=False) as npz:
        arrays = {k: npz[k] for k in ("wall_H_image", "mapped", "reprojection_error_px", "inliers", "timestamps_s")}
    holds = {h["name"]: np.asarray(h["xyz_m"], float) for h in meta.get("holds", [])}
    return WallModel(meta["type"], bool(meta["approximate"]), float(meta["plane"]["tilt_deg"]), holds=holds, **arrays)


def _load_sfm(artefact: Artefact, meta: dict) -> WallModel:
    o3d = sfm_module("open3d")
    with np.load(artefact.file(MAPPING_NPZ), allow_pickle=False) as npz:
        a = {k: npz[k] for k in npz.files}
    registration = ClipRegistration(
        a["world_T_camera"], a["camera_params"], a["mapped"], a["inliers"], tuple(a["size"])
    )
    planes = [Plane(np.asarray(p["normal_W"]), float(p["offset_m"]), int(p["inliers"])) for p in meta["planes"]]
    cloud = np.asarray(o3d.io.read_point_cloud(str(artefact.file(meta["points"]["file"]))).points)
    n = len(a["mapped"])
    holds = {h["name"]: np.asarray(h["xyz_m"], float) for h in meta.get("holds", [])}
    return WallModel(
        "sfm", bool(meta["approximate"]), float("nan"), np.full((n, 3, 3), np.nan), a["mapped"], np.full(n, np.nan),
        a["inliers"], a["timestamps_s"], holds, SfmSurface(planes, cloud, registration),
    )  # fmt: skip
