"""The ``report`` stage: the coach's optimal-vs-observed report (HTML, JSON, CSV, plots, video, exports)."""

import lazy_loader

# Names load with their submodule on first use: importing the package (or its config, for
# pipeline.config) does not load the stage's heavy libraries.
__getattr__, __dir__, __all__ = lazy_loader.attach(
    __name__,
    submod_attrs={
        "_build": ["Motion", "ReportData", "build_report"],
        "_cautions": ["Caution"],
        "_config": ["ReportConfig"],
        "_exports": ["coordinates_storage", "marker_trajectories", "write_motion_exports"],
        "_header": ["ReportHeader", "report_header"],
        "_moves": ["MoveRow", "ObservedSets", "hold_label", "move_table", "totals"],
        "_overlay": ["ClipLayers", "ReplayLayer", "write_overlay"],
        "_stage": ["observed_sets", "run_stage"],
    },
)
