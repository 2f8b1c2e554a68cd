"""Config of the ``keyposes`` stage (thesis §4.4.3: keyposes by inverse kinematics)."""

from __future__ import annotations

from pydantic import Field

from pipeline.config._base import StrictModel

__all__ = ["KeyposesConfig"]


class KeyposesConfig(StrictModel):
    """Settings of the keypose IK: CoM at the centre of the holds, out from the wall, limbs on holds."""

    com_offset_m: float = Field(0.25, ge=0.05, le=0.8, description="CoM distance out from the wall, m (§4.4.3).")
    reach_tol_m: float = Field(0.02, gt=0.0, description="A limb farther than this from its hold is unreachable, m.")
    w_contact: float = Field(10.0, gt=0.0, description="IK weight of the contact residuals, 1/m.")
    w_com: float = Field(1.0, ge=0.0, description="IK weight of the CoM target, 1/m.")
    w_posture: float = Field(0.1, ge=0.0, description="IK weight of the distance to the default pose, 1/rad.")
    w_root: float = Field(0.3, ge=0.0, description="IK weight of the root (pelvis) orientation's distance to the "
                          "default pose's, 1/rad (0: free, as in the thesis; the pelvis then turned up to 1.3 rad).")
    w_wall: float = Field(10.0, ge=0.0, description="IK weight of the wall clearance penalty, 1/m.")
    wall_clearance_m: float = Field(0.03, ge=0.0, description="Minimum z of knees, elbows, head and free limbs, m.")
    max_iter: int = Field(200, ge=1, description="Levenberg-Marquardt iterations per keypose.")
    strict: bool = Field(True, description="Raise EstimationError when a hold is unreachable.")
    video_reach_tol_m: float = Field(
        0.10, gt=0.0, description="reach_tol_m for contact sets found in video (keyposes stage): their hold "
        "positions carry the contacts stage's error (3-5 cm median on the synthetic clips) and the climber's "
        "real size is unknown, so a hold the climber was seen on counts as reached within this distance, and "
        "one farther away is reported (keyposes.json, the report's cautions), not fatal, m."
    )
