"""Config of the ``trajectory`` stage (thesis §4.3.3, fig. 4.37)."""

from __future__ import annotations

from pydantic import Field

from pipeline.config._base import StrictModel

__all__ = ["TrajectoryConfig"]


class TrajectoryConfig(StrictModel):
    """Settings of the keypose interpolation q(s): splines, limit cones, contact interpolation + IK."""

    samples_per_interval: int = Field(16, ge=2, le=200, description="Fine samples of q(s) per keypose interval.")
    lift_m: float = Field(0.06, ge=0.0, le=0.5, description="Lift of a moving hand/foot off the wall mid-move, m.")
    clearance_m: float = Field(0.03, ge=0.0, description="Minimum z of limbs, knees, elbows and head, m.")
    longest_path_on_cone: bool = Field(
        True,
        description="Switch a ball joint to the longest path where the "
        "shortest one enters its shoulder/hip limit cone (fig. 4.37b).",
    )
    ik_iter: int = Field(30, ge=1, description="Limb IK: Levenberg-Marquardt iterations per limb (whole path at once).")
    w_contact: float = Field(1000.0, gt=0.0, description="Limb IK: weight of the contact residuals, 1/m.")
    w_posture: float = Field(1.0, ge=0.0, description="Limb IK: weight of staying close to the spline pose, 1/rad.")
    w_key: float = Field(
        10.0, ge=0.0, description="Limb IK: posture weight at the keyposes (q(s) passes through them), 1/rad."
    )
    w_smooth: float = Field(
        30.0,
        ge=0.0,
        description="Limb IK: weight of the second difference of the limb "
        "correction across samples (smoothness of q(s)) at 16 samples per move, 1/rad; scaled by "
        "(samples_per_interval / 16)^2 so the continuous problem stays the same.",
    )
    observed_fps: float = Field(
        30.0,
        gt=0.0,
        le=240.0,
        description="Rate of the observed motion (path retimed with the video's contact "
        "times) written for the dynamics stage, frames/s.",
    )
