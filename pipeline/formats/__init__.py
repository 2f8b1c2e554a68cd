"""File formats others read: OpenSim storage (.mot/.sto), models (.osim), marker files (.trc), BVH."""

from pipeline.formats._bvh import BVH_SCALE, write_bvh
from pipeline.formats._mot import Storage, read_mot, write_mot
from pipeline.formats._osim import OPENSIM_VERSION, coordinate_table, joint_coordinates, write_osim
from pipeline.formats._trc import MarkerTrajectories, read_trc, write_trc

__all__ = [
    "BVH_SCALE",
    "OPENSIM_VERSION",
    "MarkerTrajectories",
    "Storage",
    "coordinate_table",
    "joint_coordinates",
    "read_mot",
    "read_trc",
    "write_bvh",
    "write_mot",
    "write_osim",
    "write_trc",
]
