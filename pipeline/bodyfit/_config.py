"""Config of the ``bodyfit`` stage: the body model fitted to every frame's 2D landmarks."""

from __future__ import annotations

from pydantic import Field

from pipeline.config._base import StrictModel

__all__ = ["BodyFitConfig"]


class BodyFitConfig(StrictModel):
    """Weights (as standard deviations of each residual) and the sliding windows of the fit."""

    landmark_sigma: float = Field(
        0.04,
        gt=0.0,
        description="Reprojection error of a landmark seen with full confidence, as a fraction of the "
        "clip's median torso length in pixels (0.04: ~2 cm on a 50 cm torso; BlazePose's joint centres are that "
        "far from the model's on the synthetic clips).",
    )
    smoothed_landmarks: bool = Field(
        True, description="Fit pose2d's One-Euro smoothed landmarks (True) or its raw ones (False)."
    )
    min_visibility: float = Field(0.3, ge=0.0, le=1.0, description="Landmarks seen with less visibility are left out.")
    robust_scale: float = Field(
        2.0,
        gt=0.0,
        description="Residuals (in landmark sigmas) beyond which a landmark counts linearly, not "
        "quadratically (soft-L1 loss): a swapped or misplaced limb does not drag the whole body.",
    )
    depth_sigma_m: float = Field(
        0.10,
        gt=0.0,
        description="Error of the pose model's own depth difference along a limb segment, m "
        "(BlazePose's world landmarks: the depth that one camera does not see).",
    )
    pin_sigma_m: float = Field(
        0.03,
        gt=0.0,
        description="Distance of a limb in contact from its hold, m (the contacts stage's hold "
        "positions are 1-3 cm off on the synthetic clips).",
    )
    accel_sigma_linear: float = Field(3.0, gt=0.0, description="Root acceleration, m/s² (smoothness prior).")
    accel_sigma_angular: float = Field(30.0, gt=0.0, description="Joint angular acceleration, rad/s² (smoothness).")
    posture_sigma_rad: float = Field(
        1.0,
        gt=0.0,
        description="Joint angles' distance from the default pose, rad "
        "(a weak prior for what the landmarks do not fix).",
    )
    wall_distance_m: tuple[float, float] = Field(
        (0.30, 0.30),
        description="Prior on the pelvis's distance out from the wall: mean and sigma, m (the depth "
        "that one camera does not see while no limb is pinned).",
    )
    clearance_m: float = Field(
        0.03, ge=0.0, description="Minimum distance of joints other than hands and feet from the wall surface, m."
    )
    clearance_sigma_m: float = Field(0.01, gt=0.0, description="Penetration of the wall counted as one sigma, m.")
    hinge_sigma_rad: float = Field(
        0.05, gt=0.0, description="Elbow/knee angle beyond its range, counted as one sigma, rad."
    )
    window: int = Field(20, ge=4, le=200, description="Frames solved together.")
    stride: int = Field(10, ge=1, le=200, description="Frames kept from each window (the rest seed the next).")
    max_nfev: int = Field(25, ge=1, description="Levenberg-Marquardt iterations per window, at most.")
    rtol: float = Field(
        1e-3, gt=0.0, lt=1.0, description="A window is solved when a step lowers its cost by less than this fraction."
    )
    min_landmarks: int = Field(
        8,
        ge=1,
        le=23,
        description="A frame with fewer landmarks seen is marked weak: its pose comes from its "
        "neighbours and the priors, not from the image.",
    )
    camera_hfov_deg: float = Field(
        65.0,
        gt=10.0,
        lt=150.0,
        description="Horizontal field of view assumed when the wall mapping does not "
        "fix the focal length (as the contacts stage's camera_hfov_deg).",
    )
