"""The ``report`` stage: the coach's optimal-vs-observed report (HTML, JSON, CSV, plots, video, exports)."""

from pipeline.report._build import Motion, ReportData, build_report
from pipeline.report._config import ReportConfig
from pipeline.report._exports import coordinates_storage, marker_trajectories, write_motion_exports
from pipeline.report._moves import MoveRow, ObservedSets, move_table, totals
from pipeline.report._overlay import ClipLayers, ReplayLayer, write_overlay
from pipeline.report._stage import observed_sets, run_stage

__all__ = [
    "ClipLayers",
    "Motion",
    "MoveRow",
    "ObservedSets",
    "ReplayLayer",
    "ReportConfig",
    "ReportData",
    "build_report",
    "coordinates_storage",
    "marker_trajectories",
    "move_table",
    "observed_sets",
    "run_stage",
    "totals",
    "write_motion_exports",
    "write_overlay",
]
