"""Timing: the least-effort timing t(s) of a fixed climbing path q(s) (thesis ch. 4)."""

import lazy_loader

# Names load with their submodule on first use: importing the package (or its config, for
# pipeline.config) does not load the stage's heavy libraries.
__getattr__, __dir__, __all__ = lazy_loader.attach(
    __name__,
    submod_attrs={
        "_config": ["TimingConfig"],
        "_cost": ["CostBreakdown", "availability", "contact_weights", "cost_terms", "sigmoid", "total_cost"],
        "_optimize": ["TimingResult", "optimize_timing", "solve_window"],
        "_output": ["resample_at_fps", "s_of_t"],
        "_physics": ["PathPhysics", "path_tables"],
        "_problem": ["FramePhysics", "FrameTerms", "TimingProblem"],
        "_sampling": ["TimeSampling", "resample", "resample_jacobian", "sample_counts", "subkey_grid"],
        "_solvers": ["SolveResult", "adaptive_gradient_descent", "lbfgs"],
        "_stage": ["load_timing", "run_stage", "write_timing"],
    },
)
