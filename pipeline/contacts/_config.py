"""Config of the ``contacts`` stage: when a hand or foot counts as on a hold."""

from __future__ import annotations

from pathlib import Path

from pydantic import Field

from pipeline.config._base import StrictModel

__all__ = ["ContactsConfig"]


class ContactsConfig(StrictModel):
    """Where limb points are, how the contact model sees them, and how contacts become holds and sets."""

    foot_reach: float = Field(
        2.0,
        gt=0,
        description="Foot point = ankle + foot_reach (mid heel-toe - ankle): the sole (contact_points; "
        "on the synthetic clips BlazePose's heel and toe lie half-way to the sole: reach 1 put feet 5-12 cm off, 2 "
        "puts them 1.5-6 cm off).",
    )
    hand_reach: float = Field(1.0, gt=0, description="Hand point = wrist + hand_reach (mid index-pinky - wrist): the "
                              "palm, where a hand grips.")  # fmt: skip
    hold_protrusion_m: float = Field(
        0.04,
        ge=0,
        le=0.3,
        description="Distance of a hold's grip point from the wall (route files' and the "
        "synthetic holds' 4 cm): limb points are where their camera ray meets the plane this far out (planar walls).",
    )
    camera_hfov_deg: float = Field(
        65.0,
        gt=10.0,
        lt=170.0,
        description="Field of view of the camera when its homographies do not give "
        "the focal length (a camera square on to the wall; 65: a phone's main camera); for hold_protrusion_m only.",
    )
    hold_from_image: bool = Field(
        True,
        description="Place each hold at the centre of the hold seen in the video (frames in which no limb is "
        "on it and the body is away), where one is found; else where the limbs were (planar walls).",
    )
    hold_name_radius_m: float = Field(
        0.15,
        gt=0,
        description="holds.csv names a hold after the wall's nearest known hold (a grid hole, e.g. a "
        "MoonBoard's F13) within this distance (the one scripts/score_contacts.py names holds with).",
    )
    hold_on_m: float = Field(
        0.045,
        gt=0,
        description="A hold seen in the video is the contact's if the contact's point lies within this "
        "distance of it (the pose point's error: up to 4.3 cm for the synthetic clips' feet); with two such holds, "
        "neither.",
    )
    position_min_visibility: float = Field(
        0.5,
        ge=0,
        le=1,
        description="A contact's position is the median of its raw points at this pose visibility "
        "or more (pose2d's landmark_min_conf: below it a landmark is occluded and its point wanders), if 3 or more.",
    )
    min_confidence: float = Field(
        0.2,
        ge=0,
        le=1,
        description="Limb points below this pose visibility are unknown: no evidence, never a "
        "contact's frame (BlazePose's visibility of a limb it guesses behind the body).",
    )
    hold_merge_radius_m: float = Field(
        0.10, gt=0, description="Contacts closer than this are the same hold (about a hold's size, thesis §2.3.2)."
    )
    model: Path | None = Field(
        None,
        description="The contact model (JSON, scripts/fit_contact_model.py); None: the shipped one, "
        "pipeline/contacts/contact_model.json, fitted on the labelled clips.",
    )
    flow: bool = Field(
        True,
        description="Use the limbs' image motion (optical flow, planar walls; decodes the video once more) "
        "as evidence beside the pose points.",
    )
    flow_radius_m: float = Field(
        0.05,
        gt=0,
        le=0.3,
        description="Half-side of the limb patch whose flow is measured: 5 cm, a "
        "hand's or a shoe's half-width, so that the patch is mostly limb.",
    )
    min_climber_share: float = Field(
        0.25,
        ge=0,
        le=1,
        description="The stage stops with 'no climber' when fewer of the clip's frames than this "
        "share show a person with at least one limb seen (empty walls: 0 and 0.3 %; the real clips: 100 %; README).",
    )
    move_overlap_s: float = Field(
        0.1,
        ge=0,
        description="Moves of two limbs overlapping less than this are successive: a set lies between them "
        "(3 frames at 30 fps, the timing error of matched events on the real clips is 1-2).",
    )
