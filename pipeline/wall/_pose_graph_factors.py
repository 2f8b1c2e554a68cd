"""The factors of the wall pose graph (``_pose_graph``) and their residuals with a sparse analytic Jacobian.

Unknowns: per solved frame, the 8 free entries δ of ``D`` in ``image_H_wall = N^-1 (I + D(δ)) N
image_H_wall_0``. A factor is a wall point seen in frame a: against its detected pixel (a reference)
or against its projection into frame b carried into a by the tracked link (a link sample). The
wall point is stored as ``q = N image_H_wall_0 (u, v, 1)``, so a projection is ``(I + D) q``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.sparse import csr_matrix

from pipeline.wall._chain import Track
from pipeline.wall._homography import HomographyFit, apply_homography
from pipeline.wall._references import Correspondences

__all__ = ["Factors", "GraphProblem", "build_factors", "corrections", "point_norms"]

_GRID = 4  # link sample points per side of the frame
_OUTLIER_SIGMAS = 3.0  # a factor this many sigmas off counts as down-weighted (diagnostics only)


@dataclass(frozen=True)
class Factors:
    """Point factors of the graph: a wall point seen in frame ``a`` (and, for a link, in ``b``).

    Reference factors (``b == -1``): the projection into a against ``target_px``. Link factors: the
    projection into a against the projection into b carried into a by the tracked ``a_H_b``.
    """

    a: np.ndarray  # (R,) column of the frame (the key frame of a link)
    b: np.ndarray  # (R,) column of the link's tracked frame, -1 for a reference
    qa: np.ndarray  # (R, 3) the wall point in a's normalised pixels (initial homography), q[2] = 1
    qb: np.ndarray  # (R, 3) same in b's (links only)
    target_px: np.ndarray  # (R, 2) the detected pixel (references only)
    a_H_b: np.ndarray  # (R, 3, 3) pixels of b -> pixels of a (links only)  # noqa: N815
    sigma: np.ndarray  # (R,) px
    group: np.ndarray  # (R,) id of the link (>= 0) or of the reference frame (-1 - frame column)


def _normalised(Q: np.ndarray, uv: np.ndarray) -> np.ndarray:
    """Wall points uv (R, 2) through per-row homographies Q (R, 3, 3), scaled to q[2] = 1."""
    q = np.einsum("rij,rj->ri", Q, np.hstack([uv, np.ones((len(uv), 1))]))
    return q / q[:, 2:3]


def build_factors(
    track: Track, refs: Correspondences, anchors: dict[int, HomographyFit], column: np.ndarray,
    wall_H: np.ndarray, Q0: np.ndarray, size: tuple[int, int], *, reference_sigma_px: float, link_floor_px: float,
) -> Factors | None:  # fmt: skip
    """The factors of the frames with a ``column`` >= 0 (their index among the unknowns); None without references."""
    ref_rows = _reference_rows(refs, anchors, column)
    if ref_rows is None:
        return None
    a_ref, uv_ref, px_ref = ref_rows
    a_l, b_l, uv_l, M_l, sig_l, grp_l = _link_rows(track, wall_H, column, size, link_floor_px)
    a = np.concatenate([a_ref, a_l])
    b = np.concatenate([np.full(len(a_ref), -1), b_l])
    qa = _normalised(Q0[a], np.vstack([uv_ref, uv_l]))
    qb = np.vstack([np.zeros((len(a_ref), 3)), _normalised(Q0[b_l], uv_l)])
    target = np.vstack([px_ref, np.zeros((len(a_l), 2))])
    a_H_b = np.concatenate([np.broadcast_to(np.eye(3), (len(a_ref), 3, 3)), M_l])
    sigma = np.concatenate([np.full(len(a_ref), reference_sigma_px), sig_l])
    group = np.concatenate([-1 - a_ref, grp_l])
    return Factors(a, b, qa, qb, target, a_H_b, sigma, group)


def _reference_rows(refs, anchors, column):
    """(column, wall uv, pixel) of every reference point seen in a solved frame; RANSAC outliers dropped."""
    frames, uv, px = [], [], []
    for t in sorted(refs):
        pixels, wall_uv = refs[t]
        if column[t] < 0:
            continue
        fit = anchors.get(t)
        keep = fit.inliers if fit and len(fit.inliers) == len(pixels) else np.ones(len(pixels), bool)
        frames.append(np.full(int(keep.sum()), column[t]))
        uv.append(wall_uv[keep])
        px.append(pixels[keep])
    if not frames or sum(len(f) for f in frames) == 0:
        return None
    return np.concatenate(frames), np.vstack(uv), np.vstack(px)


def _link_rows(track: Track, wall_H, column, size, link_floor_px: float):
    """Sample wall points of every link t -> key(t) between solved frames, with the link's sigma."""
    w, h = size
    axes = np.linspace(0.1, 0.9, _GRID)
    grid = np.stack(np.meshgrid(axes * (w - 1), axes * (h - 1)), -1).reshape(-1, 2)
    a, b, uv, M, sigma, group = [], [], [], [], [], []
    for t in np.flatnonzero(column >= 0):
        key = int(track.key_frame[t])
        if key < 0 or column[key] < 0:
            continue
        a_H_b = np.linalg.inv(track.root_H_image[key]) @ track.root_H_image[t]
        seen = apply_homography(a_H_b, grid)
        both = np.all((seen >= 0) & (seen <= [w - 1, h - 1]), axis=1)
        samples = grid[both] if both.sum() >= 4 else grid
        n = max(int(track.inliers[t]), 8)
        k = len(samples)
        a.append(np.full(k, column[key]))
        b.append(np.full(k, column[t]))
        uv.append(apply_homography(wall_H[t], samples))
        M.append(np.broadcast_to(a_H_b / a_H_b[2, 2], (k, 3, 3)))
        sigma.append(np.full(k, np.hypot(track.rmse_px[t] * np.sqrt(8.0 / n), link_floor_px)))
        group.append(np.full(k, t))
    if not a:
        return np.zeros(0, int), np.zeros(0, int), np.zeros((0, 2)), np.zeros((0, 3, 3)), np.zeros(0), np.zeros(0, int)
    return (np.concatenate(a), np.concatenate(b), np.vstack(uv), np.concatenate(M), np.concatenate(sigma),
            np.concatenate(group))  # fmt: skip


