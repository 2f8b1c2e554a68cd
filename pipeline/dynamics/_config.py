"""Config of the ``dynamics`` stage (thesis ch. 3 and §4.3.4; defaults from the thesis)."""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from pipeline.config._base import StrictModel

__all__ = ["DynamicsConfig"]


class DynamicsConfig(StrictModel):
    """Inverse dynamics with contact-force disambiguation (``dynamics:`` section)."""

    torque_weighting: Literal["uniform", "limb", "linear", "quadratic"] = Field(
        "limb",
        description="W_tau (§3.3.4): uniform; limb-specific (arms 3000, knees 300, others 100); "
        "anatomical 1/limit ('linear') or 1/limit^2 ('quadratic') with two-pass direction selection.",
    )
    torque_limits: Literal["mcgill", "robert"] = Field(
        "mcgill", description="Column of table 3.1 used by the anatomical weightings and torque bounds."
    )
    normalise_torque_weights: bool = Field(True, description="Scale W_tau to Euclidean norm 10^3 (§3.3.4).")
    ankle_weights: bool = Field(True, description="False: ankle torques cost nothing (§3.4.3).")
    torque_bounds: bool = Field(
        False, description="Bound |tau| by the table 3.1 limits (hard inequalities; uses the reference solver)."
    )
    transition_s: float = Field(0.25, gt=0.0, le=2.0, description="Contact weight ramp of eq. 3.8, s.")
    foot_mu: float = Field(0.8, gt=0.0, le=3.0, description="Foot friction coefficient (§4.4.3).")
    foot_tilt_deg: float = Field(
        30.0, ge=0.0, le=90.0, description="Foot contact normal: vertical tilted towards the wall normal, deg."
    )
    cone_facets: int = Field(8, ge=3, le=8, description="Facets of each polyhedral friction cone.")
    solver: Literal["fast", "quadprog", "proxsuite"] = Field(
        "fast", description="'fast': batched exact solver; 'quadprog'/'proxsuite': per-frame reference."
    )
    unsupported_tol_bw: float = Field(
        0.05,
        gt=0.0,
        description="A frame needing more than this force (x body weight) at limbs out of "
        "contact is reported 'unsupported'.",
    )
