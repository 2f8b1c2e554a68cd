"""Registering the climbing clip's frames to an SfM wall model (pycolmap absolute pose), and ray casting.

Each frame's SIFT features (pycolmap) are matched to the model's 3D points (one descriptor per
point, from its first observation); LO-RANSAC absolute pose with the focal length and one radial
distortion term refined gives ``world_T_camera`` in W. Image points then map onto the wall by
casting their rays onto the model's faces (:func:`pipeline.wall._sfm.intersect_planes`).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from pipeline.wall._sfm import Plane, Reconstruction, _pose_in_wall, intersect_planes
from pipeline.wall._sfm_extra import sfm_module

__all__ = ["ClipRegistration", "map_points_sfm", "point_bank", "register_clip"]


@dataclass(frozen=True)
class ClipRegistration:
    """Per frame (N): world_T_camera (N, 4, 4) W (NaN if unregistered), camera params (N, 5) COLMAP RADIAL
    [f, cx, cy, k1, k2] (pixel centres at +0.5), registered (N,) bool, inliers (N,) int, size (w, h)."""

    world_T_camera: np.ndarray  # noqa: N815
    camera_params: np.ndarray
    registered: np.ndarray
    inliers: np.ndarray
    size: tuple[int, int]


def point_bank(rec: Reconstruction, database: Path) -> tuple[np.ndarray, np.ndarray]:
    """The model's points in W (P, 3) and one SIFT descriptor each (P, 128) float32."""
    pycolmap = sfm_module("pycolmap")
    db = pycolmap.Database.open(str(database))
    s, R, t = rec.W_from_M
    cache: dict[int, np.ndarray] = {}
    xyz, desc = [], []
    for point in rec.model.points3D.values():
        element = point.track.elements[0]
        if element.image_id not in cache:
            cache[element.image_id] = np.asarray(db.read_descriptors(element.image_id).data)
        desc.append(cache[element.image_id][element.point2D_idx])
        xyz.append(s * R @ point.xyz + t)
    db.close()
    return np.array(xyz), np.array(desc, np.float32)


def register_clip(
    rec: Reconstruction, database: Path, frames: Iterable[np.ndarray], *, hfov_deg: float = 65.0, min_inliers: int = 40,
    max_features: int = 4096, stride: int = 1,
) -> ClipRegistration:  # fmt: skip
    """Absolute pose of every ``stride``-th of the clip's ``frames`` (grey (h, w) uint8, upright) in the model.

    Frames off the stride stay unregistered.

    ``hfov_deg`` is the initial guess of the clip camera's horizontal field of view (the focal length
    and two radial distortion terms are refined per frame).
    """
    pycolmap = sfm_module("pycolmap")
    xyz, desc = point_bank(rec, database)
    options = pycolmap.FeatureExtractionOptions()
    options.sift.max_num_features, options.sift.peak_threshold = max_features, 0.002
    extractor = pycolmap.FeatureExtractor.create(options, device=pycolmap.Device.cpu)
    matcher = cv2.BFMatcher(cv2.NORM_L2)
    poses, params, inliers = [], [], []
    for index, gray in enumerate(frames):
        if index % stride:
            poses.append(np.full((4, 4), np.nan)), params.append(np.full(5, np.nan)), inliers.append(0)
            continue
        pose, camera, n = _register(gray, xyz, desc, extractor, matcher, hfov_deg, min_inliers)
        poses.append(pose), params.append(camera), inliers.append(n)
    size = (gray.shape[1], gray.shape[0])
    registered = np.array([np.isfinite(p).all() for p in poses])
    return ClipRegistration(np.stack(poses), np.stack(params), registered, np.array(inliers), size)


def _register(gray, xyz, desc, extractor, matcher, hfov_deg, min_inliers):
    pycolmap = sfm_module("pycolmap")
    h, w = gray.shape
    f = (w / 2) / np.tan(np.radians(hfov_deg) / 2)
    camera = pycolmap.Camera(model="RADIAL", width=w, height=h, params=[f, w / 2, h / 2, 0.0, 0.0])
    keypoints, descriptors = extractor.extract_from_uint8_array(gray)
    points = np.array([[k.x, k.y] for k in keypoints], float).reshape(-1, 2)
    pairs = matcher.knnMatch(np.asarray(descriptors.data, np.float32), desc, k=2) if len(points) >= 8 else []
    good = [a for a, b in (p for p in pairs if len(p) == 2) if a.distance < 0.8 * b.distance]
    nan = (np.full((4, 4), np.nan), np.full(5, np.nan), 0)
    if len(good) < min_inliers:
        return nan
    estimation = pycolmap.AbsolutePoseEstimationOptions()
    estimation.ransac.max_error = 12.0
    refinement = pycolmap.AbsolutePoseRefinementOptions()
    refinement.refine_focal_length, refinement.refine_extra_params = True, True
    result = pycolmap.estimate_and_refine_absolute_pose(
        points[[g.queryIdx for g in good]], xyz[[g.trainIdx for g in good]], camera, estimation, refinement
    )
    if result is None or result["num_inliers"] < min_inliers:
        return nan
    camera_T_world = result["cam_from_world"].matrix()  # in W: the 3D points were
    world_T_camera = _pose_in_wall(camera_T_world, 1.0, np.eye(3), np.zeros(3))
    return world_T_camera, np.array(camera.params, float), int(result["num_inliers"])


def map_points_sfm(
    reg: ClipRegistration, frame: int, pixels: np.ndarray, planes: list[Plane], cloud: np.ndarray
) -> np.ndarray:
    """Pixels (N, 2) (x, y; pixel centres at integers) of a registered frame -> wall points (N, 3) W by ray casting;
    NaN rows when the frame is unregistered or a ray misses the wall."""
    pixels = np.asarray(pixels, float)
    if not reg.registered[frame]:
        return np.full((len(pixels), 3), np.nan)
    pycolmap = sfm_module("pycolmap")
    camera = pycolmap.Camera(model="RADIAL", width=reg.size[0], height=reg.size[1], params=reg.camera_params[frame])
    normalised = camera.cam_from_img(pixels + 0.5)  # COLMAP puts pixel centres at +0.5
    d_cam = np.hstack([normalised, np.ones((len(pixels), 1))])
    T = reg.world_T_camera[frame]
    d = d_cam @ T[:3, :3].T
    return intersect_planes(T[:3, 3], d / np.linalg.norm(d, axis=1, keepdims=True), planes, cloud)
