"""Joint torque limits of thesis table 3.1 (N m), mapped onto the body model's joint axes.

Each ball joint's torque is expressed in the child body's axes, which in the neutral pose are
x = medio-lateral (flexion/extension), y = longitudinal (axial rotation), z = antero-posterior
(abduction/adduction, lateral bending, inversion/eversion). ``AXIS_LIMITS[joint][axis]`` gives
(limit for a positive torque, limit for a negative torque) for both sources, with the anatomical
direction that each sign is (right side; the left side mirrors the y and z axes). Missing table
entries (∅, joints the table lacks) are filled as documented in ``_FILLS``.
"""

from __future__ import annotations

from types import MappingProxyType

__all__ = ["SOURCES", "TABLE_3_1", "axis_limits"]

SOURCES = ("robert", "mcgill")

#: Table 3.1 verbatim: joint -> motion -> (Robert et al. 2013, McGill); None for ∅.
TABLE_3_1 = MappingProxyType(
    {
        "hip": {
            "flexion": (185, 89),
            "extension": (190, 157),
            "abduction": (190, 243),
            "adduction": (190, 86),
            "internal_rotation": (60, 90),
            "external_rotation": (60, 38),
        },
        "knee": {
            "flexion": (100, 110),
            "extension": (168, 142),
            "internal_rotation": (20, 44),
            "external_rotation": (20, 124),
        },
        "ankle": {
            "dorsiflexion": (126, 12),
            "plantarflexion": (126, 164),
            "inversion": (20, 45),
            "eversion": (20, 105),
        },
        "shoulder": {
            "flexion": (92, 64),
            "extension": (67, 175),
            "abduction": (71, 50),
            "adduction": (67, 145),
            "internal_rotation": (52, 154),
            "external_rotation": (33, 19),
        },
        "elbow": {"flexion": (77, 112), "extension": (46, 78), "pronation": (15, 21), "supination": (15, 77)},
        "wrist": {"flexion": (185, 102), "extension": (190, 31), "abduction": (190, 73), "adduction": (190, 52)},
        "lumbar": {
            "flexion": (143, 159),
            "extension": (234, 84),
            "right_bending": (159, 115),
            "left_bending": (159, 122),
            "left_axial_rotation": (None, 95),
            "right_axial_rotation": (None, 91),
        },
        "neck": {
            "flexion": (100, 7),
            "extension": (100, 2),
            "right_bending": (None, 3),
            "left_bending": (None, 5),
            "left_axial_rotation": (None, 1),
            "right_axial_rotation": (None, 1),
        },
    }
)

# (table joint, motion for +torque, motion for -torque) per model joint kind and axis (right side).
_LIMB_AXES = {
    "hip": {
        "x": ("hip", "flexion", "extension"),
        "y": ("hip", "internal_rotation", "external_rotation"),
        "z": ("hip", "abduction", "adduction"),
    },
    "knee": {"x": ("knee", "flexion", "extension")},
    "ankle": {
        "x": ("ankle", "dorsiflexion", "plantarflexion"),
        "y": ("ankle", "eversion", "inversion"),
        "z": ("ankle", "eversion", "inversion"),
    },
    "shoulder": {
        "x": ("shoulder", "flexion", "extension"),
        "y": ("shoulder", "internal_rotation", "external_rotation"),
        "z": ("shoulder", "abduction", "adduction"),
    },
    "elbow": {"x": ("elbow", "flexion", "extension")},
    "wrist": {
        "x": ("wrist", "flexion", "extension"),
        "y": ("elbow", "pronation", "supination"),
        "z": ("wrist", "abduction", "adduction"),
    },
    "lumbar": {
        "x": ("lumbar", "extension", "flexion"),
        "y": ("lumbar", "left_axial_rotation", "right_axial_rotation"),
        "z": ("lumbar", "left_bending", "right_bending"),
    },
    "neck": {
        "x": ("neck", "extension", "flexion"),
        "y": ("neck", "left_axial_rotation", "right_axial_rotation"),
        "z": ("neck", "left_bending", "right_bending"),
    },
}
#: Model joints the table lacks -> the table joint whose limits they borrow.
_FILLS = {"sc": "shoulder", "thoracic": "lumbar"}
_MIRRORED = ("y", "z")  # axes whose sign flips on the left side (x is the same on both sides)


def _value(joint: str, motion: str, source: int) -> float:
    """A table entry; ∅ is filled with the mean of that joint's available entries of the source."""
    value = TABLE_3_1[joint][motion][source]
    if value is not None:
        return float(value)
    known = [v[source] for v in TABLE_3_1[joint].values() if v[source] is not None]
    return float(sum(known) / len(known))


def axis_limits(joint_name: str, source: str) -> list[tuple[float, float]]:
    """(limit for +torque, limit for -torque) in N m per axis of a model joint, in v order.

    Parameters
    ----------
    joint_name : str
        Model joint, e.g. "r_hip", "lumbar", "l_elbow".
    source : {"robert", "mcgill"}
        Column of table 3.1.
    """
    side, _, kind = joint_name.partition("_") if joint_name[:2] in ("r_", "l_") else ("", "", joint_name)
    col = SOURCES.index(source)
    axes = _LIMB_AXES[_FILLS.get(kind, kind)]
    out = []
    for axis in ("x",) if len(axes) == 1 else ("x", "y", "z"):
        table_joint, pos, neg = axes[axis]
        limits = (_value(table_joint, pos, col), _value(table_joint, neg, col))
        if side == "l" and axis in _MIRRORED:
            limits = limits[::-1]
        out.append(limits)
    return out
