"""A small Euclidean stand-in for the physics core, to test the timing machinery on its own.

q(s) in R^8 (6 root + 2 joints), h = M a + g with constant M, 4 contacts (feet with 4-facet
pyramids, hands bilateral), QPs solved with quadprog. Not a body model: tests only.
"""

from __future__ import annotations

import numpy as np
import pytest
import quadprog

from pipeline.timing._cost import availability, contact_weights
from pipeline.timing._kkt import cone_rays
from pipeline.timing._problem import FrameTerms
from pipeline.timing._tables import PathTables

NV, NC = 8, 4


def _pyramid(mu: float = 0.8) -> np.ndarray:
    rows = np.array([[1, -mu, 0], [-1, -mu, 0], [0, -mu, 1], [0, -mu, -1]], float)
    return rows / np.linalg.norm(rows, axis=1, keepdims=True)


class ToyCones:
    """The same 4-facet pyramids on the two feet in every frame, whatever hold is nearest."""

    def rows(self, near: np.ndarray) -> np.ndarray:
        G = np.zeros((np.atleast_2d(near).shape[0], 8, 3 * NC))
        G[:, :4, 0:3] = _pyramid()
        G[:, 4:, 3:6] = _pyramid()
        return G

    def rays(self, near: np.ndarray) -> dict[int, np.ndarray]:
        return cone_rays(self.rows(near[:1])[0])


class ToyPhysics:
    """Toy path: contact 3 (LH) leaves hold A, flies and lands on hold B between s = 0.3 and 0.7."""

    n_root = 6

    def __init__(self, seed: int = 0, n_fine: int = 401) -> None:
        rng = np.random.default_rng(seed)
        A = rng.normal(size=(NV, NV))
        self.M = A @ A.T / NV + np.eye(NV) * 2.0
        self.gvec = rng.normal(size=NV) * 50.0
        self.q_a, self.q_b = rng.normal(size=NV), rng.normal(size=NV)
        self.J0, self.J1 = rng.normal(size=(3 * NC, NV)), 0.2 * rng.normal(size=(3 * NC, NV))
        self.holds = np.array([[0.2, 0.3, 0.0], [-0.2, 0.3, 0.0], [0.3, 1.8, 0.0], [-0.3, 1.8, 0.0], [-0.3, 2.4, 0.0]])
        self.w_tau = np.full(NV - 6, 10.0)
        self.cones = ToyCones()
        s = np.linspace(0.0, 1.0, n_fine)
        g = np.tile(self.gvec, (s.size, 1))
        M = np.tile(self.M, (s.size, 1, 1))
        self.tables = PathTables(s, M, np.zeros_like(g), g, self._J(s), self._p(s), self._q(s) - self._q(s[:1]))

    def _q(self, s):
        u = 3 * s**2 - 2 * s**3
        return self.q_a + np.outer(u, self.q_b - self.q_a) + 0.1 * np.sin(3 * s)[:, None]

    def _J(self, s):  # noqa: N802
        return self.J0[None] + s[:, None, None] * self.J1[None]

    def _p(self, s):
        p = np.tile(self.holds[:4], (s.size, 1, 1))
        u = np.clip((s - 0.3) / 0.4, 0.0, 1.0)
        u = 3 * u**2 - 2 * u**3  # C1 at the ends of the move, like the real trajectory stage
        p[:, 3] = (1 - u)[:, None] * self.holds[3] + u[:, None] * self.holds[4]
        p[:, 3, 2] += 0.3 * np.sin(np.pi * u)
        return p

    cones = None  # set in __init__: a ToyCones

    def solve(self, h, J, w_f, G):
        """Per-frame QP with quadprog: forces (N, 12) and active facets (N, 8)."""
        f = np.zeros((h.shape[0], 3 * NC))
        for k in range(h.shape[0]):
            Jr, Jt = J[k][:, :6], J[k][:, 6:]
            H = Jt @ (self.w_tau[:, None] * Jt.T) + np.diag(w_f[k])
            a = Jt @ (self.w_tau * h[k, 6:])
            C = np.hstack([Jr, -G[k].T])
            b = np.concatenate([h[k, :6], np.zeros(G.shape[1])])
            f[k] = quadprog.solve_qp(H, a, C, b, 6)[0]
        return f, np.einsum("nmf,nf->nm", G, f) > -1e-7

    def active_sets(self, h, J, w_f, G):
        return self.solve(h, J, w_f, G)[1]

    def frames(self, s: np.ndarray, dt: float) -> FrameTerms:
        q = self._q(s)
        v = np.vstack([np.zeros((1, NV)), np.diff(q, axis=0) / dt])
        a = np.vstack([np.diff(v, axis=0) / dt, np.zeros((1, NV))])
        h = a @ self.M.T + self.gvec
        p = self._p(s)
        pv = np.concatenate([np.zeros((1, NC, 3)), np.diff(p, axis=0) / dt])
        d = np.linalg.norm(p[:, :, None] - self.holds[None, None], axis=-1).min(-1)
        alpha = availability(d, np.linalg.norm(pv, axis=-1))
        w_f = np.repeat(contact_weights(alpha), 3, axis=1)
        J = self._J(s)
        f, _ = self.solve(h, J, w_f, self.cones.rows(np.zeros((len(s), NC), int)))
        tau = h[:, 6:] - np.einsum("nfv,nf->nv", J[:, :, 6:], f)
        return FrameTerms(tau, f, alpha)


@pytest.fixture
def toy_physics():
    """Factory of toy paths: ``toy_physics(seed=0)``."""
    return ToyPhysics


def _exact_gradient(problem, x: np.ndarray, indices) -> None:
    """The fast cost's gradient at ``x`` against central finite differences (step 1e-6) along ``indices``."""
    _, g = problem.value_and_grad(x)
    e = 1e-6
    for i in indices:
        d = np.eye(x.size)[i] * e
        fd = (problem.value_and_grad(x + d)[0] - problem.value_and_grad(x - d)[0]) / (2 * e)
        assert np.isclose(g[i], fd, rtol=1e-3, atol=1e-6 * np.abs(g).max()), (i, g[i], fd)


@pytest.fixture
def assert_exact_gradient():
    """``assert_exact_gradient(problem, x, indices)``: the timing problem's gradient is exact."""
    return _exact_gradient
