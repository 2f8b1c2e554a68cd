"""Timing: the least-effort timing t(s) of a fixed climbing path q(s) (thesis ch. 4)."""

from pipeline.timing._config import TimingConfig
from pipeline.timing._cost import CostBreakdown, availability, contact_weights, cost_terms, sigmoid, total_cost
from pipeline.timing._optimize import TimingResult, optimize_timing, solve_window
from pipeline.timing._output import resample_at_fps, s_of_t
from pipeline.timing._physics import PathPhysics, path_tables
from pipeline.timing._problem import FramePhysics, FrameTerms, TimingProblem
from pipeline.timing._sampling import TimeSampling, resample, resample_jacobian, sample_counts, subkey_grid
from pipeline.timing._solvers import SolveResult, adaptive_gradient_descent, lbfgs
from pipeline.timing._stage import load_timing, run_stage, write_timing

__all__ = [
    "CostBreakdown",
    "FramePhysics",
    "FrameTerms",
    "PathPhysics",
    "SolveResult",
    "TimeSampling",
    "TimingConfig",
    "TimingProblem",
    "TimingResult",
    "adaptive_gradient_descent",
    "availability",
    "contact_weights",
    "cost_terms",
    "lbfgs",
    "load_timing",
    "optimize_timing",
    "path_tables",
    "resample",
    "resample_at_fps",
    "resample_jacobian",
    "run_stage",
    "s_of_t",
    "sample_counts",
    "sigmoid",
    "solve_window",
    "subkey_grid",
    "total_cost",
    "write_timing",
]
