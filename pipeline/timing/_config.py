"""Config of the ``timing`` stage (thesis ch. 4; defaults from §4.4.2)."""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from pipeline.config._base import StrictModel

__all__ = ["TimingConfig"]


class TimingConfig(StrictModel):
    """Settings of the timing optimisation (``timing:`` section of a run or a route file).

    The variables are ``N_x`` positive intervals between regularly spaced sub-keyposes
    (eq. 4.3-4.4); the cost is evaluated on ``N_id`` regular time frames (eq. 4.5-4.8).
    """

    solver: Literal["gauss_newton", "lbfgs", "reference"] = Field(
        "gauss_newton",
        description="'gauss_newton': exact forward-mode derivatives + bounded Levenberg-Marquardt on the "
        "Gauss-Newton model (default); 'lbfgs': exact adjoint gradient + L-BFGS-B; 'reference': Algorithm 1 "
        "of the thesis (exponentially adaptive gradient descent on finite differences).",
    )
    subkeys_per_interval: int = Field(
        4, ge=1, le=32, description="N_x / (N_keys - 1): optimisation intervals per keypose interval."
    )
    id_frames_per_x: float = Field(4.0, gt=0.5, le=16.0, description="N_id / N_x (thesis: N_id ~ 4 N_x).")
    x0_s: tuple[float, ...] = Field(
        (0.03, 0.1, 0.15), min_length=1, description="Constant initial intervals tried, s; the best optimum wins."
    )
    x_min_s: float = Field(1e-3, gt=0.0, description="Lower bound of every interval x_i, s (fig. 4.33).")
    x_max_s: float = Field(5.0, gt=0.0, description="Upper bound of every interval x_i, s.")
    fd_step: float = Field(1e-5, gt=0.0, description="Reference solver: finite-difference spacing Delta_g, s.")
    stop_step: float = Field(1e-5, gt=0.0, description="Reference solver: stop criterion / step unit Delta_k, s.")
    max_evals: int = Field(100_000, ge=10, description="Reference solver: cost evaluation budget.")
    max_iter: int = Field(500, ge=1, description="gauss_newton / lbfgs: iteration limit.")
    gtol: float = Field(1e-7, gt=0.0, description="lbfgs: projected-gradient tolerance (relative).")
    rtol: float = Field(
        1e-4,
        ge=0.0,
        description="gauss_newton / lbfgs: stop when the cost improved by less than this fraction "
        "over the last 3 accepted steps (gauss_newton) or 10 iterations (lbfgs; 0: scipy's own tolerances).",
    )
    multilevel: bool = Field(
        True, description="gauss_newton / lbfgs: first solve with one interval per move, then refine (coarse to fine)."
    )
    alias_guard: float = Field(
        0.5,
        ge=0.0,
        lt=1.0,
        description="gauss_newton, coarse level: every move stays >= this fraction of the coarse frame step "
        "T / (N_id / k - 1), i.e. >= 2 frames of the fine level. A move shorter than the frame step can fall "
        "between two frames, where the cost does not see it; the coarse level found that hole on the gym clip "
        "(0.03 s moves, a fine-level cost of 1e23).",
    )
    drift_weight: float = Field(
        1e-3,
        ge=0.0,
        description="Regularisation against x drift when N_id <= N_x (§4.4.2): weight of "
        "sum((x_i - x_{i+1})^2) / (T^2 / N_x) added to the squared cost, relative to the cost at x0.",
    )
    segment_intervals: int = Field(
        7, ge=1, description="Segmented optimisation: keypose intervals per window (§4.4.3)."
    )
    segmented: bool = Field(False, description="Optimise by overlapping windows instead of all at once.")
    fps: float = Field(25.0, gt=0.0, description="Frame rate of the resampled output trajectory, Hz.")
