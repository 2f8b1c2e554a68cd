"""Validation of the inverse dynamics against measured forces (thesis §3.4.1).

OpenSim Gait2354 walking (two force plates) and the LAAS Parkour dataset (feet and hands). The
physics is the shared core, :mod:`pipeline.dynamics`; this package holds the data-specific parts:
subject calibration on a static trial, marker / joint-centre IK set-up, filtering, floor and box
contacts, and the scores. ``scripts/validate_dynamics.py`` prints them as one JSON object.
"""

from pipeline.dynamics.validation._osim import OsimMarkers, our_body, read_osim
from pipeline.dynamics.validation._parkour import contact_states_from_motion, parkour_folder, parkour_sequence, to_y_up
from pipeline.dynamics.validation._signal import (
    boundary_differences,
    intervals_from_states,
    lowpass,
    lowpass_configurations,
)
from pipeline.dynamics.validation._solve import (
    ValidationSolve,
    com_wrench,
    force_error_stats,
    point_contacts,
    solve_with_fallback,
)
from pipeline.dynamics.validation._static import StaticCalibration, calibrate_static, joint_centres, kabsch
from pipeline.dynamics.validation._walk import floor_contact_states, opensim_walk, read_plates

__all__ = [
    "OsimMarkers",
    "StaticCalibration",
    "ValidationSolve",
    "boundary_differences",
    "calibrate_static",
    "com_wrench",
    "contact_states_from_motion",
    "floor_contact_states",
    "force_error_stats",
    "intervals_from_states",
    "joint_centres",
    "kabsch",
    "lowpass",
    "lowpass_configurations",
    "opensim_walk",
    "our_body",
    "parkour_folder",
    "parkour_sequence",
    "point_contacts",
    "read_osim",
    "read_plates",
    "solve_with_fallback",
    "to_y_up",
]
