"""The timing problem's physics on one path, delegated to :mod:`pipeline.dynamics` (synthesis mode).

Faithful frames (reference cost): q = q(s_id), finite-difference v, a (``finite_differences``),
``dynamics_terms``, synthesis availability alpha = sigma(d) sigma(v) (eq. 4.15-4.17), the climbing
contact model and the batched QP ``solve_id``. Fast cost: tables of m, c, g, J, p on a fine s grid
and the QP's active sets from ``solve_fast``.
"""

from __future__ import annotations

import itertools
from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from pipeline.body import BodyModel, body_data, contact_points
from pipeline.dynamics import (
    DynamicsConfig,
    DynamicsTerms,
    HoldContactModel,
    assemble_qp,
    dynamics_terms,
    finite_differences,
    hold_contact_model,
    nearest_holds,
    solve_fast,
    solve_id,
    solve_reference,
    synthesis_availability,
    torque_weights,
)
from pipeline.errors import ConfigError
from pipeline.timing._cones import FrameCones
from pipeline.timing._problem import FrameTerms
from pipeline.timing._tables import PathTables

if TYPE_CHECKING:  # the route/trajectory packages import this one's config: no import cycle at run time
    from pipeline.trajectory import Path

__all__ = ["PathPhysics", "path_tables"]

_FEW_FRAMES = 16  # below this, per-frame quadprog beats the batched interior point
_INFEASIBLE_FORCE = 1e6  # N: stands in for the forces of a frame whose QP has no solution


class PathPhysics:
    """:class:`~pipeline.timing._problem.FramePhysics` of one path on the body model.

    Parameters
    ----------
    body : BodyModel
    path : Path
        q(s).
    holds : ndarray, shape (n_h, 3)
        Hold points, W, m.
    config : DynamicsConfig
        Torque weighting (uniform or limb), friction model, QP solver of the faithful cost.
    table_density : int
        Table samples per path sample.
    contact_model : HoldContactModel, optional
        Each limb's cone on each hold (a route's hold normals, smears, hooks:
        ``pipeline.route.route_contact_model``); default the thesis' standing cone on every hold of
        the wall with outward ``wall_normal``.
    """

    n_root = 6

    def __init__(
        self, body: BodyModel, path: Path, holds: np.ndarray, config: DynamicsConfig, *, table_density: int = 1,
        wall_normal: np.ndarray = (0.0, 0.0, 1.0), contact_model: HoldContactModel | None = None,
    ) -> None:  # fmt: skip
        if config.torque_weighting not in ("uniform", "limb"):
            raise ConfigError(
                f"timing: dynamics.torque_weighting {config.torque_weighting!r} is per-frame (two-pass); "
                "the timing cost needs a constant W_tau: use 'uniform' or 'limb'"
            )
        self.body, self.path, self.config = body, path, config
        self.data = body_data(body)
        self.holds = np.atleast_2d(np.asarray(holds, float))
        self.contact_model = contact_model or hold_contact_model(
            len(self.holds), foot_mu=config.foot_mu, foot_tilt_deg=config.foot_tilt_deg, n_facets=config.cone_facets,
            wall_normal=wall_normal,
        )  # fmt: skip
        self.cones = FrameCones(self.contact_model)
        self.w_tau = torque_weights(
            body,
            config.torque_weighting,
            source=config.torque_limits,
            ankles=config.ankle_weights,
            normalise=config.normalise_torque_weights,
        )
        s = np.linspace(0.0, 1.0, (path.s.size - 1) * table_density + 1)  # M table: n_f nv^2 doubles
        self.tables = path_tables(body, self.data, path, s)

    def frames(self, s: np.ndarray, dt: float) -> FrameTerms:
        """Thesis per-frame inverse dynamics at ``s`` (N,) with step ``dt`` (s)."""
        q = self.path(s)
        v, a = finite_differences(self.body, q, dt)
        terms = dynamics_terms(self.body, self.data, q, v, a)
        points = contact_points(self.body, self.data, q)
        alpha = synthesis_availability(points, self.holds, dt)
        contacts = self.contact_model.spec(alpha, nearest_holds(points, self.holds))
        res = solve_id(terms, contacts, self.w_tau, solver=self.config.solver)
        f = res.f.reshape(len(s), -1)
        bad = ~np.isfinite(f).all(1)
        f[bad] = _INFEASIBLE_FORCE
        tau = np.where(bad[:, None], _INFEASIBLE_FORCE, res.tau)
        return FrameTerms(tau, f, alpha)

    def active_sets(self, h: np.ndarray, J: np.ndarray, w_f: np.ndarray, G: np.ndarray) -> np.ndarray:
        """Active facets (N, 16) of the frame QPs at (h, J, W_k) with the cone rows ``G``, solved by
        ``solve_fast`` (batched), or by quadprog frame by frame for a few frames (the repairs of a
        timing step: 2-10 frames, where the batched interior point costs as much as for a hundred)."""
        n = h.shape[0]
        terms = DynamicsTerms(h, J.reshape(n, 4, 3, -1))
        contacts = self.contact_model.spec(np.ones((n, 4)), np.zeros((n, 4), int), w_f[:, ::3])
        qp = replace(assemble_qp(terms, contacts, self.w_tau), G=np.asarray(G, float))  # the frames' own cones
        f = solve_reference(qp, "quadprog")[0] if n <= _FEW_FRAMES else solve_fast(qp)[0]
        f = np.nan_to_num(f)
        scale = 1e-6 * (1.0 + np.abs(f).max(1, keepdims=True))
        return np.einsum("kpm,km->kp", G, f) > -scale


def path_tables(body: BodyModel, data, path: Path, s: np.ndarray) -> PathTables:
    """M, c_cor, g, J, p and the development phi of ``path`` on the grid ``s``."""
    q = path(s)
    d1, _ = path.derivatives(body, s)
    zero = np.zeros_like(d1)
    g_terms = dynamics_terms(body, data, q, zero, zero)
    g = g_terms.h
    c_cor = dynamics_terms(body, data, q, d1, zero).h - g
    M = np.stack([_mass_matrix(body, data, qk) for qk in q])
    steps = np.stack([pin.difference(body.model, a, b) for a, b in itertools.pairwise(q)])
    phi = np.concatenate([np.zeros((1, body.nv)), np.cumsum(steps, axis=0)])
    return PathTables(s, M, c_cor, g, g_terms.Jc, contact_points(body, data, q), phi)


def _mass_matrix(body: BodyModel, data, q: np.ndarray) -> np.ndarray:
    M = pin.crba(body.model, data, q)
    return np.triu(M) + np.triu(M, 1).T
