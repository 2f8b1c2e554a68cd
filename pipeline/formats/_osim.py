"""OpenSim model (``.osim``, OpenSim 4.x XML) of the climber's body, for the exported motions.

The model is the pinocchio body model, joint for joint, so that OpenSim animates the exported
``.mot`` and can run its inverse kinematics on the exported ``.trc``:

- one ``Body`` per segment, with the mass, centre of mass and inertia (about the CoM, body axes)
  that the dynamics use, and its inertia-equivalent ellipsoid (uniform density) as geometry;
- one ``CustomJoint`` per pinocchio joint: the parent ``PhysicalOffsetFrame`` at the joint's
  placement in the parent body, the child's at the body origin (pinocchio's body frames sit on
  their joint). Its ``SpatialTransform`` turns body-fixed X, then Y, then Z by the coordinates
  ``<joint>_rx``, ``_ry``, ``_rz`` (the root and every ball joint: R = Rx Ry Rz, the ``.mot``'s
  intrinsic XYZ Euler angles) and, for the root, translates along the ground's X, Y, Z by
  ``root_tx/ty/tz``; a hinge turns about its pinocchio axis by one coordinate named as the joint;
- markers named as the ``.trc``'s: every joint centre (on the body its joint carries) and the
  contact points ``contact_<limb>``;
- default coordinate values: the body's default climbing pose (arms up, frog legs), where the
  model opens and where OpenSim's IK starts (from the neutral pose, arms hanging, IK on a climb
  stops in a local minimum with straight elbows).

Coordinate ranges are radians and metres (OpenSim's units in a model file; OpenSim converts a
``.mot`` declared ``inDegrees=yes`` on loading): the hinges' ``HINGE_RANGES`` (clamped), the root's
translation limits of the pinocchio model, and +-2 turns for the Euler angles of ball joints,
which have no limits of their own (their limit cones are not ranges of an angle).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin
from scipy.spatial.transform import Rotation

from pipeline.body import BodyModel, default_pose

__all__ = ["OPENSIM_VERSION", "coordinate_table", "joint_coordinates", "write_osim"]

#: ``OpenSimDocument Version`` written: the OpenSim 4.0 file format (read by every 4.x).
OPENSIM_VERSION = "40000"
_AXES = ("1 0 0", "0 1 0", "0 0 1")
_EULER_RANGE = (-4.0 * np.pi, 4.0 * np.pi)  # the .mot's angles are unwrapped over time
_COLOUR = "0.8 0.7 0.6"


def joint_coordinates(body: BodyModel) -> dict[str, tuple[str, ...]]:
    """OpenSim coordinate names per joint, exactly the ``.mot`` columns (time aside), in order.

    The root: ``root_tx, root_ty, root_tz, root_rx, root_ry, root_rz``; a ball joint:
    ``<joint>_rx, _ry, _rz``; a hinge: ``<joint>``.
    """
    out = {}
    for jid in range(1, body.model.njoints):
        name, kind = body.model.names[jid], _kind(body.model, jid)
        if kind == "free":
            out[name] = tuple(f"{name}_{a}" for a in ("tx", "ty", "tz", "rx", "ry", "rz"))
        elif kind == "ball":
            out[name] = tuple(f"{name}_{a}" for a in ("rx", "ry", "rz"))
        else:
            out[name] = (name,)
    return out


def coordinate_table(body: BodyModel, q: np.ndarray) -> tuple[tuple[str, ...], np.ndarray]:
    """The configurations ``q`` (N, nq) as the model's coordinates: names, values (N, C).

    Translations in metres, angles in degrees (the ``.mot``'s units); Euler angles unwrapped over
    the rows: OpenSim splines and interpolates coordinates, and a jump from 179 to -179 degrees
    (the same rotation) would read as a turn through 358 degrees.
    """
    q = np.atleast_2d(np.asarray(q, float))
    names, columns, values = joint_coordinates(body), [], []
    for jid in range(1, body.model.njoints):
        joint, iq, kind = body.model.names[jid], body.model.joints[jid].idx_q, _kind(body.model, jid)
        columns += names[joint]
        if kind == "free":
            values += [q[:, iq : iq + 3], _euler_xyz(q[:, iq + 3 : iq + 7])]
        elif kind == "ball":
            values.append(_euler_xyz(q[:, iq : iq + 4]))
        else:
            values.append(np.degrees(q[:, iq : iq + 1]))
    return tuple(columns), np.column_stack(values)


def _euler_xyz(quat: np.ndarray) -> np.ndarray:
    # pinocchio's quaternion coefficients are (x, y, z, w), as scipy's; "XYZ" = intrinsic Rx Ry Rz
    return np.unwrap(Rotation.from_quat(quat).as_euler("XYZ", degrees=True), period=360.0, axis=0)


def write_osim(path: Path, body: BodyModel, *, name: str = "climber") -> Path:
    """Write ``body`` as an OpenSim 4.x model file at ``path``, in its default climbing pose."""
    columns, values = coordinate_table(body, default_pose(body))
    defaults = dict(zip(columns, values[0], strict=True))
    model = ET.Element("Model", name=name)
    _text(model, "credits", "ClimbTime: segments scaled from de Leva (1996) to the climber")
    _text(model, "publications", "de Leva P. (1996) J Biomech 29(9):1223-1230")
    _text(model, "length_units", "meters")
    _text(model, "force_units", "N")
    _text(model, "gravity", _vec(body.model.gravity.linear))
    ET.SubElement(model, "Ground", name="ground")
    bodies = ET.SubElement(ET.SubElement(model, "BodySet", name="bodyset"), "objects")
    joints = ET.SubElement(ET.SubElement(model, "JointSet", name="jointset"), "objects")
    for jid in range(1, body.model.njoints):
        bodies.append(_body(body, jid))
        joints.append(_joint(body, jid, defaults))
    markers = ET.SubElement(ET.SubElement(model, "MarkerSet", name="markerset"), "objects")
    for marker, (segment, location) in _markers(body).items():
        markers.append(_marker(marker, segment, location))
    document = ET.Element("OpenSimDocument", Version=OPENSIM_VERSION)
    document.append(model)
    ET.indent(document, space="\t")
    Path(path).write_text(
        '<?xml version="1.0" encoding="UTF-8" ?>\n' + ET.tostring(document, encoding="unicode") + "\n"
    )
    return Path(path)


def _kind(model: pin.Model, jid: int) -> str:
    shortname = model.joints[jid].shortname()
    kinds = {"JointModelFreeFlyer": "free", "JointModelSpherical": "ball", "JointModelRevoluteUnaligned": "hinge"}
    if shortname not in kinds:
        raise ValueError(f"joint {model.names[jid]!r}: no OpenSim export for a {shortname}")
    return kinds[shortname]


def _segment(body: BodyModel, jid: int) -> str:
    return body.body_names[jid - 1] if jid > 0 else "ground"


def _frame_path(segment: str) -> str:
    return "/ground" if segment == "ground" else f"/bodyset/{segment}"


def _body(body: BodyModel, jid: int) -> ET.Element:
    inertia = body.model.inertias[jid]
    I = inertia.inertia  # noqa: E741 - about the CoM, body axes
    element = ET.Element("Body", name=_segment(body, jid))
    _text(element, "mass", _num(inertia.mass))
    _text(element, "mass_center", _vec(inertia.lever))
    _text(element, "inertia", _vec([I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2]]))
    # The geometry hangs on a frame at the CoM along the principal axes: the inertia ellipsoid.
    moments, axes = _principal_axes(I)
    frame = _offset_frame(f"{_segment(body, jid)}_inertia", "..", inertia.lever, axes)
    ellipsoid = ET.SubElement(ET.SubElement(frame, "attached_geometry"), "Ellipsoid", name="shape")
    _text(ellipsoid, "socket_frame", "..")
    _text(ellipsoid, "radii", _vec(_ellipsoid_radii(inertia.mass, moments)))
    _text(ET.SubElement(ellipsoid, "Appearance"), "color", _COLOUR)
    ET.SubElement(element, "components").append(frame)
    return element


def _principal_axes(inertia: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    if np.allclose(inertia, np.diag(np.diag(inertia)), atol=1e-12 * np.trace(inertia)):
        return np.diag(inertia).copy(), np.eye(3)  # the body axes already (de Leva's segments)
    moments, axes = np.linalg.eigh(inertia)
    if np.linalg.det(axes) < 0:
        axes[:, 2] *= -1.0
    return moments, axes


def _ellipsoid_radii(mass: float, moments: np.ndarray) -> np.ndarray:
    # A uniform solid ellipsoid has I_a = m (b^2 + c^2) / 5: invert for the semi-axes.
    total = moments.sum()
    return np.sqrt(np.maximum(2.5 / mass * (total - 2.0 * moments), 1e-6))


def _offset_frame(name: str, parent: str, translation, rotation: np.ndarray) -> ET.Element:
    frame = ET.Element("PhysicalOffsetFrame", name=name)
    _text(frame, "socket_parent", parent)
    _text(frame, "translation", _vec(translation))
    # OpenSim's orientation: body-fixed X-Y-Z angles, rad.
    _text(frame, "orientation", _vec(Rotation.from_matrix(rotation).as_euler("XYZ")))
    return frame


def _joint(body: BodyModel, jid: int, defaults: dict[str, float]) -> ET.Element:
    model, name = body.model, body.model.names[jid]
    parent, child = _segment(body, model.parents[jid]), _segment(body, jid)
    placement = model.jointPlacements[jid]
    joint = ET.Element("CustomJoint", name=name)
    _text(joint, "socket_parent_frame", f"{parent}_offset")
    _text(joint, "socket_child_frame", f"{child}_offset")
    coordinates = ET.SubElement(joint, "coordinates")
    for coordinate, value_range, clamped, rotational in _coordinates(body, jid):
        default = np.radians(defaults[coordinate]) if rotational else defaults[coordinate]
        coordinates.append(_coordinate(coordinate, default, value_range, clamped))
    frames = ET.SubElement(joint, "frames")
    frames.append(_offset_frame(f"{parent}_offset", _frame_path(parent), placement.translation, placement.rotation))
    frames.append(_offset_frame(f"{child}_offset", _frame_path(child), np.zeros(3), np.eye(3)))
    joint.append(_spatial_transform(body, jid))
    return joint


def _coordinates(body: BodyModel, jid: int) -> list[tuple[str, tuple[float, float], bool, bool]]:
    """(name, range, clamped, rotational) of each coordinate of joint ``jid``."""
    model, kind = body.model, _kind(body.model, jid)
    names, iq = joint_coordinates(body)[model.names[jid]], model.joints[jid].idx_q
    if kind == "hinge":
        return [(names[0], (model.lowerPositionLimit[iq], model.upperPositionLimit[iq]), True, True)]
    out = [(n, _EULER_RANGE, False, True) for n in names[-3:]]
    if kind == "free":
        limits = zip(model.lowerPositionLimit[iq : iq + 3], model.upperPositionLimit[iq : iq + 3], strict=True)
        out = [(n, (lo, hi), False, False) for n, (lo, hi) in zip(names[:3], limits, strict=True)] + out
    return out


def _coordinate(name: str, default: float, value_range: tuple[float, float], clamped: bool) -> ET.Element:
    element = ET.Element("Coordinate", name=name)
    _text(element, "default_value", _num(default))
    _text(element, "default_speed_value", "0")
    _text(element, "range", _vec(value_range))
    _text(element, "clamped", "true" if clamped else "false")
    _text(element, "locked", "false")
    return element


def _spatial_transform(body: BodyModel, jid: int) -> ET.Element:
    """Rotations 1-3 about X, Y, Z (body-fixed, in that order), translations along the parent's axes."""
    model, kind = body.model, _kind(body.model, jid)
    names = joint_coordinates(body)[model.names[jid]]
    if kind == "hinge":
        axis = np.asarray(model.joints[jid].extract().axis, float)
        rotations = [(names[0], _vec(axis)), *(("", a) for a in _independent_axes(axis))]
    else:
        rotations = list(zip(names[-3:], _AXES, strict=True))
    translations = list(zip(names[:3], _AXES, strict=True)) if kind == "free" else [("", a) for a in _AXES]
    transform = ET.Element("SpatialTransform")
    for k, (coordinate, axis) in enumerate(rotations):
        transform.append(_transform_axis(f"rotation{k + 1}", coordinate, axis))
    for k, (coordinate, axis) in enumerate(translations):
        transform.append(_transform_axis(f"translation{k + 1}", coordinate, axis))
    return transform


def _independent_axes(axis: np.ndarray) -> tuple[str, str]:
    # A hinge's two unused rotation axes: any two that complete it to a basis (OpenSim checks).
    others = [a for a in np.eye(3) if abs(a @ axis) < 0.9]
    return _vec(others[0]), _vec(others[1])


def _transform_axis(name: str, coordinate: str, axis: str) -> ET.Element:
    element = ET.Element("TransformAxis", name=name)
    _text(element, "coordinates", coordinate)
    _text(element, "axis", axis)
    if coordinate:
        _text(ET.SubElement(element, "LinearFunction", name="function"), "coefficients", "1 0")
    else:
        _text(ET.SubElement(element, "Constant", name="function"), "value", "0")
    return element


def _markers(body: BodyModel) -> dict[str, tuple[str, np.ndarray]]:
    """The ``.trc``'s markers: joint centres (the carried body's origin), then contact points."""
    markers = {body.model.names[j]: (_segment(body, j), np.zeros(3)) for j in range(1, body.model.njoints)}
    for fid in body.contact_frame_ids:
        frame = body.model.frames[fid]  # placed in its joint's frame, which is its body's frame
        markers[frame.name] = (_segment(body, frame.parentJoint), frame.placement.translation)
    return markers


def _marker(name: str, segment: str, location: np.ndarray) -> ET.Element:
    element = ET.Element("Marker", name=name)
    _text(element, "socket_parent_frame", _frame_path(segment))
    _text(element, "location", _vec(location))
    _text(element, "fixed", "true")
    return element


def _text(parent: ET.Element, tag: str, text: str) -> ET.Element:
    element = ET.SubElement(parent, tag)
    element.text = text
    return element


def _num(value: float) -> str:
    return repr(float(value) + 0.0)  # + 0.0: no "-0.0"


def _vec(values) -> str:
    return " ".join(_num(v) for v in np.asarray(values, float).ravel())
