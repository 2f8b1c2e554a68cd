"""Every pipeline stage, declared once: name, inputs, config sections, code version, kernel.

Bump a stage's ``version`` whenever its output for the same inputs and config changes; that
invalidates its cached artefacts and those of every stage after it.
"""

from __future__ import annotations

import importlib

from pipeline.cache import StageSpec
from pipeline.contacts._model_file import model_digest  # the model file, not the contact code


def _kernel(stage: str, late: tuple[str, ...] = ()):
    """The ``run_stage`` of the package ``pipeline.<stage>``, imported when the stage first runs:
    planning a run (and a fully cached one) loads no stage's libraries. ``late``: inputs the kernel
    reads only after its other work, so a run side by side may start it before they are computed
    (``pipeline.runner._late``)."""
    package = f"pipeline.{stage}"

    def run(*sections, inputs, out) -> None:
        importlib.import_module(package).run_stage(*sections, inputs=inputs, out=out)

    run.__qualname__ = f"{package}.run_stage"
    # the runner imports it before it forks stages side by side: the children share one import
    run.import_kernel = lambda: importlib.import_module(package).run_stage  # type: ignore[attr-defined]
    run.late_inputs = late  # type: ignore[attr-defined]
    return run


__all__ = ["STAGES", "stage_named"]

STAGES: tuple[StageSpec, ...] = (
    StageSpec("video", inputs=("source:clip",), sections=("video",), version="2", run=_kernel("video")),
    StageSpec("pose2d", inputs=("video",), sections=("pose2d",), version="3", run=_kernel("pose2d")),
    # the wall reads the pose (a fronto-parallel wall's scale only) after scanning the video: it runs beside pose2d
    StageSpec(
        "wall", inputs=("video", "pose2d"), sections=("wall", "climber"), version="8", run=_kernel("wall", ("pose2d",))
    ),
    # the shipped contact model is part of the stage's code: refitting it recomputes contacts
    StageSpec(
        "contacts",
        inputs=("video", "wall", "pose2d"),
        sections=("contacts", "climber"),
        version=f"20.{model_digest()}",
        run=_kernel("contacts"),
    ),
    StageSpec(
        "keyposes", inputs=("contacts", "wall"), sections=("keyposes", "climber"), version="7", run=_kernel("keyposes")
    ),
    StageSpec(
        "trajectory", inputs=("keyposes",), sections=("trajectory", "climber"), version="6", run=_kernel("trajectory")
    ),
    StageSpec(
        "bodyfit",
        inputs=("pose2d", "wall", "contacts", "keyposes"),
        sections=("bodyfit", "dynamics"),
        version="6",
        run=_kernel("bodyfit"),
        # only the physics re-fit (off by default) reads the dynamics' contact model
        key_sections=lambda sections: ("bodyfit", "dynamics") if sections["bodyfit"].physics else ("bodyfit",),
    ),
    # the observed motion is the body fitted to the video (bodyfit), not the keypose path retimed
    StageSpec(
        "dynamics",
        inputs=("bodyfit", "contacts", "wall"),
        sections=("dynamics", "climber"),
        version="5",
        run=_kernel("dynamics"),
    ),
    StageSpec(
        "timing", inputs=("trajectory",), sections=("timing", "dynamics", "climber"), version="6", run=_kernel("timing")
    ),
    StageSpec(
        "report",
        inputs=("video", "wall", "pose2d", "contacts", "keyposes", "trajectory", "bodyfit", "dynamics", "timing"),
        sections=("report", "dynamics", "climber"),
        version="12",
        run=_kernel("report", late=("timing",)),  # the timing-free half of the report runs beside the timing
    ),
)


def stage_named(name: str, stages: tuple[StageSpec, ...] = STAGES) -> StageSpec:
    """The stage called ``name``; an unknown name is a ConfigError listing the valid ones."""
    from pipeline.errors import ConfigError

    for spec in stages:
        if spec.name == name:
            return spec
    raise ConfigError(f"unknown stage {name!r}; valid stages: {', '.join(s.name for s in stages)}")
