"""The clip's pinhole camera in every frame, from the wall mapping (planar walls) or the SfM poses.

A planar wall's homography ``image_H_wall = inv(wall_H_image) ∝ K [r1 r2 t]`` (Zhang 2000) gives
the camera's pose relative to the wall plane once ``K`` is known: square pixels, the principal
point at the image centre and a focal length estimated from the homographies themselves (``r1 ⟂
r2`` and ``|r1| = |r2|``); a clip whose homographies do not constrain it (a camera facing the wall
square on, or the fronto-parallel fallback) uses a prior field of view. SfM walls carry their own
per-frame poses and intrinsics (COLMAP RADIAL; the radial terms are left out here).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipeline.wall._geometry import wall_normal

__all__ = ["WallCameras", "focal_length_px", "pinhole", "plane_poses", "wall_cameras"]

#: Plausible horizontal fields of view (deg): focal-length estimates outside are discarded.
_HFOV_RANGE_DEG = (20.0, 120.0)


def pinhole(K: np.ndarray, R: np.ndarray, t: np.ndarray, xyz: np.ndarray) -> np.ndarray:
    """Pixels (M, 2) of points ``xyz`` (M, 3) W seen by the camera ``x = K (R X + t)``; NaN behind it."""
    x = (xyz @ R.T + t) @ K.T
    with np.errstate(invalid="ignore", divide="ignore"):
        px = x[:, :2] / x[:, 2:3]
    px[~(x[:, 2] > 0)] = np.nan
    return px


@dataclass(frozen=True)
class WallCameras:
    """Pinhole cameras of N frames: ``x_cam = camera_R_world @ X_W + camera_t_world``, pixels ``K x_cam``.

    Attributes
    ----------
    K : (N, 3, 3) intrinsics, px.  camera_R_world : (N, 3, 3).  camera_t_world : (N, 3) m.
    valid : (N,) bool, frames with a camera (NaN elsewhere).
    approximate : bool, True when the pose rests on the fronto-parallel fallback or a prior focal length.
    """

    K: np.ndarray
    camera_R_world: np.ndarray  # noqa: N815
    camera_t_world: np.ndarray
    valid: np.ndarray
    approximate: bool

    def project(self, frame: int, xyz: np.ndarray) -> np.ndarray:
        """Pixels (M, 2) of points ``xyz`` (M, 3) W seen in ``frame`` (NaN behind the camera)."""
        return pinhole(self.K[frame], self.camera_R_world[frame], self.camera_t_world[frame], xyz)


def _centred(image_H_wall: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    """Homographies (N, 3, 3) with pixels shifted to the image centre and scaled by the width."""
    w, h = size
    T = np.array([[1.0 / w, 0.0, -(w - 1) / (2.0 * w)], [0.0, 1.0 / w, -(h - 1) / (2.0 * w)], [0.0, 0.0, 1.0]])
    return T @ image_H_wall


def _prior_focal(width: int, prior_hfov_deg: float) -> float:
    return float((width / 2.0) / np.tan(np.radians(prior_hfov_deg) / 2.0))


def _focal_estimates(wall_H_image: np.ndarray, mapped: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    """Plausible per-frame focal lengths (px) from the homographies' rotation constraints."""
    w = size[0]
    ok = mapped & np.isfinite(wall_H_image).all(axis=(1, 2))
    if not ok.any():
        return np.zeros(0)
    H = _centred(np.linalg.inv(wall_H_image[ok]), size)
    h1, h2 = H[:, :, 0], H[:, :, 1]
    a = np.stack([h1[:, 0] * h2[:, 0] + h1[:, 1] * h2[:, 1], (h1[:, :2] ** 2).sum(1) - (h2[:, :2] ** 2).sum(1)], 1)
    b = np.stack([h1[:, 2] * h2[:, 2], h1[:, 2] ** 2 - h2[:, 2] ** 2], 1)
    inv_f2 = -(a * b).sum(1) / np.maximum((a * a).sum(1), 1e-300)  # in units of the width
    f = np.full(len(inv_f2), np.nan)
    f[inv_f2 > 0] = w / np.sqrt(inv_f2[inv_f2 > 0])
    hfov = np.degrees(2.0 * np.arctan((w / 2.0) / f))
    return f[(hfov >= _HFOV_RANGE_DEG[0]) & (hfov <= _HFOV_RANGE_DEG[1])]


def _focal(wall_H_image: np.ndarray, mapped: np.ndarray, size: tuple[int, int], prior_hfov_deg: float
           ) -> tuple[float, bool]:  # fmt: skip
    """The focal length (px) and whether the homographies gave it (else it is the prior's)."""
    f = _focal_estimates(wall_H_image, mapped, size)
    return (float(np.median(f)), True) if len(f) else (_prior_focal(size[0], prior_hfov_deg), False)


