"""Non-planar walls: pycolmap reconstruction, gravity/scale alignment, open3d planes, ray casting.

Frames: pycolmap's model frame M is mapped to the wall frame W (DESIGN.md) by a similarity
``X_W = s R X_M + t``: y is the photos' mean "up" (photos are taken upright; or a config vector),
z the horizontal direction back towards the cameras, x = y × z; the origin is the cloud's median
in x and z and its 2nd percentile in y (about the floor). ``s`` comes from a known distance
between two photo positions; without one the model keeps COLMAP's arbitrary unit and says so.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import av
import cv2
import numpy as np
from scipy.spatial import cKDTree

from pipeline.errors import EstimationError, InputError
from pipeline.wall._sfm_extra import sfm_module

if TYPE_CHECKING:
    import pycolmap

__all__ = [
    "Plane",
    "Reconstruction",
    "fit_planes",
    "image_rays",
    "intersect_planes",
    "orient_to_wall",
    "reconstruct",
    "wall_up",
]

_IMAGE_EXT = (".jpg", ".jpeg", ".png")


@dataclass(frozen=True)
class Plane:
    """A plane ``normal · X + offset = 0`` in W (normal (3,) unit, towards the cameras), with its inlier count."""

    normal: np.ndarray
    offset: float
    inliers: int


@dataclass(frozen=True)
class Reconstruction:
    """A reconstruction in W: points (P, 3) m, colours (P, 3) uint8, per photo ``world_T_camera`` (4, 4) and K (3, 3).

    ``scale_known`` is False when no known distance fixed the unit (then "m" is COLMAP's unit).
    ``model`` is the pycolmap reconstruction (frame M) and ``W_from_M`` (s, R (3, 3), t (3,)) maps it to W.
    """

    points_W: np.ndarray  # noqa: N815
    colours: np.ndarray
    world_T_camera: dict[str, np.ndarray]  # noqa: N815
    K: dict[str, np.ndarray]
    scale_known: bool
    model: pycolmap.Reconstruction
    W_from_M: tuple[float, np.ndarray, np.ndarray]


def reconstruct(
    source: Path, work: Path, *, max_features: int = 8192, every_n_frames: int = 10,
    up_M: np.ndarray | None = None, known_distance: tuple[str, str, float] | None = None,
) -> Reconstruction:  # fmt: skip
    """Run pycolmap SfM on a folder of photos (or every n-th frame of a video) and align it to W.

    ``known_distance`` = (photo_a, photo_b, metres): the distance between two photo positions.

    Raises
    ------
    InputError
        If ``source`` holds fewer than 3 images.
    EstimationError
        If no reconstruction with at least 3 registered photos is found.
    """
    pycolmap = sfm_module("pycolmap")
    images = _image_folder(Path(source), Path(work), every_n_frames)
    database, sparse = Path(work) / "database.db", Path(work) / "sparse"
    sparse.mkdir(parents=True, exist_ok=True)
    options = pycolmap.FeatureExtractionOptions()
    options.sift.max_num_features, options.sift.peak_threshold = max_features, 0.002
    pycolmap.extract_features(database, images, extraction_options=options, camera_mode=pycolmap.CameraMode.SINGLE,
                              device=pycolmap.Device.cpu)  # fmt: skip
    pycolmap.match_exhaustive(database, device=pycolmap.Device.cpu)
    models = pycolmap.incremental_mapping(database, images, sparse)
    if not models or max(m.num_reg_images() for m in models.values()) < 3:
        raise EstimationError(f"{source}: SfM registered fewer than 3 photos; take more, overlapping photos")
    model = max(models.values(), key=lambda m: m.num_reg_images())
    return _to_wall_frame(model, up_M, known_distance)


def _image_folder(source: Path, work: Path, every: int) -> Path:
    if source.is_dir():
        count = sum(p.suffix.lower() in _IMAGE_EXT for p in source.iterdir())
        if count < 3:
            raise InputError(f"{source}: {count} photos (.jpg/.png); SfM needs at least 3")
        return source.resolve()
    if not source.is_file():
        raise InputError(f"{source}: no such photo folder or video")
    folder = (work / "frames").resolve()
    folder.mkdir(parents=True, exist_ok=True)
    with av.open(str(source)) as container:
        for k, frame in enumerate(container.decode(video=0)):
            if k % every == 0:
                cv2.imwrite(str(folder / f"frame_{k:06d}.png"), frame.to_ndarray(format="bgr24"))
    return _image_folder(folder, work, every)


def _to_wall_frame(model: pycolmap.Reconstruction, up_M: np.ndarray | None, known: tuple | None) -> Reconstruction:
    images = {im.name: im for im in model.images.values()}
    poses = {n: im.cam_from_world().matrix() for n, im in images.items()}  # camera_T_model (3, 4)
    up = np.mean([-T[1, :3] for T in poses.values()], axis=0) if up_M is None else np.asarray(up_M, float)
    back = -np.mean([T[2, :3] for T in poses.values()], axis=0)  # cameras look along +z_cam at the wall
    y = up / np.linalg.norm(up)
    z = back - (back @ y) * y
    z /= np.linalg.norm(z)
    R = np.stack([np.cross(y, z), y, z])  # rows: x, y, z of W in M
    s = 1.0 if known is None else _scale(images, known)
    P = np.array([p.xyz for p in model.points3D.values()]) @ R.T * s
    t = -np.array([np.median(P[:, 0]), np.percentile(P[:, 1], 2), np.median(P[:, 2])])
    colours = np.array([p.color for p in model.points3D.values()], np.uint8)
    world_T_camera = {n: _pose_in_wall(T, s, R, t) for n, T in poses.items()}
    K = {n: model.cameras[im.camera_id].calibration_matrix() for n, im in images.items()}
    return Reconstruction(P + t, colours, world_T_camera, K, known is not None, model, (s, R, t))


def _scale(images: dict, known: tuple[str, str, float]) -> float:
    a, b, metres = known
    missing = [n for n in (a, b) if n not in images]
    if missing:
        raise EstimationError(f"known distance: photo(s) {missing} not registered by SfM; pick two registered photos")
    return metres / float(np.linalg.norm(images[a].projection_center() - images[b].projection_center()))


def _pose_in_wall(camera_T_model: np.ndarray, s: float, R: np.ndarray, t: np.ndarray) -> np.ndarray:
    R_cm, t_cm = camera_T_model[:, :3], camera_T_model[:, 3]
    centre_W = s * R @ (-R_cm.T @ t_cm) + t
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R @ R_cm.T, centre_W
    return T


def fit_planes(
    points: np.ndarray, *, max_planes: int = 4, distance_m: float = 0.02, min_points: int = 100
) -> list[Plane]:
    """Dominant planes of a cloud (N, 3) by repeated open3d RANSAC, normals towards +z (the cameras)."""
    o3d = sfm_module("open3d")
    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(np.asarray(points, float)))
    cloud, _ = cloud.remove_statistical_outlier(nb_neighbors=20, std_ratio=2.0)
    planes: list[Plane] = []
    o3d.utility.random.seed(0)
    while len(planes) < max_planes and len(cloud.points) >= min_points:
        (a, b, c, d), inliers = cloud.segment_plane(distance_threshold=distance_m, ransac_n=3, num_iterations=2000)
        if len(inliers) < min_points:
            break
        sign = 1.0 if c >= 0 else -1.0
        plane = Plane(sign * np.array([a, b, c]), sign * d, len(inliers))
        if not any(_same_plane(plane, other, distance_m) for other in planes):
            planes.append(plane)
        cloud = cloud.select_by_index(inliers, invert=True)
    return planes


def _same_plane(a: Plane, b: Plane, distance_m: float, max_deg: float = 5.0) -> bool:
    """A second RANSAC plane parallel to and within a few thresholds of a first is the same wall face."""
    return bool(a.normal @ b.normal > np.cos(np.radians(max_deg)) and abs(a.offset - b.offset) < 3 * distance_m)


def wall_up(planes: list[Plane], up_hint: np.ndarray, min_fold_deg: float = 10.0) -> np.ndarray:
    """Gravity "up" (3,) from the wall's geometry: the fold line of the two largest faces if they meet at
    more than ``min_fold_deg`` (dihedral, arete), else ``up_hint`` made parallel to a vertical face.
    """
    hint = np.asarray(up_hint, float) / np.linalg.norm(up_hint)
    if not planes:
        return hint
    first = max(planes, key=lambda p: p.inliers)
    others = [p for p in planes if p is not first and abs(p.normal @ first.normal) < np.cos(np.radians(min_fold_deg))]
    if others:
        second = max(others, key=lambda p: p.inliers)
        up = np.cross(first.normal, second.normal)
    else:
        up = hint - (hint @ first.normal) * first.normal
    up /= np.linalg.norm(up)
    return up if up @ hint >= 0 else -up


def orient_to_wall(rec: Reconstruction, planes: list[Plane], known_distance: tuple | None = None) -> Reconstruction:
    """Re-orient a reconstruction so that y is the wall's own vertical (:func:`wall_up`), not the photos' mean up."""
    _, R, _ = rec.W_from_M
    up_M = R.T @ wall_up(planes, np.array([0.0, 1.0, 0.0]))
    return _to_wall_frame(rec.model, up_M, known_distance)


def image_rays(rec: Reconstruction, photo: str, pixels: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Ray origins (3,) and unit directions (N, 3) in W of pixels (N, 2) of a registered photo (distortion removed)."""
    image = next(im for im in rec.model.images.values() if im.name == photo)
    normalised = rec.model.cameras[image.camera_id].cam_from_img(np.asarray(pixels, float))
    d_cam = np.hstack([normalised, np.ones((len(normalised), 1))])
    T = rec.world_T_camera[photo]
    d = d_cam @ T[:3, :3].T
    return T[:3, 3], d / np.linalg.norm(d, axis=1, keepdims=True)


def intersect_planes(origin: np.ndarray, directions: np.ndarray, planes: list[Plane], cloud: np.ndarray) -> np.ndarray:
    """Ray casting onto the wall: for rays (N, 3) from ``origin``, the hit (N, 3) on the planes in front of it
    that lies nearest the reconstructed ``cloud`` (M, 3), so each plane only counts where the wall is; NaN if none.
    """
    tree = cKDTree(np.asarray(cloud, float))
    candidates = []
    for plane in planes:
        with np.errstate(divide="ignore", invalid="ignore"):
            lam = -(origin @ plane.normal + plane.offset) / (directions @ plane.normal)
        hit = origin + np.where(lam > 0, lam, np.nan)[:, None] * directions
        candidates.append(hit)
    hits = np.stack(candidates, axis=1)  # (N, planes, 3)
    finite = np.isfinite(hits).all(axis=2)
    gap = np.full(finite.shape, np.inf)
    gap[finite] = tree.query(hits[finite])[0]
    best = np.argmin(gap, axis=1)
    out = hits[np.arange(len(hits)), best]
    out[~finite.any(axis=1)] = np.nan
    return out
