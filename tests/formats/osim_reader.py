"""An OpenSim 4.x model reader for the tests, written from OpenSim's file rules (no opensim package).

``read_osim`` parses a ``.osim`` and raises ``OsimError`` listing every rule it breaks:

- the document is ``<OpenSimDocument Version=...>`` of the 4.x format (>= 40000) with one Model;
- every Body has a name (unique), a positive ``mass``, a ``mass_center`` (3 numbers) and an
  ``inertia`` (Ixx Iyy Izz Ixy Ixz Iyz, about the CoM) that a rigid body can have (Simbody checks:
  principal moments >= 0 and each at most the sum of the other two);
- every Joint's ``socket_parent_frame`` / ``socket_child_frame`` names one of its own ``frames``
  or an absolute path, and every frame hangs on ``/ground`` or an existing ``/bodyset/<body>``;
  each body is the child of exactly one joint and the joints form a tree rooted at the ground;
- coordinate names are unique in the model; a CustomJoint's SpatialTransform has the six
  TransformAxis ``rotation1..3, translation1..3``, non-zero axes, independent rotation axes, and
  uses exactly its joint's coordinates; every coordinate range is (low <= high);
- every Marker names an existing frame (ground or a body) and has a 3-number location.

``forward_kinematics`` composes, per joint, parent body -> parent offset frame -> the
SpatialTransform's rotations (body-fixed, ``rotation1`` then 2 then 3) and translations (along the
parent frame's axes) -> child offset frame -> child body, as OpenSim's CustomJoint does.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from pipeline.formats import Storage

JOINT_TYPES = (
    "CustomJoint",
    "FreeJoint",
    "BallJoint",
    "PinJoint",
    "SliderJoint",
    "WeldJoint",
    "UniversalJoint",
    "GimbalJoint",
    "PlanarJoint",
    "EllipsoidJoint",
    "ScapulothoracicJoint",
)
AXIS_NAMES = ("rotation1", "rotation2", "rotation3", "translation1", "translation2", "translation3")


class OsimError(ValueError):
    """The file breaks OpenSim's rules; the message lists every broken rule."""


@dataclass(frozen=True)
class Pose:
    """A rigid transform: ``R`` (3, 3) and ``p`` (3,); ``a * b`` composes, ``a.apply(x)`` maps."""

    R: np.ndarray
    p: np.ndarray

    def __mul__(self, other: Pose) -> Pose:
        return Pose(self.R @ other.R, self.R @ other.p + self.p)

    def inverse(self) -> Pose:
        return Pose(self.R.T, -self.R.T @ self.p)

    def apply(self, x: np.ndarray) -> np.ndarray:
        return self.R @ x + self.p


IDENTITY = Pose(np.eye(3), np.zeros(3))


@dataclass(frozen=True)
class Axis:
    """One TransformAxis: ``function`` is ("linear", slope, intercept), ("constant", value) or (tag,)."""

    name: str
    axis: np.ndarray
    coordinates: tuple[str, ...]
    function: tuple


@dataclass(frozen=True)
class Coordinate:
    name: str
    joint: str
    range: tuple[float, float]
    clamped: bool
    rotational: bool
    default: float  # the model's units


@dataclass(frozen=True)
class Joint:
    name: str
    type: str
    parent: str  # body name or "ground"
    child: str
    parent_offset: Pose  # joint frame F in the parent body
    child_offset: Pose  # joint frame M in the child body
    coordinates: tuple[str, ...]
    axes: tuple[Axis, ...]


@dataclass(frozen=True)
class Body:
    name: str
    mass: float
    mass_center: np.ndarray
    inertia: np.ndarray  # (6,) Ixx Iyy Izz Ixy Ixz Iyz


@dataclass(frozen=True)
class Marker:
    name: str
    body: str  # body name or "ground"
    location: np.ndarray


@dataclass
class OsimModel:
    name: str
    version: int
    bodies: dict[str, Body] = field(default_factory=dict)
    joints: list[Joint] = field(default_factory=list)  # parents before children
    coordinates: dict[str, Coordinate] = field(default_factory=dict)
    markers: dict[str, Marker] = field(default_factory=dict)


