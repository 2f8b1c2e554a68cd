"""Inverse dynamics with contact-force disambiguation (thesis ch. 3, §4.3.4): the shared physics core.

Per frame: h = M a + C(q, v) (pinocchio RNEA), tau(f) = h_tau - J_tau^T f, and the QP
min tau' W_tau tau + f' W_lambda f s.t. J_r^T f = h_r, F f <= 0, solved batched over frames.
"""

from pipeline.dynamics._cones import cone_facets, foot_normal
from pipeline.dynamics._config import DynamicsConfig
from pipeline.dynamics._derivatives import finite_differences
from pipeline.dynamics._inverse import ContactSpec, IDResult, assemble_qp, climbing_contacts, inverse_dynamics, solve_id
from pipeline.dynamics._io import DynamicsOutput, read_intervals, read_trajectory
from pipeline.dynamics._qp import INFEASIBLE, OK, UNSUPPORTED, QPBatch, solve_fast, solve_reference
from pipeline.dynamics._stage import load_dynamics, run_files, run_stage
from pipeline.dynamics._terms import DynamicsTerms, dynamics_terms
from pipeline.dynamics._trajectory import (
    configured_contacts,
    regular_dt,
    solve_configured,
    torque_bounds,
    trajectory_inverse_dynamics,
)
from pipeline.dynamics._weights import (
    TORQUE_SCHEMES,
    analysis_availability,
    anatomical_weights,
    availability_to_weight,
    sigmoid,
    synthesis_availability,
    torque_weights,
)

__all__ = [
    "INFEASIBLE",
    "OK",
    "TORQUE_SCHEMES",
    "UNSUPPORTED",
    "ContactSpec",
    "DynamicsConfig",
    "DynamicsOutput",
    "DynamicsTerms",
    "IDResult",
    "QPBatch",
    "analysis_availability",
    "anatomical_weights",
    "assemble_qp",
    "availability_to_weight",
    "climbing_contacts",
    "cone_facets",
    "configured_contacts",
    "dynamics_terms",
    "finite_differences",
    "foot_normal",
    "inverse_dynamics",
    "load_dynamics",
    "read_intervals",
    "read_trajectory",
    "regular_dt",
    "run_files",
    "run_stage",
    "sigmoid",
    "solve_configured",
    "solve_fast",
    "solve_id",
    "solve_reference",
    "synthesis_availability",
    "torque_bounds",
    "torque_weights",
    "trajectory_inverse_dynamics",
]
