"""Joint smoothing of a moving camera's per-frame homographies: a pose graph, solved robustly.

The chain (``_chain.anchor_chain``) maps each frame through *one* anchor: its own reference fit if it
has one, else the nearest anchor's through the tracking links. A frame whose own references are
weak (two markers, one of them half hidden by the climber or smeared by motion blur) then jumps,
and so does a frame past a bad link. Here every frame's homography is a variable, tied to

- its references (marker corners, hand-given points seen in it): the wall point's projection
  against the detected pixel, ``reference_sigma_px``;
- its tracking link t -> key (the keyframe it was matched against): a grid of wall points seen by
  both frames, projected into the key directly and through the link, with the link's own
  uncertainty ``hypot(rmse_px * sqrt(8 / inliers), link_floor_px)``,

and all of them are solved together, with a robust loss on each point factor's 2D residual
(``cauchy``, ``f_scale`` standard deviations): a frame's pose comes from its own references and
those of the frames it is tracked to, and a link or a corner that disagrees with the rest gets
next to no weight, so it cannot throw its frame off. Cauchy, not soft_l1 or Huber: a convex loss
only bounds a factor's pull, at ``f_scale / sigma``, which for a link as sure of itself as a
tracked one (0.15 px) is still the pull of dozens of marker corners: three links 5-8 px wrong put
their frames 5-10 cm off with soft_l1, under 1 cm with Cauchy (``tests/wall/test_pose_graph.py``).
The start (the chain) is good, so the loss's non-convexity costs nothing here.

Solver: iteratively reweighted Levenberg-Marquardt on the sparse normal equations, each step a
direct sparse solve (SuperLU). ``scipy.optimize.least_squares`` with the same sparse Jacobian
took 2 s on ``pan_tall`` (342 frames, references every 25th): its sparse trust-region step is
LSMR, which crawls along the long chains of links between references; its exact step needs the
Jacobian dense (11 000 x 2 736).

Parameterisation: the 8-dof homography of each frame, as a correction of the chain's, ``image_H_wall
= N^-1 (I + D(δ)) N image_H_wall_0`` (δ the 8 free entries of D, N the pixels centred and scaled by
half the longest side: δ is dimensionless and small). Not a 6-dof camera pose: the stage does not
know the intrinsics (``_camera.py`` estimates the focal length from these very homographies, later),
a zoom or a lens's distortion change them, and the links the tracker measures are homographies.

Limit: each frame has one link, so the links form a tree. Between references far apart a bad link
cannot be told from the good ones around it (no loop to outvote it); the graph then spreads the
disagreement over the links between the reference frames or puts it on one (see the README).

The Jacobian is analytic and sparse (each residual depends on one or two frames): the solve takes
~0.1 s for 150 frames of a marker pan, ~0.25 s for ``pan_tall``'s 342 (see the README).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
from scipy.sparse import csr_matrix, diags
from scipy.sparse.linalg import spsolve

from pipeline.wall._chain import Track
from pipeline.wall._homography import HomographyFit, apply_homography
from pipeline.wall._references import Correspondences

__all__ = ["GraphOptions", "Smoothed", "smooth_homographies"]

_GRID = 4  # link sample points per side of the frame
_OUTLIER_SIGMAS = 3.0  # a factor this many sigmas off counts as down-weighted (diagnostics only)


@dataclass(frozen=True)
class GraphOptions:
    """Noise model and robust loss of the pose graph (standard deviations in pixels).

    ``loss``: ``cauchy`` (default), ``soft_l1``, ``huber`` or ``linear`` (plain least squares).
    """

    reference_sigma_px: float = 0.5
    link_floor_px: float = 0.15
    loss: str = "cauchy"
    f_scale: float = 3.0  # in standard deviations: beyond it a factor's weight falls off (as 1 / r^2 for cauchy)
    max_nfev: int = 50  # Levenberg-Marquardt steps at most


@dataclass(frozen=True)
class Smoothed:
    """The pose graph's result: ``wall_H_image`` (N, 3, 3) (NaN outside ``solved``) or a reason it failed."""

    success: bool
    wall_H_image: np.ndarray  # noqa: N815
    info: dict = field(default_factory=dict)