def read_osim(path: Path) -> OsimModel:
    """Parse and check an OpenSim 4.x model file; broken rules raise ``OsimError``."""
    problems: list[str] = []
    root = ET.parse(path).getroot()
    version = int(root.get("Version", "0")) if root.get("Version", "").isdigit() else 0
    if root.tag != "OpenSimDocument" or version < 40000:
        problems.append(f"root element is <{root.tag} Version={root.get('Version')!r}>, not an OpenSim 4.x document")
    models = root.findall("Model")
    if len(models) != 1:
        raise OsimError(f"{path}: {len(models)} <Model> elements, expected one")
    xml = models[0]
    model = OsimModel(xml.get("name", ""), version)
    ground = xml.find("Ground")
    ground_name = ground.get("name", "ground") if ground is not None else "ground"
    for element in _objects(xml, "BodySet"):
        body = _body(element, problems)
        if body.name in model.bodies:
            problems.append(f"body {body.name!r} defined twice")
        model.bodies[body.name] = body
    joints = [_joint(e, model, ground_name, problems) for e in _objects(xml, "JointSet")]
    model.joints = _tree_order(joints, set(model.bodies), ground_name, problems)
    for joint_element, joint in zip(_objects(xml, "JointSet"), joints, strict=True):
        for c in joint_element.iter("Coordinate"):
            coordinate = _coordinate(c, joint, problems)
            if coordinate.name in model.coordinates:
                problems.append(f"coordinate {coordinate.name!r} is not unique (joints {joint.name!r} and "
                                f"{model.coordinates[coordinate.name].joint!r})")  # fmt: skip
            model.coordinates[coordinate.name] = coordinate
    for element in _objects(xml, "MarkerSet"):
        marker = Marker(
            element.get("name", ""),
            _frame_owner(_text(element, "socket_parent_frame"), {}, model, ground_name, problems),
            _numbers(element, "location", 3, problems),
        )
        if marker.name in model.markers:
            problems.append(f"marker {marker.name!r} defined twice")
        model.markers[marker.name] = marker
    if problems:
        raise OsimError(f"{path}: " + "; ".join(problems))
    return model


def _objects(model: ET.Element, set_tag: str) -> list[ET.Element]:
    objects = model.find(f"{set_tag}/objects")
    return list(objects) if objects is not None else []


def _text(element: ET.Element, tag: str) -> str:
    child = element.find(tag)
    return (child.text or "").strip() if child is not None else ""


def _numbers(element: ET.Element, tag: str, count: int, problems: list[str]) -> np.ndarray:
    try:
        values = np.array(_text(element, tag).split(), float)
    except ValueError:
        values = np.array([])
    if values.shape != (count,):
        problems.append(f"{element.tag} {element.get('name')!r}: <{tag}> must hold {count} numbers")
        return np.full(count, np.nan)
    return values


def _body(element: ET.Element, problems: list[str]) -> Body:
    name = element.get("name", "")
    if not name:
        problems.append("a Body without a name")
    mass = _numbers(element, "mass", 1, problems)[0]
    inertia = _numbers(element, "inertia", 6, problems)
    if not mass > 0:
        problems.append(f"body {name!r}: mass {mass} must be positive")
    if np.isfinite(inertia).all():
        ixx, iyy, izz, ixy, ixz, iyz = inertia
        moments = np.linalg.eigvalsh(np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]]))
        tol = 1e-9 * max(moments.sum(), 1e-12)
        if moments.min() < -tol or 2.0 * moments.max() > moments.sum() + tol:
            problems.append(f"body {name!r}: inertia {inertia} is not a rigid body's (moments {moments})")
    return Body(name, float(mass), _numbers(element, "mass_center", 3, problems), inertia)


