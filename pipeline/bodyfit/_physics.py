"""A centre-of-mass path the contacts can carry: the centroidal dynamics under the contacts, fitted
after the kinematic fit (as physics-based monocular capture does, e.g. Rempe et al. 2020).

The root rows of the equation of motion are the centroidal dynamics, which joint torques do not
enter: ``m (c'' - g) = sum f_i`` and ``dL/dt = sum (p_i - c) x f_i`` about the centre of mass c.
Unknowns, per regular frame of the climb proper: c (3) and the force f_i (3) of each limb the
dynamics stage has available there (its contact model: ``pipeline.dynamics``' availabilities and
cones). Fixed from the kinematic fit: the contact points p_i and the angular momentum's rate dL/dt
(a change of c with the limbs on their holds is mostly a change of posture, which this leaves to the
re-fit). Residuals, each over its standard deviation (``BodyFitConfig.physics_*``):

- the two balance equations (central second differences at the regular step, as the dynamics stage
  takes them), per frame jointly soft-L1 beyond ``physics_robust_scale`` sigmas: a frame the contacts
  cannot carry at any nearby c (a limb the contacts stage missed) lets go and stays unsupported;
- c against the kinematic fit's, across the camera's ray (``physics_com_sigma_m``, what the image
  fixes) and along it (``physics_depth_sigma_m``, what it barely fixes);
- c at least ``physics_wall_distance_m`` out of the wall plane (a stiff penalty, 1 mm): a body
  cannot hang inside the wall;
- the third difference of c (``physics_jerk_sigma``): without it the fit kicks the body with a
  single frame's impulse at a bilateral hand (gym: 60 m/s², 6.7 body weights, for one frame);
- a foot's force outside its friction cone (a penalty per facet, ``physics_cone_sigma_n``), and a
  weak prior on every force (``physics_force_sigma_n``) that fixes the squeeze between two hands.

Solved by Levenberg-Marquardt on the sparse normal equations, the unknowns ordered frame by frame so
that they are banded (LAPACK's banded Cholesky; a general sparse LU was 3-4x slower per step).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
import scipy.sparse as sp
from scipy.linalg import solveh_banded

from pipeline.body import BodyModel, body_data, com, contact_points
from pipeline.bodyfit._config import BodyFitConfig
from pipeline.dynamics import ContactSpec, finite_differences

__all__ = ["CentroidalFit", "centroidal_fit", "momentum_rate", "solve_centroidal"]

G = 9.81
_UP = np.array([0.0, 1.0, 0.0])  # W: y up
_WALL_SIGMA_M = 1e-3  # the wall is a constraint, not a preference


@dataclass(frozen=True)
class CentroidalFit:
    """c (N, 3) the fitted centre of mass, m; f (N, 4, 3) the limbs' forces, N (0 where unavailable);
    c_kin (N, 3) the kinematic fit's; moment_residual, force_residual (N,) the balance's residuals
    per frame at the solution, N m and N (0 at the ends, which have no second difference);
    ``rate`` (N, 6) the centroidal momentum's rate the forces give (linear N, then angular about c,
    N m: what the body's motion must have for them to carry it); iterations."""

    c: np.ndarray
    f: np.ndarray
    c_kin: np.ndarray
    moment_residual: np.ndarray
    force_residual: np.ndarray
    rate: np.ndarray
    iterations: int

    def carried(self, force_sigma_n: float, moment_sigma_nm: float) -> np.ndarray:
        """(N,) bool: interior frames whose balance the forces meet within 3 sigmas."""
        ok = (self.moment_residual < 3 * moment_sigma_nm) & (self.force_residual < 3 * force_sigma_n)
        ok[[0, -1]] = False
        return ok


def _skew(r: np.ndarray) -> np.ndarray:
    """(..., 3, 3) cross-product matrices."""
    s = np.zeros((*r.shape[:-1], 3, 3))
    s[..., 0, 1], s[..., 0, 2], s[..., 1, 2] = -r[..., 2], r[..., 1], -r[..., 0]
    return s - np.swapaxes(s, -1, -2)