def smooth_homographies(
    track: Track,
    refs: Correspondences,
    anchors: dict[int, HomographyFit],
    initial_wall_H: np.ndarray,
    solved: np.ndarray,
    size: tuple[int, int],
    options: GraphOptions | None = None,
) -> Smoothed:
    """Solve the pose graph over the frames ``solved`` (N,) bool, starting from ``initial_wall_H`` (N, 3, 3).

    ``solved`` must hold whole tracking segments that each contain a successful anchor (the chain's
    ``mapped``): the references fix every segment's gauge. ``anchors``' inlier masks drop a
    reference fit's RANSAC outliers; frames whose own fit failed still give their points.
    Returns a failed :class:`Smoothed` (the caller keeps the chain) when there is nothing to solve
    or the solver fails.
    """
    options = options or GraphOptions()
    start = time.perf_counter()
    if track.key_frame is None:
        return Smoothed(False, initial_wall_H, {"reason": "the track has no links (read back from mapping.npz)"})
    frames = np.flatnonzero(solved)
    column = np.full(len(solved), -1)
    column[frames] = np.arange(len(frames))
    w, h = size
    scale, centre = max(w, h) / 2.0, np.array([(w - 1) / 2.0, (h - 1) / 2.0])
    N = np.array([[1 / scale, 0, -centre[0] / scale], [0, 1 / scale, -centre[1] / scale], [0, 0, 1.0]])
    try:
        Q0 = N @ np.linalg.inv(initial_wall_H[frames])  # wall -> normalised pixels, per solved frame
        factors = _factors(track, refs, anchors, column, initial_wall_H, Q0, size, options)
        if factors is None:
            return Smoothed(False, initial_wall_H, {"reason": "no reference points in the tracked frames"})
        problem = _Problem(factors, len(frames), scale, centre)
        x0 = np.zeros(8 * len(frames))
        fit = _robust_levenberg_marquardt(problem, x0, options)
        inverse = np.linalg.inv(np.linalg.inv(N) @ _corrections(fit.x) @ Q0)
    except (ValueError, RuntimeError, np.linalg.LinAlgError) as error:
        return Smoothed(False, initial_wall_H, {"reason": f"solver failed: {error}"})
    if not np.all(np.isfinite(inverse)):
        return Smoothed(False, initial_wall_H, {"reason": "solver failed: non-finite homographies"})
    wall_H = np.full_like(initial_wall_H, np.nan)
    wall_H[frames] = inverse / inverse[:, 2:3, 2:3]
    info = problem.diagnostics(fit, x0)
    info["seconds"] = round(time.perf_counter() - start, 4)
    return Smoothed(True, wall_H, info)


@dataclass(frozen=True)
class _Factors:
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


def _factors(track, refs, anchors, column, wall_H, Q0, size, options: GraphOptions) -> _Factors | None:
    ref_rows = _reference_rows(refs, anchors, column)
    if ref_rows is None:
        return None
    a_ref, uv_ref, px_ref = ref_rows
    a_l, b_l, uv_l, M_l, sig_l, grp_l = _link_rows(track, wall_H, column, size, options)
    a = np.concatenate([a_ref, a_l])
    b = np.concatenate([np.full(len(a_ref), -1), b_l])
    qa = _normalised(Q0[a], np.vstack([uv_ref, uv_l]))
    qb = np.vstack([np.zeros((len(a_ref), 3)), _normalised(Q0[b_l], uv_l)])
    target = np.vstack([px_ref, np.zeros((len(a_l), 2))])
    a_H_b = np.concatenate([np.broadcast_to(np.eye(3), (len(a_ref), 3, 3)), M_l])
    sigma = np.concatenate([np.full(len(a_ref), options.reference_sigma_px), sig_l])
    group = np.concatenate([-1 - a_ref, grp_l])
    return _Factors(a, b, qa, qb, target, a_H_b, sigma, group)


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


def _link_rows(track: Track, wall_H, column, size, options: GraphOptions):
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
        sigma.append(np.full(k, np.hypot(track.rmse_px[t] * np.sqrt(8.0 / n), options.link_floor_px)))
        group.append(np.full(k, t))
    if not a:
        return np.zeros(0, int), np.zeros(0, int), np.zeros((0, 2)), np.zeros((0, 3, 3)), np.zeros(0), np.zeros(0, int)
    return (np.concatenate(a), np.concatenate(b), np.vstack(uv), np.concatenate(M), np.concatenate(sigma),
            np.concatenate(group))  # fmt: skip


def _norms(residuals: np.ndarray) -> np.ndarray:
    """Length (R,) of each point factor's 2D residual, from the flat residual vector (2 R,)."""
    return np.linalg.norm(residuals.reshape(-1, 2), axis=1)


