"""Config of the ``keyposes`` stage (thesis §4.4.3: keyposes by inverse kinematics)."""

from __future__ import annotations

from pydantic import Field

from pipeline.config._base import StrictModel

__all__ = ["ClimbConfig", "KeyposesConfig"]


class ClimbConfig(StrictModel):
    """Which contact sets seen in video are the climb proper (``pipeline/keyposes/README.md``, "The climb proper").

    The climb starts at the first set with ``start_hands`` hands and ``start_feet`` feet on holds: the
    climber hangs on the wall (the ground is not a hold, so a foot on a hold and a hand on one is what
    shows the body carried by the wall). It ends at the last set before the first later move that
    changes ``end_changed_limbs`` limbs at once and lowers the highest hold in contact by ``end_drop_m``
    (a drop or jump off), or, when ``end_gap_s`` is set, comes that long after the previous set.
    """

    select: bool = Field(
        True,
        description="Keep only the climb proper of contact sets found in video (False: "
        "every set is a move). Sets from route.yaml are never trimmed.",
    )
    start_hands: int = Field(
        1,
        ge=0,
        le=2,
        description="Hands on holds needed in the first set of the climb (the "
        "bouldering start rule is 2, both hands on the start holds; 1 because the contacts "
        "stage misses single contacts: pan_tall's first right hand, so 2 trims its start).",
    )
    start_feet: int = Field(1, ge=0, le=2, description="Feet on holds needed in the first set of the climb.")
    end_changed_limbs: int = Field(
        3,
        ge=1,
        le=4,
        description="A move that changes at least this many limbs "
        "at once may be the climber leaving the wall (with end_drop_m or end_gap_s).",
    )
    end_drop_m: float = Field(
        0.5,
        gt=0.0,
        description="... if it also lowers the highest hold in contact by at "
        "least this much, m (drop-offs: gym clip 2.32 m, MoonBoard 3.33 m; no move "
        "inside either climb lowers it).",
    )
    end_gap_s: float | None = Field(
        None,
        gt=0.0,
        description="... or if no contact set was held for at least "
        "this long before it, s (None: off: inside the MoonBoard climb 3-4 limbs change "
        "after gaps of 2.21 and 4.35 s (missed contacts), the gym drop-off after 2.22 s).",
    )


class KeyposesConfig(StrictModel):
    """Settings of the keypose IK: CoM at the centre of the holds, out from the wall, limbs on holds."""

    com_offset_m: float = Field(0.25, ge=0.05, le=0.8, description="CoM distance out from the wall, m (§4.4.3).")
    com_out_of_hands_m: float | None = Field(
        0.0,
        ge=-0.3,
        le=0.3,
        description="On an overhang, move the CoM target horizontally out until it is at least this "
        "much farther out from the wall than the mean of the set's hand holds, m (a climber on a steep "
        "board hangs from the hands: pipeline/keyposes/README.md; None: the thesis' target, "
        "com_offset_m out along the wall's normal whatever its tilt).",
    )
    reach_tol_m: float = Field(0.02, gt=0.0, description="A limb farther than this from its hold is unreachable, m.")
    w_contact: float = Field(10.0, gt=0.0, description="IK weight of the contact residuals, 1/m.")
    w_com: float = Field(1.0, ge=0.0, description="IK weight of the CoM target, 1/m.")
    w_posture: float = Field(0.1, ge=0.0, description="IK weight of the distance to the default pose, 1/rad.")
    w_root: float = Field(
        0.3,
        ge=0.0,
        description="IK weight of the root (pelvis) orientation's distance to the "
        "default pose's, 1/rad (0: free, as in the thesis; the pelvis then turned up to 1.3 rad).",
    )
    w_wall: float = Field(10.0, ge=0.0, description="IK weight of the wall clearance penalty, 1/m.")
    wall_clearance_m: float = Field(0.03, ge=0.0, description="Minimum z of knees, elbows, head and free limbs, m.")
    max_iter: int = Field(200, ge=1, description="Levenberg-Marquardt iterations per keypose.")
    strict: bool = Field(True, description="Raise EstimationError when a hold is unreachable.")
    video_reach_tol_m: float = Field(
        0.10,
        gt=0.0,
        description="reach_tol_m for contact sets found in video (keyposes stage): their hold "
        "positions carry the contacts stage's error (3-5 cm median on the synthetic clips) and the climber's "
        "real size is unknown, so a hold the climber was seen on counts as reached within this distance, and "
        "one farther away is reported (keyposes.json, the report's cautions), not fatal, m.",
    )
    climb: ClimbConfig = Field(
        default_factory=ClimbConfig,
        description="Which contact sets seen in video are "
        "the climb proper (the approach and the drop-off are left out).",
    )