def momentum_rate(body: BodyModel, q: np.ndarray, dt: float) -> np.ndarray:
    """(N, 6) the centroidal momentum's rate, linear (N) then angular about the centre of mass (N m),
    W, of the motion ``q`` (N, nq) at step ``dt`` (the dynamics stage's finite differences)."""
    v, a = finite_differences(body, q, dt)
    data = body_data(body)
    rate = np.zeros((len(q), 6))
    for k in range(len(q)):
        pin.computeCentroidalMomentumTimeVariation(body.model, data, q[k], v[k], a[k])
        rate[k] = data.dhg.vector
    return rate


class _Problem:
    """Residuals and sparse Jacobian of the centroidal fit (module docstring)."""

    def __init__(self, mass: float, c_kin: np.ndarray, p: np.ndarray, l_rate: np.ndarray, dt: float,
                 contacts: ContactSpec, rays: np.ndarray, wall: tuple[np.ndarray, float],
                 config: BodyFitConfig) -> None:  # fmt: skip
        n = len(c_kin)
        self.n, self.m, self.dt, self.cfg = n, float(mass), dt, config
        self.c_kin, self.p, self.l_rate = c_kin, p, l_rate
        self.wall_normal, self.wall_offset = np.asarray(wall[0], float), float(wall[1])
        self.pairs = np.argwhere(contacts.available)  # (P, 2) frame, limb
        self.n_x = 3 * n + 3 * len(self.pairs)
        self.inner = np.arange(1, n - 1)
        # the prior's rows: two directions across the camera's ray and the ray itself, each over its sigma
        t1 = np.cross(rays, _UP)
        t1 /= np.maximum(np.linalg.norm(t1, axis=1, keepdims=True), 1e-9)
        t2 = np.cross(rays, t1)
        s_in, s_ray = config.physics_com_sigma_m, config.physics_depth_sigma_m
        self.prior = np.stack([t1 / s_in, t2 / s_in, rays / s_ray], axis=1)  # (N, 3, 3)
        # the unknowns frame by frame (c_k, then frame k's forces): a frame couples only with its three
        # neighbours each side (the jerk's stencil), so the normal equations are banded in that order
        frame_of = np.r_[np.repeat(np.arange(n), 3), np.repeat(self.pairs[:, 0], 3)]
        self.order = np.argsort(frame_of, kind="stable")
        self.position = np.argsort(self.order)  # column of each unknown in that order
        cone = contacts.cone_rows(n)  # (N, n_unilateral, F, 3)
        unilateral = np.flatnonzero(contacts.unilateral)
        self.cone = {int(i): cone[:, j] for j, i in enumerate(unilateral)}

    def split(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        c = x[: 3 * self.n].reshape(self.n, 3)
        f = np.zeros((self.n, 4, 3))
        f[self.pairs[:, 0], self.pairs[:, 1]] = x[3 * self.n :].reshape(-1, 3)
        return c, f

    def balance(self, c: np.ndarray, f: np.ndarray) -> np.ndarray:
        """(N - 2, 6) the interior frames' unscaled residuals: force (N), then moment (N m)."""
        k = self.inner
        acc = (c[k + 1] - 2 * c[k] + c[k - 1]) / self.dt**2
        force = self.m * (acc + G * _UP) - f[k].sum(1)
        moment = self.l_rate[k] - np.einsum("kiab,kib->ka", _skew(self.p[k] - c[k][:, None]), f[k])
        return np.hstack([force, moment])

    def evaluate(self, x: np.ndarray) -> tuple[np.ndarray, Callable[[], sp.csr_matrix]]:
        """Residuals, and their Jacobian's builder (its columns in the banded order, ``self.order``): the
        solver builds it only at the steps it takes."""
        cfg, n, k = self.cfg, self.n, self.inner
        c, f = self.split(x)
        rows, cols, vals, res = [], [], [], []
        row0 = 0

        def add(r: np.ndarray, cc: np.ndarray, v: np.ndarray) -> None:
            r, cc, v = np.broadcast_arrays(r, cc, v)
            rows.append(r.ravel() + row0)
            cols.append(cc.ravel())
            vals.append(v.ravel())

        # balance, per frame soft-L1 of its 6 scaled rows
        scale = np.r_[np.full(3, cfg.physics_force_balance_sigma_n), np.full(3, cfg.physics_moment_sigma_nm)]
        e = self.balance(c, f) / scale
        s = (e**2).sum(1) / cfg.physics_robust_scale**2
        with np.errstate(invalid="ignore", divide="ignore"):
            w = np.where(s > 1e-12, np.sqrt(2.0 * (np.sqrt(1.0 + s) - 1.0) / s), 1.0)
        res.append((e * w[:, None]).ravel())
        wr = (w[:, None] / scale[None]).ravel()  # per row factor
        r_of = lambda j, a: 6 * (j - 1) + a  # noqa: E731  row of interior frame j, component a
        a3 = np.arange(3)
        for shift, coef in ((-1, 1.0), (0, -2.0), (1, 1.0)):  # force rows on c
            rr = r_of(k[:, None], a3[None])
            add(rr, 3 * (k + shift)[:, None] + a3[None], coef * self.m / self.dt**2 * wr[rr])
        # moment rows on c: d/dc [-(p - c) x f] = -[f]x
        skew_f = _skew(f[k].sum(1))  # sum over limbs of [f_i]x
        rr = np.broadcast_to(r_of(k[:, None, None], 3 + a3[:, None]), (len(k), 3, 3))
        add(rr, 3 * k[:, None, None] + a3[None, None, :], -skew_f * wr[rr])
        # force rows on f: -I; moment rows on f: -[p - c]x
        pairs = self.pairs
        inner = (pairs[:, 0] >= 1) & (pairs[:, 0] <= n - 2)
        pj = np.flatnonzero(inner)
        kk, ii = pairs[pj, 0], pairs[pj, 1]
        fcol = 3 * n + 3 * pj[:, None] + a3[None]
        rr = r_of(kk[:, None], a3[None])
        add(rr, fcol, -wr[rr])
        lever = _skew(self.p[kk, ii] - c[kk])
        rr = np.broadcast_to(r_of(kk[:, None, None], 3 + a3[:, None]), (len(kk), 3, 3))
        add(rr, np.broadcast_to(fcol[:, None, :], (len(kk), 3, 3)), -lever * wr[rr])
        row0 += 6 * len(k)

        # prior on c
        d = np.einsum("kab,kb->ka", self.prior, c - self.c_kin)
        res.append(d.ravel())
        rr = 3 * np.arange(n)[:, None, None] + a3[None, :, None]
        add(np.broadcast_to(rr, (n, 3, 3)), np.broadcast_to(3 * np.arange(n)[:, None, None] + a3, (n, 3, 3)),
            self.prior)  # fmt: skip
        row0 += 3 * n

        # smooth: the third difference of c (no single-frame kick a bilateral hand could give)
        j = np.arange(1, n - 2)
        jerk = (c[j + 2] - 3 * c[j + 1] + 3 * c[j] - c[j - 1]) / (self.dt**3 * cfg.physics_jerk_sigma)
        res.append(jerk.ravel())
        rr, unit = 3 * (j - 1)[:, None] + a3[None], 1.0 / (self.dt**3 * cfg.physics_jerk_sigma)
        for shift, coef in ((-1, -1.0), (0, 3.0), (1, -3.0), (2, 1.0)):
            add(rr, 3 * (j + shift)[:, None] + a3[None], np.full(rr.shape, coef * unit))
        row0 += 3 * len(j)

        # in front of the wall
        depth = c @ self.wall_normal - self.wall_offset
        behind = depth < cfg.physics_wall_distance_m
        res.append(np.where(behind, cfg.physics_wall_distance_m - depth, 0.0) / _WALL_SIGMA_M)
        add(np.arange(n)[:, None], 3 * np.arange(n)[:, None] + a3,
            -behind[:, None].astype(float) * self.wall_normal[None] / _WALL_SIGMA_M)  # fmt: skip
        row0 += n

        # cones of the feet (active facets only) and the forces' prior
        fp = x[3 * n :].reshape(-1, 3)
        for i, rows_i in self.cone.items():
            sel = np.flatnonzero(pairs[:, 1] == i)
            facets = rows_i[pairs[sel, 0]]  # (S, F, 3)
            out = np.einsum("sfa,sa->sf", facets, fp[sel])
            active = out > 0
            nf = facets.shape[1]
            res.append(np.where(active, out, 0.0).ravel() / cfg.physics_cone_sigma_n)
            rr = np.arange(len(sel) * nf).reshape(len(sel), nf)
            add(np.broadcast_to(rr[..., None], (*rr.shape, 3)),
                np.broadcast_to(3 * n + 3 * sel[:, None, None] + a3, (len(sel), nf, 3)),
                facets * active[..., None] / cfg.physics_cone_sigma_n)  # fmt: skip
            row0 += len(sel) * nf
        res.append(fp.ravel() / cfg.physics_force_sigma_n)
        add(np.arange(fp.size), 3 * n + np.arange(fp.size), np.full(fp.size, 1.0 / cfg.physics_force_sigma_n))
        row0 += fp.size

        def jacobian() -> sp.csr_matrix:
            cols_banded = self.position[np.concatenate(cols)]
            return sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), cols_banded)), shape=(row0, self.n_x))

        return np.concatenate(res), jacobian


