"""Cameras: intrinsics, look-at placement, paths (static, pan, follow, handheld shake), projection.

A camera maps a point X_W of the wall frame to camera coordinates ``camera_R_world @ X_W +
camera_t_world`` (OpenCV axes: x right, y down, z forward), then to pixels with K and the OpenCV
distortion ``dist`` (k1, k2, p1, p2, k3).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from pipeline.synth._scene import CameraSpec

__all__ = ["Camera", "camera_path", "intrinsics", "look_at", "pinhole", "plane_homography", "project"]


@dataclass(frozen=True)
class Camera:
    """One camera pose: K (3, 3), R = camera_R_world (3, 3), t = camera_t_world (3,) m, dist (5,)."""

    K: np.ndarray
    R: np.ndarray
    t: np.ndarray
    dist: np.ndarray
    size: tuple[int, int]  # (width, height) pixels

    @property
    def centre(self) -> np.ndarray:
        """Camera centre in W, m."""
        return -self.R.T @ self.t

    def image_H_plane(self, plane_basis: np.ndarray) -> np.ndarray:  # noqa: N802
        """Homography (3, 3) wall-plane (u, v) -> undistorted pixels, for ``X = B (u, v, 1)``, H[2, 2] = 1."""
        H = plane_homography(self.K, self.R, self.t, plane_basis)
        return H / H[2, 2]


def plane_homography(K: np.ndarray, R: np.ndarray, t: np.ndarray, plane_basis: np.ndarray) -> np.ndarray:
    """Homography (3, 3), unnormalised, plane (u, v) -> undistorted pixels: ``K [R b_u, R b_v, R o + t]``."""
    return K @ np.column_stack([R @ plane_basis[:, 0], R @ plane_basis[:, 1], R @ plane_basis[:, 2] + t])


def pinhole(f_px: float, size: tuple[int, int]) -> np.ndarray:
    """K (3, 3) of a centred pinhole, focal length ``f_px``, image ``size`` (w, h); pixel centres are integers."""
    return np.array([[f_px, 0.0, (size[0] - 1) / 2], [0.0, f_px, (size[1] - 1) / 2], [0.0, 0.0, 1.0]])


def intrinsics(width: int, height: int, hfov_deg: float) -> np.ndarray:
    """K (3, 3) of a centred pinhole with horizontal field of view ``hfov_deg``; pixel centres are integers."""
    return pinhole(width / 2 / np.tan(np.radians(hfov_deg) / 2), (width, height))


def look_at(position_W: np.ndarray, target_W: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(camera_R_world, camera_t_world) of a camera at ``position_W`` looking at ``target_W``, no roll."""
    z = np.asarray(target_W, float) - np.asarray(position_W, float)
    z /= np.linalg.norm(z)
    x = np.cross(z, [0.0, 1.0, 0.0])
    if np.linalg.norm(x) < 1e-6:
        raise ValueError("look_at: the camera looks straight up or down; roll is undefined")
    x /= np.linalg.norm(x)
    R = np.stack([x, np.cross(z, x), z])  # rows: camera axes in W
    return R, -R @ np.asarray(position_W, float)


def project(camera: Camera, X_W: np.ndarray) -> np.ndarray:
    """Pixels (N, 2) (x, y) of points (N, 3) in W, lens distortion included; NaN behind the camera."""
    X = np.asarray(X_W, float).reshape(-1, 3)
    if len(X) == 0:
        return np.zeros((0, 2))
    rvec, _ = cv2.Rodrigues(camera.R)
    px, _ = cv2.projectPoints(X, rvec, camera.t, camera.K, camera.dist)
    behind = (X @ camera.R.T + camera.t)[:, 2] <= 1e-6
    px = px.reshape(-1, 2)
    px[behind] = np.nan
    return px


def _smooth(track: np.ndarray, dt: float, lag_s: float) -> np.ndarray:
    """Critically damped (two exponential stages) causal smoothing of a (N, 3) track."""
    out, a = track.copy(), 1.0 - np.exp(-dt / lag_s)
    for _ in range(2):
        for k in range(1, len(out)):
            out[k] = out[k - 1] + a * (out[k] - out[k - 1])
    return out


def _shake(n: int, dt: float, freq: float, rng: np.random.Generator) -> np.ndarray:
    """(n, 3) smooth zero-mean noise of unit RMS per axis: a few random sinusoids."""
    t = np.arange(n) * dt
    f = freq * rng.uniform(0.4, 1.8, (5, 3))
    phase = rng.uniform(0, 2 * np.pi, (5, 3))
    out = np.sin(2 * np.pi * f[None] * t[:, None, None] + phase[None]).sum(axis=1)
    return out / np.sqrt(5 / 2)


def camera_path(spec: CameraSpec, size: tuple[int, int], target_W: np.ndarray, dt: float, seed: int) -> list[Camera]:
    """One camera per frame.

    Parameters
    ----------
    target_W : ndarray, shape (N, 3)
        What pan/follow cameras track (the climber's CoM), m, one row per frame.
    dt : float
        Frame interval, s.
    """
    K = intrinsics(size[0], size[1], spec.hfov_deg)
    n = len(target_W)
    pos0, aim0 = np.asarray(spec.position_m, float), np.asarray(spec.look_at_m, float)
    smooth = _smooth(np.asarray(target_W, float), dt, spec.lag_s)
    if spec.motion == "static":
        pos, aim = np.tile(pos0, (n, 1)), np.tile(aim0, (n, 1))
    elif spec.motion == "pan":
        pos, aim = np.tile(pos0, (n, 1)), smooth
    else:
        delta = smooth - smooth[0]
        delta[:, 2] = 0.0
        pos, aim = pos0 + delta, aim0 + delta
    rng = np.random.default_rng([seed, 202])
    rot = np.radians(spec.shake.rotation_deg) * _shake(n, dt, spec.shake.frequency_hz, rng)
    pos = pos + spec.shake.translation_m * _shake(n, dt, spec.shake.frequency_hz, rng)
    dist = np.asarray(spec.distortion, float)
    cams = []
    for k in range(n):
        R, _ = look_at(pos[k], aim[k])
        R = cv2.Rodrigues(rot[k])[0] @ R
        cams.append(Camera(K, R, -R @ pos[k], dist, size))
    return cams