def _offset(element: ET.Element, problems: list[str]) -> Pose:
    translation = _numbers(element, "translation", 3, problems)
    orientation = _numbers(element, "orientation", 3, problems)
    return Pose(Rotation.from_euler("XYZ", orientation).as_matrix(), translation)  # body-fixed X-Y-Z


def _frame_owner(path: str, frames: dict[str, ET.Element], model: OsimModel, ground: str, problems) -> str:
    """The body (or ground) a socket path ends on: ``/ground``, ``/bodyset/<body>`` or a joint frame."""
    if path in frames:
        return _frame_owner(_text(frames[path], "socket_parent"), {}, model, ground, problems)
    if path in (f"/{ground}", f"../{ground}"):
        return "ground"
    for prefix in ("/bodyset/", "../bodyset/"):
        if path.startswith(prefix) and path.removeprefix(prefix) in model.bodies:
            return path.removeprefix(prefix)
    problems.append(f"frame path {path!r} names neither the ground, a body, nor a frame of its joint")
    return ""


def _joint(element: ET.Element, model: OsimModel, ground: str, problems: list[str]) -> Joint:
    name = element.get("name", "")
    if element.tag not in JOINT_TYPES:
        problems.append(f"joint {name!r}: unknown joint type <{element.tag}>")
    frames = {f.get("name", ""): f for f in element.findall("frames/PhysicalOffsetFrame")}
    sockets = {}
    for end in ("parent", "child"):
        path = _text(element, f"socket_{end}_frame")
        owner = _frame_owner(path, frames, model, ground, problems)
        offset = _offset(frames[path], problems) if path in frames else IDENTITY
        sockets[end] = (owner, offset)
    if sockets["child"][0] == "ground":
        problems.append(f"joint {name!r}: the ground cannot be a child")
    coordinates = tuple(c.get("name", "") for c in element.iter("Coordinate"))
    axes = _spatial_transform(element, name, coordinates, problems) if element.tag == "CustomJoint" else ()
    return Joint(name, element.tag, *sockets["parent"][:1], sockets["child"][0], sockets["parent"][1],
                 sockets["child"][1], coordinates, axes)  # fmt: skip


def _spatial_transform(element, name: str, coordinates: tuple[str, ...], problems: list[str]) -> tuple[Axis, ...]:
    axes = []
    for axis in element.findall("SpatialTransform/TransformAxis"):
        vector = _numbers(axis, "axis", 3, problems)
        if not np.linalg.norm(vector) > 0:
            problems.append(f"joint {name!r}: {axis.get('name')} has a zero axis")
        used = tuple(_text(axis, "coordinates").split())
        axes.append(Axis(axis.get("name", ""), vector / (np.linalg.norm(vector) or 1.0), used, _function(axis)))
        if used and axes[-1].function[0] == "none":
            problems.append(f"joint {name!r}: {axis.get('name')} has no function of its coordinate")
    if tuple(a.name for a in axes) != AXIS_NAMES:
        problems.append(f"joint {name!r}: SpatialTransform axes {[a.name for a in axes]}, expected {AXIS_NAMES}")
        return tuple(axes)
    if abs(np.linalg.det(np.array([a.axis for a in axes[:3]]))) < 1e-6:
        problems.append(f"joint {name!r}: its rotation axes are not independent")
    used = [c for a in axes for c in a.coordinates]
    if set(used) != set(coordinates):
        problems.append(f"joint {name!r}: its SpatialTransform uses {used}, its coordinates are {list(coordinates)}")
    return tuple(axes)


def _function(axis: ET.Element) -> tuple:
    linear, constant = axis.find("LinearFunction"), axis.find("Constant")
    if linear is not None:
        slope, intercept = (float(v) for v in _text(linear, "coefficients").split())
        return ("linear", slope, intercept)
    if constant is not None:
        return ("constant", float(_text(constant, "value")))
    others = [child.tag for child in axis if child.tag not in ("coordinates", "axis")]
    return (others[0] if others else "none",)


