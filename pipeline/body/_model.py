"""The body model: an immutable pinocchio model of the climber plus named indices."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np
import pinocchio as pin

from pipeline.body._config import ClimberConfig
from pipeline.body._skeleton import SegmentSpec, contact_point_specs, segment_specs
from pipeline.errors import InputError

__all__ = ["HINGE_RANGES", "LIMBS", "BodyModel", "build_body_model", "with_contact_points"]

#: Limb order of every (…, 4, …) array (DESIGN.md).
LIMBS: tuple[str, ...] = ("RF", "LF", "RH", "LH")
#: Hinge ranges (flexion positive), rad: elbows and knees 0 (straight) to 150 degrees.
HINGE_RANGES: Mapping[str, tuple[float, float]] = MappingProxyType(
    {"r_elbow": (0.0, 2.62), "l_elbow": (0.0, 2.62), "r_knee": (0.0, 2.62), "l_knee": (0.0, 2.62)}
)
_HINGE_AXIS = {"elbow": np.array([1.0, 0.0, 0.0]), "knee": np.array([-1.0, 0.0, 0.0])}


@dataclass(frozen=True)
class BodyModel:
    """The climber's articulated body (18 bodies, free-floating root + 17 joints, nv = 49).

    Attributes
    ----------
    model : pinocchio.Model
        Never modified after construction; make working memory with :func:`body_data`.
    climber : ClimberConfig
        What it was scaled to.
    joint_names : tuple[str, ...]
        Pinocchio joint names in joint order, ``"root"`` first (index 1 in pinocchio).
    body_names : tuple[str, ...]
        Body carried by each joint, same order.
    contact_names : tuple[str, ...]
        Contact point names, ``LIMBS`` for the climbing model.
    contact_frame_ids : tuple[int, ...]
        Pinocchio frame id of each contact point (OP_FRAME named ``contact_<name>``).
    idx_q, idx_v : Mapping[str, slice]
        Slices of q (nq) and v (nv) per joint name.
    """

    model: pin.Model
    climber: ClimberConfig
    joint_names: tuple[str, ...]
    body_names: tuple[str, ...]
    contact_names: tuple[str, ...]
    contact_frame_ids: tuple[int, ...]
    idx_q: Mapping[str, slice] = field(repr=False)
    idx_v: Mapping[str, slice] = field(repr=False)

    @property
    def nq(self) -> int:
        """Configuration size (63: 7 root + 13 quaternions + 4 hinges)."""
        return self.model.nq

    @property
    def nv(self) -> int:
        """Tangent size d = 49 (6 root + 13 x 3 + 4)."""
        return self.model.nv

    @property
    def mass(self) -> float:
        """Total mass, kg."""
        return float(sum(inertia.mass for inertia in self.model.inertias))

    def frame_id(self, name: str) -> int:
        """Pinocchio frame id of a body or contact frame; unknown names are an InputError."""
        if not self.model.existFrame(name):
            names = [f.name for f in self.model.frames]
            raise InputError(f"body model has no frame {name!r}; known frames: {names}")
        return self.model.getFrameId(name)


def _joint_model(spec: SegmentSpec) -> pin.JointModel:
    if spec.joint_type == "free":
        return pin.JointModelFreeFlyer()
    if spec.joint_type == "ball":
        return pin.JointModelSpherical()
    return pin.JointModelRevoluteUnaligned(_HINGE_AXIS[spec.joint.split("_")[1]])


def _add_segment(model: pin.Model, spec: SegmentSpec, joint_of: dict[str, int]) -> None:
    parent = joint_of[spec.parent] if spec.parent else 0
    placement = pin.SE3(np.eye(3), spec.placement)
    jid = model.addJoint(parent, _joint_model(spec), placement, spec.joint)
    inertia = pin.Inertia(spec.mass, spec.com, np.diag(spec.inertia))
    model.appendBodyToJoint(jid, inertia, pin.SE3.Identity())
    parent_frame = model.getFrameId(spec.parent) if spec.parent else 0
    joint_frame = model.addJointFrame(jid, parent_frame)
    model.addBodyFrame(spec.name, jid, pin.SE3.Identity(), joint_frame)
    joint_of[spec.name] = jid


def _set_limits(model: pin.Model) -> None:
    lower, upper = model.lowerPositionLimit.copy(), model.upperPositionLimit.copy()
    lower[:3], upper[:3] = -100.0, 100.0
    for name, (lo, hi) in HINGE_RANGES.items():
        iq = model.joints[model.getJointId(name)].idx_q
        lower[iq], upper[iq] = lo, hi
    model.lowerPositionLimit, model.upperPositionLimit = lower, upper


def _add_contacts(model: pin.Model, points: Mapping[str, tuple[str, np.ndarray]]) -> tuple[int, ...]:
    ids = []
    for name, (body, point) in points.items():
        body_frame = model.frames[model.getFrameId(body)]
        frame = pin.Frame(
            f"contact_{name}",
            body_frame.parentJoint,
            model.getFrameId(body),
            pin.SE3(np.eye(3), np.asarray(point, float)),
            pin.FrameType.OP_FRAME,
        )
        ids.append(model.addFrame(frame, False))
    return tuple(ids)


def build_body_model(climber: ClimberConfig) -> BodyModel:
    """Build the climber's body model from de Leva (1996), scaled to mass and height.

    Parameters
    ----------
    climber : ClimberConfig
        Mass (kg), height (m), sex (selects the table), optional measured segment lengths.

    Returns
    -------
    BodyModel
        18 bodies, nq = 63, nv = 49, gravity (0, -9.81, 0), one contact frame per limb
        (``contact_RF``, ``contact_LF``, ``contact_RH``, ``contact_LH``).

    Examples
    --------
    >>> body = build_body_model(ClimberConfig(mass_kg=70.0, height_m=1.8))
    >>> body.nv, round(body.mass, 6)
    (49, 70.0)
    """
    model, joint_of = pin.Model(), {}
    model.name = "climber"
    specs = segment_specs(climber)
    for spec in specs:
        _add_segment(model, spec, joint_of)
    model.gravity = pin.Motion(np.array([0.0, -9.81, 0.0]), np.zeros(3))
    _set_limits(model)
    contact_ids = _add_contacts(model, contact_point_specs(climber))
    return _wrap(model, climber, specs, tuple(contact_point_specs(climber)), contact_ids)


def _wrap(model, climber, specs, contact_names, contact_ids) -> BodyModel:
    idx_q, idx_v = {}, {}
    for spec in specs:
        joint = model.joints[model.getJointId(spec.joint)]
        idx_q[spec.joint] = slice(joint.idx_q, joint.idx_q + joint.nq)
        idx_v[spec.joint] = slice(joint.idx_v, joint.idx_v + joint.nv)
    return BodyModel(
        model,
        climber,
        tuple(s.joint for s in specs),
        tuple(s.name for s in specs),
        contact_names,
        contact_ids,
        MappingProxyType(idx_q),
        MappingProxyType(idx_v),
    )


def with_contact_points(body: BodyModel, points: Mapping[str, tuple[str, np.ndarray]]) -> BodyModel:
    """A copy of ``body`` whose contact points are ``points`` (name -> (body name, local xyz, m)).

    Used e.g. for walking validation with several points per foot. The input model is untouched.
    """
    model = body.model.copy()
    for name, (seg, _) in points.items():
        if seg not in body.body_names:
            raise InputError(f"contact point {name!r}: unknown body {seg!r}; use one of {body.body_names}")
    ids = _add_contacts(model, points)
    return BodyModel(model, body.climber, body.joint_names, body.body_names, tuple(points), ids, body.idx_q, body.idx_v)
