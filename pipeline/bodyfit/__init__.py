"""The ``bodyfit`` stage: the climber's 3D body fitted to every video frame (the observed motion).

See ``pipeline/bodyfit/README.md`` for the method, the files and the measured accuracy.
"""

from pipeline.bodyfit._config import BodyFitConfig
from pipeline.bodyfit._fit import BodyFit, fit_body
from pipeline.bodyfit._stage import BODYFIT_NPZ, TRAJECTORY_NPZ, BodyFitArtefact, load_bodyfit, run_stage
from pipeline.bodyfit._terms import FitModel, FrameEvidence, make_fit_model

__all__ = [
    "BODYFIT_NPZ",
    "TRAJECTORY_NPZ",
    "BodyFit",
    "BodyFitArtefact",
    "BodyFitConfig",
    "FitModel",
    "FrameEvidence",
    "fit_body",
    "load_bodyfit",
    "make_fit_model",
    "run_stage",
]