def _coordinate(element: ET.Element, joint: Joint, problems: list[str]) -> Coordinate:
    name = element.get("name", "")
    low, high = _numbers(element, "range", 2, problems)
    if not low <= high:
        problems.append(f"coordinate {name!r}: range ({low}, {high}) is empty")
    rotational = any(name in a.coordinates and a.name.startswith("rotation") for a in joint.axes)
    default = float(_text(element, "default_value") or 0.0)
    clamped = _text(element, "clamped") == "true"
    return Coordinate(name, joint.name, (float(low), float(high)), clamped, rotational, default)


def _tree_order(joints: list[Joint], bodies: set[str], ground: str, problems: list[str]) -> list[Joint]:
    """The joints parents first; every body the child of exactly one joint, all reaching the ground."""
    children = [j.child for j in joints]
    for body in sorted(bodies):
        if children.count(body) != 1:
            problems.append(f"body {body!r} is the child of {children.count(body)} joints, not one")
    ordered, placed = [], {"ground"}
    pending = list(joints)
    while pending:
        ready = [j for j in pending if j.parent in placed]
        if not ready:
            problems.append(f"joints {[j.name for j in pending]} do not connect to the ground (a loop or a gap)")
            break
        for joint in ready:
            ordered.append(joint)
            placed.add(joint.child)
            pending.remove(joint)
    return ordered


def check_motion(model: OsimModel, storage: Storage) -> list[str]:
    """Problems of a ``.mot`` for this model: columns that are no coordinate, values out of range."""
    problems = []
    for k, column in enumerate(storage.columns):
        if column not in model.coordinates:
            problems.append(f"column {column!r} is not a coordinate of the model")
            continue
        coordinate = model.coordinates[column]
        values = model_units(coordinate, storage.data[:, k], storage.in_degrees)
        low, high = coordinate.range
        if values.min() < low or values.max() > high:
            problems.append(f"{column}: values {values.min():.4f}..{values.max():.4f} outside its range "
                            f"{low:.4f}..{high:.4f} ({np.sum((values < low) | (values > high))} rows)")  # fmt: skip
    return problems


def model_units(coordinate: Coordinate, values: np.ndarray, in_degrees: bool) -> np.ndarray:
    """A ``.mot`` column in the model's units (radians for rotational coordinates, as OpenSim reads it)."""
    return np.radians(values) if in_degrees and coordinate.rotational else np.asarray(values, float)


def forward_kinematics(model: OsimModel, values: dict[str, float]) -> dict[str, Pose]:
    """Every body's pose in the ground for coordinate ``values`` (model units; missing = 0)."""
    poses = {"ground": IDENTITY}
    for joint in model.joints:
        poses[joint.child] = (
            poses[joint.parent] * joint.parent_offset * _mobilizer(joint, values) * joint.child_offset.inverse()
        )
    return poses


def _mobilizer(joint: Joint, values: dict[str, float]) -> Pose:
    if joint.type == "WeldJoint":
        return IDENTITY
    if joint.type != "CustomJoint":
        raise NotImplementedError(f"joint {joint.name!r}: this reader's kinematics handle CustomJoint and WeldJoint")
    R, p = np.eye(3), np.zeros(3)
    for axis in joint.axes:
        amount = _evaluate(axis, values)
        if axis.name.startswith("rotation"):
            R = R @ Rotation.from_rotvec(amount * axis.axis).as_matrix()  # body-fixed: about the turned axis
        else:
            p = p + amount * axis.axis  # along the parent (F) frame's axis
    return Pose(R, p)


def _evaluate(axis: Axis, values: dict[str, float]) -> float:
    if axis.function[0] == "constant":
        return axis.function[1]
    if axis.function[0] == "linear":
        return axis.function[1] * values.get(axis.coordinates[0], 0.0) + axis.function[2]
    raise NotImplementedError(f"{axis.name}: function {axis.function[0]} (this reader evaluates linear and constant)")


def marker_positions(model: OsimModel, poses: dict[str, Pose]) -> dict[str, np.ndarray]:
    """Every marker in the ground."""
    return {name: poses[m.body].apply(m.location) for name, m in model.markers.items()}
