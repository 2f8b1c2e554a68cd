"""Joint limits: hinge ranges and the shoulder/hip limit cones of thesis fig. 4.38.

A limit cone forbids the directions of the limb's long axis (shoulder -> elbow, hip -> knee) that
lie within ``half_angle`` of a cone axis fixed in the parent body: "the angle between this axis
and the upper arm axis must be higher than the cone angle". The cone is not centred on the neutral
pose, so the range of motion is not symmetric about the coronal plane (an arm can cross in front of
the torso but not behind it).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np
import pinocchio as pin

from pipeline.body._kinematics import check_q
from pipeline.body._model import HINGE_RANGES, BodyModel

__all__ = ["LIMIT_CONES", "LimitCone", "LimitReport", "check_limits", "cone_margins"]


@dataclass(frozen=True)
class LimitCone:
    """A forbidden cone of limb directions.

    Attributes
    ----------
    axis : ndarray, shape (3,)
        Unit cone axis in the parent body frame (x right, y up, z back in the neutral pose).
    half_angle : float
        Cone half-angle, rad.
    """

    axis: np.ndarray
    half_angle: float


def _cone(x: float, y: float, z: float, degrees: float) -> LimitCone:
    axis = np.array([x, y, z])
    return LimitCone(axis / np.linalg.norm(axis), np.deg2rad(degrees))


#: Limit cones per ball joint; the left side mirrors the right (x -> -x).
LIMIT_CONES: Mapping[str, LimitCone] = MappingProxyType(
    {
        "r_shoulder": _cone(-0.5, 0.0, 0.866, 45.0),  # behind and across the back
        "l_shoulder": _cone(0.5, 0.0, 0.866, 45.0),
        "r_hip": _cone(-0.3, 0.5, 0.81, 60.0),  # behind, up and across
        "l_hip": _cone(0.3, 0.5, 0.81, 60.0),
    }
)
_LIMB_AXIS = np.array([0.0, -1.0, 0.0])  # upper arm / thigh direction in its own frame


@dataclass(frozen=True)
class LimitReport:
    """Joint-limit check of one configuration.

    Attributes
    ----------
    hinge_violation : dict[str, float]
        Per hinge, rad outside its range (0 inside).
    cone_margin : dict[str, float]
        Per cone joint, angle(limb, cone axis) - half_angle, rad (negative = inside the cone).
    ok : bool
        No hinge outside its range and every cone margin >= 0.
    """

    hinge_violation: dict[str, float]
    cone_margin: dict[str, float]

    @property
    def ok(self) -> bool:
        return max(self.hinge_violation.values()) <= 0.0 and min(self.cone_margin.values()) >= 0.0


def cone_margins(body: BodyModel, q: np.ndarray) -> np.ndarray:
    """Cone margins (rad) per ``LIMIT_CONES`` joint; negative = limb inside its forbidden cone.

    Parameters
    ----------
    q : ndarray, shape (nq,) or (N, nq)

    Returns
    -------
    ndarray, shape (4,) or (N, 4)
        Order r_shoulder, l_shoulder, r_hip, l_hip.
    """
    q = check_q(body, q)
    if q.ndim == 2:
        return np.stack([cone_margins(body, qk) for qk in q])
    out = []
    for joint, cone in LIMIT_CONES.items():
        quat = pin.Quaternion(q[body.idx_q[joint]])
        limb = quat.toRotationMatrix() @ _LIMB_AXIS
        angle = np.arccos(np.clip(limb @ cone.axis / np.linalg.norm(limb), -1.0, 1.0))
        out.append(angle - cone.half_angle)
    return np.array(out)


def check_limits(body: BodyModel, q: np.ndarray) -> LimitReport:
    """Check hinge ranges (``HINGE_RANGES``) and limit cones (``LIMIT_CONES``) of ``q`` (nq,)."""
    q = check_q(body, q)
    hinge = {}
    for joint, (lo, hi) in HINGE_RANGES.items():
        angle = float(q[body.idx_q[joint]][0])
        hinge[joint] = max(lo - angle, angle - hi, 0.0)
    margins = cone_margins(body, q)
    return LimitReport(hinge, dict(zip(LIMIT_CONES, margins.tolist(), strict=True)))
