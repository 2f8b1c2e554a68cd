"""The code a batch's clips run, imported when a worker process starts instead of in its first clip.

Importing every stage's kernel (numpy, scipy, OpenCV, PyAV, onnxruntime, pinocchio, plotly, ...)
takes 0.65-0.75 CPU s. The local cluster of ``climbtime batch`` imports this module once, in the
fork server its workers are forked from (``pipeline.batch._forkserver``), so no worker imports it
again; on workers started by hand, ``dask worker ADDRESS --preload pipeline.batch.worker_preload``
imports it while the worker starts.
"""

from pipeline.batch._task import run_clip_job
from pipeline.config import load_pipeline_config
from pipeline.runner import run_clip_into
from pipeline.stages import STAGES

__all__ = ["load_pipeline_config", "run_clip_into", "run_clip_job"]

for _spec in STAGES:
    try:
        _spec.run.import_kernel()
    except Exception:  # a fork server that raised would start no worker: the clip that needs it says why
        pass