def focal_length_px(
    wall_H_image: np.ndarray, mapped: np.ndarray, size: tuple[int, int], prior_hfov_deg: float
) -> float:
    """Focal length (px) of a clip's camera: the median of its frames' estimates, else the prior.

    ``wall_H_image`` (N, 3, 3) maps pixels of frame k to wall-plane coordinates; ``mapped`` (N,)
    bool; ``size`` (width, height) px. Per frame, the two rotation constraints on the homography's
    columns give ``1 / f²`` in a least-squares sense; frames whose estimate is no plausible field
    of view (:data:`_HFOV_RANGE_DEG`) are ignored.
    """
    return _focal(wall_H_image, mapped, size, prior_hfov_deg)[0]


def plane_poses(wall_H_image: np.ndarray, size: tuple[int, int], focal_px: float) -> tuple[np.ndarray, np.ndarray]:
    """Raw ``[r1 r2 r3]`` (n, 3, 3) and ``t`` (n, 3) of mapped homographies (n, 3, 3): camera from plane.

    ``r1``, ``r2`` are the scaled homography columns (not re-orthonormalised), ``r3 = r1 × r2``;
    the sign is the homography's (see :func:`wall_cameras` for a proper rotation).
    """
    w = size[0]
    M = _centred(np.linalg.inv(wall_H_image), size)
    M[:, :2, :] *= w / focal_px  # K^-1 (normalised coordinates)
    scale = 2.0 / (np.linalg.norm(M[:, :, 0], axis=1) + np.linalg.norm(M[:, :, 1], axis=1))
    r1, r2, t = (M[:, :, j] * scale[:, None] for j in range(3))
    return np.stack([r1, r2, np.cross(r1, r2)], axis=2), t


def _proper_rotations(R_raw: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Nearest rotations to ``R_raw`` with the camera on the wall's outer side (+normal)."""
    centre_n = -np.einsum("ni,ni->n", R_raw[:, :, 2], t)
    flip = centre_n < 0  # the homography's overall sign put the camera behind the wall: negate r1, r2, t
    R_raw, t = R_raw.copy(), t.copy()
    R_raw[flip, :, :2] *= -1.0
    t[flip] *= -1.0
    U, _, Vt = np.linalg.svd(R_raw)
    D = np.ones((len(U), 3))
    D[:, 2] = np.sign(np.linalg.det(U @ Vt))
    return np.einsum("nij,nj,njk->nik", U, D, Vt), t


def _planar(wall, size: tuple[int, int], prior_hfov_deg: float) -> WallCameras:
    n = len(wall.mapped)
    ok = wall.mapped & np.isfinite(wall.wall_H_image).all(axis=(1, 2))
    f, estimated = _focal(wall.wall_H_image, wall.mapped, size, prior_hfov_deg)
    K = np.array([[f, 0.0, (size[0] - 1) / 2.0], [0.0, f, (size[1] - 1) / 2.0], [0.0, 0.0, 1.0]])
    R, t = np.full((n, 3, 3), np.nan), np.full((n, 3), np.nan)
    if ok.any():
        R_raw, t_raw = plane_poses(wall.wall_H_image[ok], size, f)
        camera_R_plane, t[ok] = _proper_rotations(R_raw, t_raw)
        theta = np.radians(wall.tilt_deg)  # plane axes u, v, n in W (pipeline.wall.plane_to_world)
        world_R_plane = np.stack([[1.0, 0.0, 0.0], [0.0, np.cos(theta), np.sin(theta)], wall_normal(wall.tilt_deg)], 1)
        R[ok] = camera_R_plane @ world_R_plane.T
    approximate = bool(wall.approximate or not estimated)
    return WallCameras(np.broadcast_to(K, (n, 3, 3)).copy(), R, t, ok, approximate)


def _sfm(wall) -> WallCameras:
    reg = wall.surface.registration
    n = len(reg.registered)
    ok = reg.registered & np.isfinite(reg.world_T_camera).all(axis=(1, 2))
    K, R, t = np.full((n, 3, 3), np.nan), np.full((n, 3, 3), np.nan), np.full((n, 3), np.nan)
    f, cx, cy = reg.camera_params[:, 0], reg.camera_params[:, 1] - 0.5, reg.camera_params[:, 2] - 0.5
    K[:] = 0.0
    K[:, 0, 0], K[:, 1, 1], K[:, 0, 2], K[:, 1, 2], K[:, 2, 2] = f, f, cx, cy, 1.0
    camera_T_world = np.linalg.inv(reg.world_T_camera[ok])
    R[ok], t[ok] = camera_T_world[:, :3, :3], camera_T_world[:, :3, 3]
    return WallCameras(K, R, t, ok, bool(wall.approximate))


def wall_cameras(wall, size: tuple[int, int], prior_hfov_deg: float) -> WallCameras:
    """The camera of every frame of a :class:`~pipeline.wall.WallModel` seen in images of ``size`` (w, h) px."""
    return _sfm(wall) if wall.surface is not None else _planar(wall, size, prior_hfov_deg)