def _corrections(x: np.ndarray) -> np.ndarray:
    """(F, 3, 3) I + D(δ) of the parameter vector (8 F,)."""
    d = x.reshape(-1, 8)
    C = np.zeros((len(d), 3, 3))
    C[:, 0, :], C[:, 1, :], C[:, 2, :2] = d[:, 0:3], d[:, 3:6], d[:, 6:8]
    return C + np.eye(3)


class _Problem:
    """Residuals (in standard deviations) and their sparse analytic Jacobian."""

    def __init__(self, factors: _Factors, n_frames: int, scale: float, centre: np.ndarray) -> None:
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
        r = _norms(fit.fun)
        links, refs = self._links, ~self._links
        off_links = np.unique(self.f.group[links & (r > _OUTLIER_SIGMAS)])
        return {
            "method": "pose_graph", "frames": self._n, "links": int(np.unique(self.f.group[links]).size),
            "reference_points": int(refs.sum()), "links_downweighted": int(off_links.size),
            "reference_points_downweighted": int((refs & (r > _OUTLIER_SIGMAS)).sum()),
            "evaluations": int(fit.nfev), "converged": bool(fit.converged),
            "median_sigmas_initial": round(float(np.median(_norms(self.residuals(x0)))), 3),
            "median_sigmas_final": round(float(np.median(r)), 3),
        }  # fmt: skip


@dataclass(frozen=True)
class _Fit:
    x: np.ndarray
    fun: np.ndarray
    nfev: int
    converged: bool


def _robust_weights(r: np.ndarray, options: GraphOptions) -> tuple[np.ndarray, np.ndarray]:
    """Per point factor (r (R, 2) in sigmas): its robust cost and its IRLS weight, on the 2D residual's norm."""
    c = options.f_scale
    z = np.sum(r**2, axis=1) / c**2
    if options.loss == "huber":
        cost = np.where(z <= 1, z, 2 * np.sqrt(z) - 1)
        weight = np.where(z <= 1, 1.0, 1 / np.sqrt(np.maximum(z, 1e-300)))
    elif options.loss == "cauchy":
        cost, weight = np.log1p(z), 1 / (1 + z)
    elif options.loss == "soft_l1":
        cost, weight = 2 * (np.sqrt(1 + z) - 1), 1 / np.sqrt(1 + z)
    else:  # "linear": plain least squares
        cost, weight = z, np.ones_like(z)
    return 0.5 * c**2 * cost, weight


def _robust_levenberg_marquardt(problem: _Problem, x0: np.ndarray, options: GraphOptions) -> _Fit:
    """Minimise the robust cost by iteratively reweighted Levenberg-Marquardt on the sparse normal equations.

    Each step solves ``(J' W J + λ diag(J' W J)) dx = -J' W r`` directly (SuperLU): the graph is a
    tree of links hanging off a few references, whose long chains make an iterative solver (LSMR,
    least_squares' sparse trust region) crawl: 2 s on ``pan_tall`` against ~50 ms here.
    """
    x, r = x0, problem.residuals(x0).reshape(-1, 2)
    cost, weight = _robust_weights(r, options)
    cost, lam, nfev = cost.sum(), 1e-3, 1
    for _ in range(options.max_nfev):
        J = problem.jacobian(x)
        w = np.repeat(weight, 2)
        JtW = (diags(w) @ J).T.tocsr()
        A = (JtW @ J).tocsc()
        g = JtW @ r.ravel()
        damping = lam * A.diagonal() + 1e-12
        dx = -spsolve(A + diags(damping), g)
        if not np.all(np.isfinite(dx)):
            raise RuntimeError("the normal equations are singular")
        r_new = problem.residuals(x + dx).reshape(-1, 2)
        nfev += 1
        new_cost, new_weight = _robust_weights(r_new, options)
        if new_cost.sum() < cost:
            small = cost - new_cost.sum() < 1e-9 * cost or np.abs(dx).max() < 1e-10
            x, r, weight, cost, lam = x + dx, r_new, new_weight, new_cost.sum(), max(lam / 3, 1e-9)
            if small:
                return _Fit(x, r.ravel(), nfev, True)
        else:
            lam *= 4
            if lam > 1e8:
                return _Fit(x, r.ravel(), nfev, True)  # no step lowers the cost: at its minimum
    return _Fit(x, r.ravel(), nfev, False)
