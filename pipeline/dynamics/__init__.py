"""Inverse dynamics with contact-force disambiguation (thesis ch. 3, §4.3.4): the shared physics core.

Per frame: h = M a + C(q, v) (pinocchio RNEA), tau(f) = h_tau - J_tau^T f, and the QP
min tau' W_tau tau + f' W_lambda f s.t. J_r^T f = h_r, F f <= 0, solved batched over frames.
"""

import lazy_loader

# Names load with their submodule on first use: importing the package (or its config, for
# pipeline.config) does not load the stage's heavy libraries.
__getattr__, __dir__, __all__ = lazy_loader.attach(
    __name__,
    submod_attrs={
        "_cones": ["cone_facets", "foot_normal", "hook_normal"],
        "_config": ["DynamicsConfig"],
        "_derivatives": ["finite_differences"],
        "_holds": ["HoldContactModel", "hold_contact_model"],
        "_inverse": ["ContactSpec", "IDResult", "assemble_qp", "climbing_contacts", "inverse_dynamics", "solve_id"],
        "_io": ["DynamicsOutput", "hook_contacts", "hook_frames", "read_intervals", "read_trajectory"],
        "_qp": ["INFEASIBLE", "OK", "QPBatch", "UNSUPPORTED", "solve_fast", "solve_reference"],
        "_stage": ["load_dynamics", "run_files", "run_stage"],
        "_terms": ["DynamicsTerms", "dynamics_terms"],
        "_trajectory": [
            "configured_contacts",
            "regular_dt",
            "solve_configured",
            "torque_bounds",
            "trajectory_inverse_dynamics",
        ],
        "_weights": [
            "TORQUE_SCHEMES",
            "analysis_availability",
            "anatomical_weights",
            "availability_to_weight",
            "nearest_holds",
            "sigmoid",
            "synthesis_availability",
            "torque_weights",
        ],
    },
)
