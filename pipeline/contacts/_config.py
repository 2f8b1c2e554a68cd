"""Config of the ``contacts`` stage: when a hand or foot counts as on a hold."""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from pipeline.config._base import StrictModel

__all__ = ["ContactsConfig"]


class ContactsConfig(StrictModel):
    """Stillness detection (with hysteresis), gap bridging, and hold merging (thesis §2.3.2)."""

    landmarks: Literal["raw", "smoothed"] = Field(
        "raw",
        description="pose2d landmarks the contact points come from: raw (per frame; this stage smooths them "
        "offline, without lag) or smoothed (pose2d's causal One-Euro filter, which lags behind a moving limb).",
    )
    foot_reach: float = Field(
        2.0, gt=0, description="Foot point = ankle + foot_reach (mid heel-toe - ankle): the sole (contact_points)."
    )
    hand_reach: float = Field(1.0, gt=0, description="Hand point = wrist + hand_reach (mid index-pinky - wrist).")
    hold_protrusion_m: float = Field(
        0.04, ge=0, le=0.3, description="Distance of a hold's grip point from the wall (route files' and the "
        "synthetic holds' 4 cm): limb points are where their camera ray meets the plane this far out (planar walls).",
    )
    camera_hfov_deg: float = Field(
        65.0, gt=10.0, lt=170.0, description="Field of view of the camera when its homographies do not give "
        "the focal length (a camera square on to the wall); used for hold_protrusion_m only.",
    )
    hold_from_image: bool = Field(
        True, description="Place each hold at the centre of the hold seen in the video (frames in which no limb is "
        "on it and the body is away), where one is found; else where the limbs were (planar walls).",
    )
    hold_name_radius_m: float = Field(
        0.15, gt=0, description="holds.csv names a hold after the wall's nearest known hold (a grid hole, e.g. a "
        "MoonBoard's F13) within this distance (the one scripts/score_contacts.py names holds with).",
    )
    hold_on_m: float = Field(
        0.045, gt=0, description="A hold seen in the video is the contact's if the contact's point lies within this "
        "distance of it (the pose point's error: up to 4.3 cm for the synthetic clips' feet); with two such holds, "
        "neither.",
    )
    speed_on_mps: float = Field(0.50, gt=0, description="A limb point slower than this may be starting a contact.")
    speed_off_mps: float = Field(0.80, gt=0, description="A contact ends once the point moves faster than this.")
    anchor_radius_m: float = Field(
        0.15, gt=0, description="A contact also ends when the point strays this far from where it landed."
    )
    min_dwell_s: float = Field(0.25, ge=0, description="Shorter still phases are not contacts.")
    position_min_visibility: float = Field(
        0.5, ge=0, le=1, description="A contact's position is the median of its raw points at this pose visibility "
        "or more (pose2d's landmark_min_conf: below it a landmark is occluded and its point wanders), if 3 or more.",
    )
    min_edge_dwell_s: float = Field(
        0.1, ge=0, description="A still phase cut by the clip's first or last frame (it began before the clip or lasts "
        "beyond it: its dwell is unknown) is a contact if it lasts this long in the clip.",
    )
    max_gap_s: float = Field(0.70, ge=0, description="Low-confidence or unmapped gaps up to this long are bridged.")
    min_confidence: float = Field(0.2, ge=0, le=1, description="Limb points below this confidence are unknown.")
    smoothing_s: float = Field(0.30, ge=0, description="Width of the moving median applied to limb paths.")
    hold_merge_radius_m: float = Field(0.10, gt=0, description="Contacts closer than this are the same hold.")
    min_set_s: float = Field(0.0, ge=0, description="Contact sets shorter than this are dropped.")
    move_fit: bool = Field(True, description="Re-time each move's release and landing by a minimum-jerk fit.")
    move_fit_points: Literal["limb", "joints"] = Field(
        "joints", description="Points whose paths the move fits see: joints (ankles and wrists: they move rigidly "
        "with feet and hands, and BlazePose places them better than fingers, heel and toe) or limb (contact points).",
    )
    move_fit_order: float = Field(
        3.0, ge=1.0, le=10.0, description="Profile of the fit: rest-to-rest beta order (3 minimum jerk, 2 smoothstep)."
    )
    move_fit_whole: bool = Field(
        True, description="Fit each nearly straight move whole (both ends at once) before fitting its halves."
    )
    track_moves: bool = Field(
        True, description="Re-time each release and landing from the limb's image patch, tracked by optical flow "
        "from where the limb rests (planar walls; needs the video).",
    )
    track_threshold_m: float = Field(
        0.01, gt=0, le=0.1, description="The limb has left (not yet reached) its hold once its tracked patch has "
        "moved this far on the wall; the minimum-jerk time to cover it is taken off.",
    )
    track_radius_m: float = Field(0.05, gt=0, le=0.3, description="Half-side of the tracked patch on the wall.")
    track_percentile: float = Field(
        75.0, ge=50, le=100, description="Patch displacement = this percentile of its tracked points' (the part on "
        "the limb, not on the hold or the wall around it).",
    )
    track_rest_s: float = Field(0.12, gt=0, description="Tracks start this long before a release (after a landing).")
    track_max_adjust_s: float = Field(
        0.2, ge=0, description="A tracked time replaces the fits' if it is at most this far from it."
    )
    split_hesitations: bool = Field(
        True, description="Cut a contact where the limb left its hold and came back (``_hesitation``): the pose "
        "model sure of it, its point away for a while, its tracked patch going as far (needs track_moves).",
    )
    hesitation_stray_m: float = Field(0.06, gt=0, description="A hesitation takes the limb point this far away.")
    hesitation_min_s: float = Field(0.1, ge=0, description="A hesitation keeps the limb away at least this long.")
    hesitation_min_confidence: float = Field(
        0.8, ge=0, le=1, description="A hesitation is seen at this pose confidence or more (a lost limb strays too)."
    )
    move_fit_margin_s: float = Field(0.3, ge=0, description="Contact time on each side of a move that its fit sees.")
    move_fit_max_rms: float = Field(0.1, gt=0, description="Worse fits (rms progress residual) keep threshold times.")
    move_fit_max_shift_s: float = Field(
        0.1, ge=0, description="A fit may put a release later (a landing earlier) than the thresholds by this much."
    )
    move_fit_max_adjust_s: float = Field(
        0.2, ge=0, description="A fit may put a release earlier (a landing later) than the thresholds by this much."
    )
    min_move_m: float = Field(0.05, ge=0, description="Moves shorter than this (re-grips) are not fitted.")
    bridge_stray_m: float = Field(
        0.06, ge=0, description="Two contacts on one spot are one if the limb stayed this close in between."
    )
    edge_s: float = Field(0.2, ge=0, description="Contacts this close to the clip's start or end are extended to it.")
    move_overlap_s: float = Field(
        0.1, ge=0, description="Moves of two limbs overlapping less than this are successive: a set lies between them."
    )

    @model_validator(mode="after")
    def _hysteresis(self) -> ContactsConfig:
        if self.speed_off_mps < self.speed_on_mps:
            raise ValueError("speed_off_mps must be >= speed_on_mps (hysteresis)")
        return self
