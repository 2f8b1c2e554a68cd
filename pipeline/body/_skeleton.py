"""Geometry and inertia of the 18 segments, scaled from de Leva (1996) to one climber.

Every body frame has its origin at the joint that carries the body and, in the neutral pose
(q = neutral: upright, arms hanging, palms forward, facing -z), axes parallel to the wall frame:
x = climber's right, y = up, z = backwards (towards the camera). Segment lengths are de Leva's mean
lengths times ``height / reference stature``, unless given in ``ClimberConfig.segment_lengths``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipeline.body._config import ClimberConfig
from pipeline.body._deleva import DELEVA_1996, STATURE_MM

__all__ = ["SegmentSpec", "contact_point_specs", "segment_lengths", "segment_specs"]

#: Mass of one clavicle+scapula body, fraction of body mass (taken off de Leva's upper trunk).
CLAVICLE_MASS_FRACTION = 0.005
#: Landmark offsets, fractions of stature (not in de Leva's table; anthropometric averages).
ANKLE_HEIGHT = 0.039  # lateral malleolus above the sole
HIP_HALF_WIDTH = 0.05  # hip joint centre lateral of MIDH
SHOULDER_HALF_WIDTH = 0.105  # shoulder joint centre lateral of the mid-sagittal plane
SHOULDER_DROP = 0.03  # shoulder/sternoclavicular joints below cervicale
SC_HALF_WIDTH = 0.015
SC_FORWARD = 0.03
HEEL_BEHIND_ANKLE = 0.2  # fraction of foot length


@dataclass(frozen=True)
class SegmentSpec:
    """One rigid body and the joint that carries it.

    Attributes
    ----------
    name, joint, parent : str
        Body name, its joint's name, parent body name ("" for the root).
    joint_type : str
        "free", "ball" or "hinge" (flexion about the body's +x, or -x for knees).
    placement : ndarray, shape (3,)
        Joint origin in the parent body frame, m (neutral orientation).
    mass : float
        kg.
    com : ndarray, shape (3,)
        Centre of mass in the body frame, m.
    inertia : ndarray, shape (3,)
        Principal moments about the CoM along the body's x, y, z axes, kg m^2.
    """

    name: str
    joint: str
    parent: str
    joint_type: str
    placement: np.ndarray
    mass: float
    com: np.ndarray
    inertia: np.ndarray


def segment_lengths(climber: ClimberConfig) -> dict[str, float]:
    """Lengths (m) of de Leva's segments for this climber (scaled, or given in the config)."""
    table = DELEVA_1996[climber.sex]
    scale = climber.height_m * 1000.0 / STATURE_MM[climber.sex]
    lengths = {name: row.length_mm * scale / 1000.0 for name, row in table.items()}
    if climber.segment_lengths is not None:
        lengths.update(climber.segment_lengths.given())
    return lengths


def _mass(climber: ClimberConfig, key: str) -> float:
    """Segment mass, kg; the table's percentages are renormalised to sum to exactly 100 %."""
    table = DELEVA_1996[climber.sex]
    total = sum(r.mass_pct * (1 if k == "head" or k.endswith("trunk") else 2) for k, r in table.items())
    return table[key].mass_pct / total * climber.mass_kg


def _inertia(mass: float, length: float, radii_pct: tuple[float, float, float]) -> np.ndarray:
    return mass * (np.asarray(radii_pct) / 100.0 * length) ** 2


def _vertical(name, joint, parent, jtype, placement, climber, L, *, down: bool) -> SegmentSpec:
    """A segment along the body's y axis; de Leva's first endpoint is proximal when ``down``."""
    row = DELEVA_1996[climber.sex][name.removeprefix("r_").removeprefix("l_")]
    key = name.removeprefix("r_").removeprefix("l_")
    mass = _mass(climber, key)
    frac = row.com_pct / 100.0
    com = np.array([0.0, -frac * L[key], 0.0]) if down else np.array([0.0, (1 - frac) * L[key], 0.0])
    # sagittal axis = z (antero-posterior), transverse = x (medio-lateral), longitudinal = y
    inertia = _inertia(mass, L[key], (row.r_trans_pct, row.r_long_pct, row.r_sag_pct))
    return SegmentSpec(name, joint, parent, jtype, np.asarray(placement, float), mass, com, inertia)


def _trunk(climber: ClimberConfig, L: dict[str, float]) -> list[SegmentSpec]:
    specs = [
        _vertical("lower_trunk", "root", "", "free", [0, 0, 0], climber, L, down=False),
        _vertical("mid_trunk", "lumbar", "lower_trunk", "ball", [0, L["lower_trunk"], 0], climber, L, down=False),
        _vertical("upper_trunk", "thoracic", "mid_trunk", "ball", [0, L["mid_trunk"], 0], climber, L, down=False),
    ]
    upper = specs[2]
    clav_mass = CLAVICLE_MASS_FRACTION * climber.mass_kg
    specs[2] = SegmentSpec(
        upper.name,
        upper.joint,
        upper.parent,
        upper.joint_type,
        upper.placement,
        upper.mass - 2 * clav_mass,
        upper.com,
        upper.inertia * (upper.mass - 2 * clav_mass) / upper.mass,
    )
    specs.append(_head(climber, L))
    return specs


def _head(climber: ClimberConfig, L: dict[str, float]) -> SegmentSpec:
    """Head + neck: from cervicale (neck joint) to the vertex, so the model is ``height`` tall."""
    row = DELEVA_1996[climber.sex]["head"]
    mass = _mass(climber, "head")
    below = ANKLE_HEIGHT * climber.height_m + sum(
        L[k] for k in ("shank", "thigh", "lower_trunk", "mid_trunk", "upper_trunk")
    )
    neck_to_vertex = climber.height_m - below
    com = np.array([0.0, neck_to_vertex - row.com_pct / 100.0 * L["head"], 0.0])
    inertia = _inertia(mass, L["head"], (row.r_trans_pct, row.r_long_pct, row.r_sag_pct))
    return SegmentSpec(
        "head", "neck", "upper_trunk", "ball", np.array([0.0, L["upper_trunk"], 0.0]), mass, com, inertia
    )


def _arm(side: str, climber: ClimberConfig, L: dict[str, float]) -> list[SegmentSpec]:
    sgn = 1.0 if side == "r" else -1.0
    h = climber.height_m
    y_sc = L["upper_trunk"] - SHOULDER_DROP * h
    sc = np.array([sgn * SC_HALF_WIDTH * h, y_sc, -SC_FORWARD * h])
    sjc = np.array([sgn * SHOULDER_HALF_WIDTH * h, y_sc, 0.0])
    clav_vec = sjc - sc
    clav_mass = CLAVICLE_MASS_FRACTION * climber.mass_kg
    clav_len = float(np.linalg.norm(clav_vec))
    clav_inertia = clav_mass * np.array([0.05, 0.3, 0.3]) ** 2 * clav_len**2
    clavicle = SegmentSpec(
        f"{side}_clavicle", f"{side}_sc", "upper_trunk", "ball", sc, clav_mass, clav_vec / 2, clav_inertia
    )
    return [
        clavicle,
        _vertical(f"{side}_upper_arm", f"{side}_shoulder", f"{side}_clavicle", "ball", clav_vec, climber, L, down=True),
        _vertical(
            f"{side}_forearm",
            f"{side}_elbow",
            f"{side}_upper_arm",
            "hinge",
            [0, -L["upper_arm"], 0],
            climber,
            L,
            down=True,
        ),
        _vertical(
            f"{side}_hand", f"{side}_wrist", f"{side}_forearm", "ball", [0, -L["forearm"], 0], climber, L, down=True
        ),
    ]


def _leg(side: str, climber: ClimberConfig, L: dict[str, float]) -> list[SegmentSpec]:
    sgn = 1.0 if side == "r" else -1.0
    hjc = np.array([sgn * HIP_HALF_WIDTH * climber.height_m, 0.0, 0.0])
    return [
        _vertical(f"{side}_thigh", f"{side}_hip", "lower_trunk", "ball", hjc, climber, L, down=True),
        _vertical(
            f"{side}_shank", f"{side}_knee", f"{side}_thigh", "hinge", [0, -L["thigh"], 0], climber, L, down=True
        ),
        _foot(side, climber, L),
    ]


def _foot(side: str, climber: ClimberConfig, L: dict[str, float]) -> SegmentSpec:
    """Foot: origin at the ankle; heel behind (+z), toes ahead (-z), sole ``ANKLE_HEIGHT`` below."""
    row = DELEVA_1996[climber.sex]["foot"]
    length, sole = L["foot"], ANKLE_HEIGHT * climber.height_m
    mass = _mass(climber, "foot")
    z_heel = HEEL_BEHIND_ANKLE * length
    com = np.array([0.0, -0.5 * sole, z_heel - row.com_pct / 100.0 * length])
    # the foot's longitudinal axis is z; its transverse axis x; its sagittal-plane normal y
    inertia = _inertia(mass, length, (row.r_trans_pct, row.r_sag_pct, row.r_long_pct))
    return SegmentSpec(
        f"{side}_foot", f"{side}_ankle", f"{side}_shank", "ball", np.array([0.0, -L["shank"], 0.0]), mass, com, inertia
    )


def segment_specs(climber: ClimberConfig) -> list[SegmentSpec]:
    """The 18 segments in joint order (parents first): root, legs R/L, spine, head, arms R/L."""
    L = segment_lengths(climber)
    trunk = _trunk(climber, L)
    return [
        trunk[0],
        *_leg("r", climber, L),
        *_leg("l", climber, L),
        *trunk[1:],
        *_arm("r", climber, L),
        *_arm("l", climber, L),
    ]


def contact_point_specs(climber: ClimberConfig) -> dict[str, tuple[str, np.ndarray]]:
    """Contact points per limb (RF, LF, RH, LH): (body name, point in the body frame, m)."""
    L = segment_lengths(climber)
    sole = ANKLE_HEIGHT * climber.height_m
    toe = np.array([0.0, -sole, (HEEL_BEHIND_ANKLE - 0.95) * L["foot"]])
    finger = np.array([0.0, -1.3 * L["hand"], 0.0])
    return {"RF": ("r_foot", toe), "LF": ("l_foot", toe), "RH": ("r_hand", finger), "LH": ("l_hand", finger)}
