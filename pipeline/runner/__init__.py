"""Planning and executing pipeline stages on a run folder, with cached artefacts.

Independent stages run side by side in forked child processes (``_execute``, ``_parallel``,
``_child``), and a stage may start before an input it reads last (``_late``), the artefacts made
and published by this process as in a run in turn; ``workers=1``
or ``CLIMBTIME_STAGE_WORKERS=1`` runs them in turn, and with no count given they go side by side
only while other processes leave the cores free (``_cores``).
"""

from pipeline.runner._execute import WORKERS_ENV, StageOutcome, execute, library_versions, stage_workers
from pipeline.runner._pipeline import plan_run, run_clip_into, run_stages, run_status, upstream_of
from pipeline.runner._plan import StagePlan, StageState, plan_stages, stage_state
from pipeline.runner._run_folder import (
    RunFolder,
    create_run_folder,
    open_run_folder,
    output_folder,
    run_folder_lock,
)

__all__ = [
    "WORKERS_ENV",
    "RunFolder",
    "StageOutcome",
    "StagePlan",
    "StageState",
    "create_run_folder",
    "execute",
    "library_versions",
    "open_run_folder",
    "output_folder",
    "plan_run",
    "plan_stages",
    "run_clip_into",
    "run_folder_lock",
    "run_stages",
    "run_status",
    "stage_state",
    "stage_workers",
    "upstream_of",
]
