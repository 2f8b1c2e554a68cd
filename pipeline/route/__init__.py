"""Routes: holds in the wall frame and the ordered contact sets to climb them (``route.yaml``)."""

from pipeline.route._contacts import route_contact_model
from pipeline.route._faces import concave_faces, height_in_front, hold_faces, lowest_plane, wall_faces
from pipeline.route._frame import MAX_WALL_TILT_DEG, route_in_wall_frame, route_turned_onto, wall_rotation
from pipeline.route._io import load_route, route_from_tables
from pipeline.route._schema import HOLD_TYPES, LIMBS, ContactSet, Face, Hold, Route

__all__ = [
    "HOLD_TYPES",
    "LIMBS",
    "MAX_WALL_TILT_DEG",
    "ContactSet",
    "Face",
    "Hold",
    "Route",
    "concave_faces",
    "height_in_front",
    "hold_faces",
    "load_route",
    "lowest_plane",
    "route_contact_model",
    "route_from_tables",
    "route_in_wall_frame",
    "route_turned_onto",
    "wall_faces",
    "wall_rotation",
]
