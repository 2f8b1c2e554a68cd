"""Wall surfaces: wall-plane coordinates (u, v) <-> points of W, normals, ray intersections.

planar   ``X = (u, v cos θ, v sin θ)``, normal ``(0, -sin θ, cos θ)`` (as ``pipeline.wall``).
dihedral two vertical faces meeting on the line ``u = u_c``; face ``σ = sign(u - u_c)`` turned by
         ``φ_σ``: ``X = (u_c + (u - u_c) cos φ_σ, v, |u - u_c| sin φ_σ)`` (u is arc length: unfolded;
         φ_+ = ``fold_deg``, φ_- = ``fold_left_deg``, by default the same: a symmetric open book).
bulge    ``X = (u, v, h exp(-((u - u_0)^2 + (v - v_0)^2) / (2 s^2)))`` (u, v are x, y).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipeline.synth._scene_wall import SceneWall

__all__ = ["WallSurface", "make_surface"]

_NEWTON_STEPS = 12


@dataclass(frozen=True)
class WallSurface:
    """A wall surface built from a :class:`SceneWall`; every method is vectorised over points."""

    spec: SceneWall

    @property
    def is_planar(self) -> bool:
        """True for a planar wall (a homography maps it to every image)."""
        return self.spec.shape == "planar"

    def to_world(self, uv: np.ndarray) -> np.ndarray:
        """Wall-plane coordinates (N, 2) m -> points (N, 3) m in W."""
        u, v = np.asarray(uv, float).reshape(-1, 2).T
        s = self.spec
        if s.shape == "planar":
            th = np.radians(s.tilt_deg)
            return np.stack([u, v * np.cos(th), v * np.sin(th)], axis=1)
        if s.shape == "dihedral":
            du = u - s.fold_u_m
            phi = self._face_turn(du >= 0)
            return np.stack([s.fold_u_m + du * np.cos(phi), v, np.abs(du) * np.sin(phi)], axis=1)
        return np.stack([u, v, self._bump(u, v)], axis=1)

    def normal(self, uv: np.ndarray) -> np.ndarray:
        """Unit outward normals (N, 3) at wall-plane coordinates (N, 2)."""
        u, v = np.asarray(uv, float).reshape(-1, 2).T
        s = self.spec
        if s.shape == "planar":
            th = np.radians(s.tilt_deg)
            return np.tile([0.0, -np.sin(th), np.cos(th)], (len(u), 1))
        if s.shape == "dihedral":
            phi, sig = self._face_turn(u >= s.fold_u_m), np.where(u >= s.fold_u_m, 1.0, -1.0)
            return np.stack([-sig * np.sin(phi), np.zeros_like(u), np.full_like(u, np.cos(phi))], axis=1)
        gx, gy = self._bump_grad(u, v)
        n = np.stack([-gx, -gy, np.ones_like(u)], axis=1)
        return n / np.linalg.norm(n, axis=1, keepdims=True)

    def to_uv(self, X: np.ndarray) -> np.ndarray:
        """Points (N, 3) in W (on or near the wall) -> wall-plane coordinates (N, 2) of their foot."""
        X = np.asarray(X, float).reshape(-1, 3)
        s = self.spec
        if s.shape == "planar":
            th = np.radians(s.tilt_deg)
            return np.stack([X[:, 0], X[:, 1] * np.cos(th) + X[:, 2] * np.sin(th)], axis=1)
        if s.shape == "dihedral":
            dx = X[:, 0] - s.fold_u_m
            sig = np.where(dx >= 0, 1.0, -1.0)
            phi = self._face_turn(dx >= 0)
            along = dx * np.cos(phi) + sig * X[:, 2] * np.sin(phi)  # signed distance along the face
            return np.stack([s.fold_u_m + along, X[:, 1]], axis=1)
        return X[:, :2].copy()

    def intersect(self, origin: np.ndarray, dirs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Ray parameters (M,) (inf: miss) and uv (M, 2) of rays ``origin + s dirs``, dirs (M, 3) in W."""
        o, d = np.asarray(origin, float), np.asarray(dirs, float)
        if self.spec.shape == "planar":
            s = _plane_hit(o, d, np.zeros(3), self.normal(np.zeros((1, 2)))[0])
        elif self.spec.shape == "dihedral":
            s = self._dihedral_hit(o, d)
        else:
            s = self._bulge_hit(o, d)
        X = o + np.where(np.isfinite(s), s, 0.0)[:, None] * d
        uv = self.to_uv(X)
        lo_u, hi_u = self.spec.u_range_m
        lo_v, hi_v = self.spec.v_range_m
        inside = (uv[:, 0] >= lo_u) & (uv[:, 0] <= hi_u) & (uv[:, 1] >= lo_v) & (uv[:, 1] <= hi_v)
        return np.where(inside, s, np.inf), uv

    def _face_turn(self, right: np.ndarray) -> np.ndarray:
        """dihedral: each point's face turn φ_σ, rad (``right``: u >= fold_u_m)."""
        return np.radians(np.where(right, self.spec.fold_deg, self.spec.fold_left))

    def _dihedral_hit(self, o: np.ndarray, d: np.ndarray) -> np.ndarray:
        best = np.full(len(d), np.inf)
        p0 = np.array([self.spec.fold_u_m, 0.0, 0.0])
        for u_side in (1.0, -1.0):
            n = self.normal(np.array([[self.spec.fold_u_m + u_side, 0.0]]))[0]
            s = _plane_hit(o, d, p0, n)
            x = o[0] + np.where(np.isfinite(s), s, 0.0) * d[:, 0]
            ok = np.isfinite(s) & ((x - p0[0]) * u_side >= 0)
            best = np.where(ok & (s < best), s, best)
        return best

    def _bulge_hit(self, o: np.ndarray, d: np.ndarray) -> np.ndarray:
        s = _plane_hit(o, d, np.zeros(3), np.array([0.0, 0.0, 1.0]))
        s = np.where(np.isfinite(s), s, 0.0)
        for _ in range(_NEWTON_STEPS):
            x, y = o[0] + s * d[:, 0], o[1] + s * d[:, 1]
            gx, gy = self._bump_grad(x, y)
            f = o[2] + s * d[:, 2] - self._bump(x, y)
            df = d[:, 2] - gx * d[:, 0] - gy * d[:, 1]
            s = s - f / np.where(np.abs(df) > 1e-9, df, -1e-9)
        x, y = o[0] + s * d[:, 0], o[1] + s * d[:, 1]
        ok = (s > 0) & (np.abs(o[2] + s * d[:, 2] - self._bump(x, y)) < 1e-4)
        return np.where(ok, s, np.inf)

    def _bump(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        b = self.spec.bulge
        r2 = (x - b.centre_uv_m[0]) ** 2 + (y - b.centre_uv_m[1]) ** 2
        return b.height_m * np.exp(-r2 / (2 * b.sigma_m**2))

    def _bump_grad(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        b = self.spec.bulge
        h = self._bump(x, y) / b.sigma_m**2
        return -h * (x - b.centre_uv_m[0]), -h * (y - b.centre_uv_m[1])

    def plane_basis(self) -> np.ndarray:
        """Planar walls: (3, 3) columns e_u, e_v, origin: ``X = [e_u e_v o] (u, v, 1)``."""
        if not self.is_planar:
            raise ValueError(f"plane_basis: a {self.spec.shape!r} wall has no single plane")
        e = self.to_world(np.array([[1.0, 0.0], [0.0, 1.0], [0.0, 0.0]]))
        return np.column_stack([e[0] - e[2], e[1] - e[2], e[2]])


def _plane_hit(o: np.ndarray, d: np.ndarray, p0: np.ndarray, n: np.ndarray) -> np.ndarray:
    den = d @ n
    s = ((p0 - o) @ n) / np.where(np.abs(den) > 1e-12, den, np.nan)
    return np.where(np.isfinite(s) & (s > 0), s, np.inf)


def make_surface(spec: SceneWall) -> WallSurface:
    """The surface described by a scene's wall section."""
    return WallSurface(spec)
