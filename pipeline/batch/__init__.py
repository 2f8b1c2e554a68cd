"""Many clips, many machines: ``climbtime batch`` (every clip in its own run folder) and
``climbtime sweep`` (a route's timing optimisation over a grid of settings), as tasks on Dask
distributed, a LocalCluster or an existing scheduler. Stage-independent: it drives the runner
(``run_clip_into``) and ``climbtime optimize``'s ``optimize_route``."""

import lazy_loader

__getattr__, __dir__, __all__ = lazy_loader.attach(
    __name__,
    submod_attrs={
        "_batch": ["WORKER_PRELOAD", "BatchResult", "run_batch"],
        "_clips": ["LIST_COLUMNS", "ClipJob", "clip_jobs", "read_clip_list"],
        "_cluster": ["QUIET_MONITORING", "TaskOutcome", "machine_cores", "open_client", "run_tasks", "thread_budgets"],
        "_compare": ["run_data"],
        "_errors": ["UsageError"],
        "_grid": ["ALIASES", "GridError", "GridPoint", "grid_points", "parse_grid", "sweep_keys"],
        "_plot": ["plot_sweep"],
        "_summary": ["SUMMARY_COLUMNS", "write_summary"],
        "_sweep": ["SweepResult", "run_sweep", "run_sweep_point"],
        "_task": ["ClipResult", "run_clip_job", "thread_budget", "worker_address"],
    },
)