def point_norms(residuals: np.ndarray) -> np.ndarray:
    """Length (R,) of each point factor's 2D residual, from the flat residual vector (2 R,)."""
    return np.linalg.norm(residuals.reshape(-1, 2), axis=1)


def corrections(x: np.ndarray) -> np.ndarray:
    """(F, 3, 3) I + D(δ) of the parameter vector (8 F,)."""
    d = x.reshape(-1, 8)
    C = np.zeros((len(d), 3, 3))
    C[:, 0, :], C[:, 1, :], C[:, 2, :2] = d[:, 0:3], d[:, 3:6], d[:, 6:8]
    return C + np.eye(3)


class GraphProblem:
    """Residuals (in standard deviations) and their sparse analytic Jacobian."""

    def __init__(self, factors: Factors, n_frames: int, scale: float, centre: np.ndarray) -> None:
        self.f, self._n, self._scale, self._centre = factors, n_frames, scale, centre
        self._links = factors.b >= 0
        r = len(factors.a)
        rows = np.repeat(np.arange(2 * r).reshape(r, 2), 8, axis=1).reshape(r, 2, 8)
        cols_a = np.broadcast_to((8 * factors.a[:, None] + np.arange(8))[:, None, :], (r, 2, 8))
        cols_b = np.broadcast_to((8 * np.maximum(factors.b, 0)[:, None] + np.arange(8))[:, None, :], (r, 2, 8))
        # Jacobian entries: all rows wrt frame a, then the link rows wrt frame b (the order of jacobian()'s data)
        self._rows = np.concatenate([rows.ravel(), rows[self._links].ravel()])
        self._cols = np.concatenate([cols_a.ravel(), cols_b[self._links].ravel()])
        self._shape = (2 * r, 8 * n_frames)

    def _project(self, x: np.ndarray, frame: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Pixels (R, 2) of normalised points q (R, 3) under frame's correction, and d pixels / dδ (R, 2, 8)."""
        d = x.reshape(-1, 8)[frame]
        y0 = q[:, 0] + d[:, 0] * q[:, 0] + d[:, 1] * q[:, 1] + d[:, 2] * q[:, 2]
        y1 = q[:, 1] + d[:, 3] * q[:, 0] + d[:, 4] * q[:, 1] + d[:, 5] * q[:, 2]
        y2 = q[:, 2] + d[:, 6] * q[:, 0] + d[:, 7] * q[:, 1]
        s = self._scale
        px = s * np.stack([y0 / y2, y1 / y2], axis=1) + self._centre
        J = np.zeros((len(q), 2, 8))
        J[:, 0, 0:3] = s * q / y2[:, None]
        J[:, 1, 3:6] = s * q / y2[:, None]
        J[:, 0, 6:8] = -(s * y0 / y2**2)[:, None] * q[:, :2]
        J[:, 1, 6:8] = -(s * y1 / y2**2)[:, None] * q[:, :2]
        return px, J

    def _predicted(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(in a, its Jacobian, the target in a, the target's Jacobian wrt b for the link rows)."""
        f = self.f
        pa, Ja = self._project(x, f.a, f.qa)
        target, Jt = f.target_px.copy(), np.zeros((int(self._links.sum()), 2, 8))
        if self._links.any():
            pb, Jb = self._project(x, f.b[self._links], f.qb[self._links])
            M = f.a_H_b[self._links]
            ph = np.einsum("rij,rj->ri", M, np.hstack([pb, np.ones((len(pb), 1))]))
            moved = ph[:, :2] / ph[:, 2:3]
            dM = (M[:, :2, :2] - moved[:, :, None] * M[:, 2:3, :2]) / ph[:, 2:3, None]  # d moved / d pb
            target[self._links] = moved
            Jt = np.einsum("rij,rjk->rik", dM, Jb)
        return pa, Ja, target, Jt

    def residuals(self, x: np.ndarray) -> np.ndarray:
        pa, _, target, _ = self._predicted(x)
        return ((pa - target) / self.f.sigma[:, None]).ravel()

    def jacobian(self, x: np.ndarray) -> csr_matrix:
        _, Ja, _, Jt = self._predicted(x)
        inv_sigma = 1.0 / self.f.sigma
        data = np.concatenate([(Ja * inv_sigma[:, None, None]).ravel(),
                               (-Jt * inv_sigma[self._links][:, None, None]).ravel()])  # fmt: skip
        return csr_matrix((data, (self._rows, self._cols)), shape=self._shape)

    def diagnostics(self, fit, x0: np.ndarray) -> dict:
        """Counts of the factors and of those the robust loss down-weighted (> 3 sigma after the solve)."""
        r = point_norms(fit.fun)
        links, refs = self._links, ~self._links
        off_links = np.unique(self.f.group[links & (r > _OUTLIER_SIGMAS)])
        return {
            "method": "pose_graph", "frames": self._n, "links": int(np.unique(self.f.group[links]).size),
            "reference_points": int(refs.sum()), "links_downweighted": int(off_links.size),
            "reference_points_downweighted": int((refs & (r > _OUTLIER_SIGMAS)).sum()),
            "evaluations": int(fit.nfev), "converged": bool(fit.converged),
            "median_sigmas_initial": round(float(np.median(point_norms(self.residuals(x0)))), 3),
            "median_sigmas_final": round(float(np.median(r)), 3),
        }  # fmt: skip