def _normal_equations(J: sp.csr_matrix, r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``JᵀJ`` in LAPACK's lower band storage and ``Jᵀr``, in the banded order of ``J``'s columns."""
    Jt = J.T.tocsr()
    H = (Jt @ J).tocoo()
    low = H.row >= H.col
    rows, cols, vals = H.row[low], H.col[low], H.data[low]
    band = np.zeros((int((rows - cols).max()) + 1, H.shape[0]))
    band[rows - cols, cols] = vals  # the product has no duplicate entries
    return band, Jt @ r


def _damped_step(band: np.ndarray, g: np.ndarray, order: np.ndarray, lam: float) -> np.ndarray:
    """The Levenberg-Marquardt step ``(JᵀJ + λ diag(JᵀJ)) δ = -Jᵀr`` for the unknowns, from the normal
    equations in the frame ``order`` (a permutation that makes ``JᵀJ`` banded), solved banded."""
    damped = band.copy()
    damped[0] += lam * band[0] + 1e-9
    step = np.empty(len(order))
    step[order] = solveh_banded(damped, -g, lower=True, check_finite=False)
    return step


def centroidal_fit(body: BodyModel, q: np.ndarray, dt: float, contacts: ContactSpec, rays: np.ndarray,
                   wall: tuple[np.ndarray, float], config: BodyFitConfig) -> CentroidalFit:  # fmt: skip
    """The centre-of-mass path of the motion ``q`` (N, nq, regular step ``dt``) that the limbs
    ``contacts`` has available can carry (module docstring); ``rays`` (N, 3) unit camera rays
    towards each frame's centre of mass; ``wall`` the plane ``normal · X = offset`` it stays in front of."""
    data = body_data(body)
    c_kin, p = com(body, data, q), contact_points(body, data, q)
    return solve_centroidal(body.mass, c_kin, p, momentum_rate(body, q, dt)[:, 3:], dt, contacts, rays, wall, config)


def solve_centroidal(mass: float, c_kin: np.ndarray, p: np.ndarray, l_rate: np.ndarray, dt: float,
                     contacts: ContactSpec, rays: np.ndarray, wall: tuple[np.ndarray, float],
                     config: BodyFitConfig) -> CentroidalFit:  # fmt: skip
    """:func:`centroidal_fit` of a body of ``mass`` kg from its kinematic centre of mass ``c_kin``
    (N, 3), contact points ``p`` (N, 4, 3) and angular momentum rate ``l_rate`` (N, 3), W."""
    problem = _Problem(mass, c_kin, p, l_rate, dt, contacts, rays, wall, config)
    x = np.zeros(problem.n_x)
    x[: 3 * problem.n] = c_kin.ravel()
    r, jacobian = problem.evaluate(x)
    band, g = _normal_equations(jacobian(), r)
    cost, lam, it = float(r @ r), 1e-3, 0
    while it < config.physics_iterations:
        it += 1
        step = _damped_step(band, g, problem.order, lam)  # a rejected step keeps the normal equations
        r_try, jacobian = problem.evaluate(x + step)
        cost_try = float(r_try @ r_try)
        if cost_try < cost:
            done = cost - cost_try < 1e-6 * cost
            x, r, cost, lam = x + step, r_try, cost_try, max(lam / 3.0, 1e-9)
            band, g = _normal_equations(jacobian(), r)
            if done:
                break
        else:
            lam *= 4.0
            if lam > 1e8:
                break
    c, f = problem.split(x)
    residual = np.zeros((problem.n, 6))
    residual[problem.inner] = problem.balance(c, f)
    rate = np.hstack([f.sum(1) - mass * G * _UP, np.einsum("kiab,kib->ka", _skew(p - c[:, None]), f)])
    return CentroidalFit(c, f, c_kin, np.linalg.norm(residual[:, 3:], axis=1), np.linalg.norm(residual[:, :3], axis=1),
                         rate, it)  # fmt: skip
