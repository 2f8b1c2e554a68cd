"""The ``bodyfit`` stage: the climber's 3D body fitted to every video frame (the observed motion).

See ``pipeline/bodyfit/README.md`` for the method, the files and the measured accuracy.
"""

import lazy_loader

# Names load with their submodule on first use: importing the package (or its config, for
# pipeline.config) does not load the stage's heavy libraries.
__getattr__, __dir__, __all__ = lazy_loader.attach(
    __name__,
    submod_attrs={
        "_config": ["BodyFitConfig"],
        "_fit": ["BodyFit", "fit_body"],
        "_stage": ["BODYFIT_NPZ", "BodyFitArtefact", "TRAJECTORY_NPZ", "load_bodyfit", "run_stage"],
        "_terms": ["FitModel", "FrameEvidence", "make_fit_model"],
    },
)
