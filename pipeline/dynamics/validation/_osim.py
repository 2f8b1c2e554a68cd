"""What the validation needs from an OpenSim model file (``.osim`` XML): marker bodies, hip centres.

Only ``xml.etree`` is used: marker -> OpenSim body and location, and the translation of the hip
joints' parent offset frames in the pelvis (the hip joint centres of the scaled model).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from xml.etree import ElementTree

import numpy as np

from pipeline.errors import InputError

__all__ = ["OsimMarkers", "our_body", "read_osim"]

#: OpenSim Gait2354 body -> our body (its talus/calcaneus/toes are one rigid foot here).
_BODY_MAP = {
    "pelvis": "lower_trunk",
    "femur_r": "r_thigh",
    "tibia_r": "r_shank",
    "talus_r": "r_foot",
    "calcn_r": "r_foot",
    "toes_r": "r_foot",
    "femur_l": "l_thigh",
    "tibia_l": "l_shank",
    "talus_l": "l_foot",
    "calcn_l": "l_foot",
    "toes_l": "l_foot",
    "torso": "upper_trunk",
}
#: Markers the .osim puts on its lumped torso or does not list (arms, temples), by name part.
_BY_NAME = {"Head": "head", "Temple": "head", "Bicep": "upper_arm", "Elbow": "upper_arm", "Wrist": "forearm"}


@dataclass(frozen=True)
class OsimMarkers:
    """Markers of an OpenSim model.

    Attributes
    ----------
    body : dict[str, str]
        Marker name -> OpenSim body name.
    location : dict[str, ndarray]
        Marker name -> location (3,) in its OpenSim body frame, m.
    hip_centres : dict[str, ndarray]
        "r" / "l" -> hip joint centre (3,) in the OpenSim pelvis frame, m.
    """

    body: dict[str, str]
    location: dict[str, np.ndarray]
    hip_centres: dict[str, np.ndarray]


def _floats(text: str | None, where: str) -> np.ndarray:
    try:
        return np.array([float(v) for v in (text or "").split()])
    except ValueError:
        raise InputError(f"{where}: expected three numbers, got {text!r}") from None


def read_osim(path: Path) -> OsimMarkers:
    """Markers and hip joint centres of an OpenSim 4 model file."""
    try:
        root = ElementTree.parse(path).getroot()
    except (OSError, ElementTree.ParseError) as exc:
        raise InputError(f"{path}: cannot read the OpenSim model ({exc})") from None
    body, location = {}, {}
    for marker in root.iter("Marker"):
        name = marker.get("name", "")
        parent = (marker.findtext("socket_parent_frame") or marker.findtext("body") or "").rsplit("/", 1)[-1]
        body[name] = parent
        location[name] = _floats(marker.findtext("location"), f"{path}: marker {name} location")
    hips = {}
    for joint in root.iter("CustomJoint"):
        side = {"hip_r": "r", "hip_l": "l"}.get(joint.get("name", ""))
        frame = joint.find("frames/PhysicalOffsetFrame")
        if side and frame is not None:
            hips[side] = _floats(frame.findtext("translation"), f"{path}: joint hip_{side} translation")
    if not body or set(hips) != {"r", "l"}:
        raise InputError(f"{path}: expected a MarkerSet and CustomJoints hip_r/hip_l (an OpenSim 4 gait model)")
    return OsimMarkers(body, location, hips)


def our_body(marker: str, osim: OsimMarkers | None = None) -> str:
    """Our body carrying ``marker``: by the .osim assignment, else by the marker's name (arms, head)."""
    side = "r_" if marker.startswith("R.") else "l_" if marker.startswith("L.") else ""
    for part, seg in _BY_NAME.items():
        if part in marker:
            return seg if seg == "head" else side + seg
    if osim is not None and marker in osim.body and osim.body[marker] in _BODY_MAP:
        return _BODY_MAP[osim.body[marker]]
    raise InputError(f"marker {marker!r}: no body assignment (not in the .osim MarkerSet, no known name part)")
