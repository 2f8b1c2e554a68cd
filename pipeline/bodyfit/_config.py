"""Config of the ``bodyfit`` stage: the body model fitted to every frame's 2D landmarks.

Every weight is the standard deviation of its residual. How each default was set is in its
description; "the benchmark" is ``scripts/bench_body_fit.py`` (synthetic truth: static_vertical,
pan_tall; real clips: reprojection and the observed dynamics), its numbers in the stage README.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from pipeline.config._base import StrictModel

__all__ = ["BodyFitConfig"]


class BodyFitConfig(StrictModel):
    """Weights (as standard deviations of each residual) and the sliding windows of the fit."""

    landmark_sigma: float = Field(
        0.04,
        gt=0.0,
        description="Reprojection error of a landmark seen with full confidence, as a fraction of the "
        "clip's median torso length in px. 0.04 (~2 cm on a 50 cm torso): BlazePose's landmarks are 2-4 px from the "
        "model's points on the synthetic clips (torso ~60 px); 0.06 gave a worse MPJPE and reprojection on every "
        "benchmark clip.",
    )
    smoothed_landmarks: bool = Field(
        True,
        description="Fit pose2d's One-Euro smoothed landmarks (True) or its raw ones (False). Smoothed: "
        "reprojection 4.6 against 4.9 % of the torso on cypher, 4.0 against 4.1 % on gym_bouldering.",
    )
    min_visibility: float = Field(
        0.3,
        ge=0.0,
        le=1.0,
        description="Landmarks seen with less visibility are left "
        "out (BlazePose's own visibility; its guesses for hidden joints score below).",
    )
    robust_scale: float = Field(
        2.0,
        gt=0.0,
        description="Residuals (in sigmas) beyond which a landmark, a segment depth or a pin counts "
        "linearly, not quadratically (soft-L1): a swapped limb or a wrong hold does not drag the whole body. "
        "Without it (100) the synthetic MPJPE was the same and cypher's reprojection 5.3 against 4.9 %.",
    )
    depth_sigma_m: float = Field(
        0.30,
        gt=0.0,
        description="Error of BlazePose's own depth difference along a limb segment (its world landmarks), m: a "
        "weak prior on the depth one camera does not see. Benchmark (synthetic MPJPE static_vertical / pan_tall; real "
        "reprojection gym / cypher / moonboard, % of the torso): 0.1 m 4.63 / 4.47 cm, 4.2 / 5.0 / 3.6 %; 0.3 m "
        "4.44 / 4.21 cm, 4.5 / 5.0 / 3.1 %; off 4.44 / 4.19 cm, 4.4 / 4.9 / 3.4 %. No real 3D truth to test it on.",
    )
    pin_sigma_m: float = Field(
        0.015,
        gt=0.0,
        description="Distance of a limb in contact from its hold, m. 1.5 cm puts the synthetic "
        "clips' limbs in contact 1.1-1.6 cm from the truth (3 cm: 2.5-2.9 cm) for +0.2-0.5 % of the torso in "
        "reprojection on the real clips.",
    )
    accel_sigma_linear: float = Field(3.0, gt=0.0, description="Root acceleration, m/s² (smoothness prior).")
    accel_sigma_angular: float = Field(
        30.0,
        gt=0.0,
        description="Angular acceleration of every rotation, rad/s². With accel_sigma_linear: on cypher "
        "(a dynamic move) 3 / 30 gives reprojection 4.9 %, peak contact force 3.2 body weights; 10 / 100: 4.0 %, 6.5; "
        "30 / 300: 3.3 %, 14: looser priors follow BlazePose's jitter into the forces. A per-segment prior (the "
        "same linear acceleration at every segment's far end) was tried and was no better.",
    )
    posture_sigma_rad: float = Field(
        1.0,
        gt=0.0,
        description="Joint angles' distance from the default pose, rad: a weak prior for what the "
        "landmarks do not fix. 0.5 lowers the synthetic MPJPE by 0.3 cm (the renderer's poses come from the same "
        "default) but raises the real clips' reprojection by 0.6-1 %, so it stays weak.",
    )
    wall_distance_m: tuple[float, float] = Field(
        (0.30, 0.30),
        description="Prior on the pelvis's distance out from the wall: mean and sigma, m (the depth "
        "one camera does not see while no limb is pinned; the keyposes put the centre of mass 0.25 m out).",
    )
    clearance_m: float = Field(
        0.03,
        ge=0.0,
        description="Minimum distance of joints other than hands and feet "
        "from the wall surface, m (as the trajectory stage's clearance).",
    )
    clearance_sigma_m: float = Field(0.01, gt=0.0, description="Penetration of the wall counted as one sigma, m.")
    hinge_sigma_rad: float = Field(
        0.05,
        gt=0.0,
        description="Elbow/knee angle beyond its range (body.HINGE_RANGES), and an upper arm's or thigh's angle "
        "inside its limit cone (body.LIMIT_CONES), counted as one sigma, rad.",
    )
    window: int = Field(20, ge=4, le=200, description="Frames solved together (0.67 s at 30 fps).")
    stride: int = Field(
        15,
        ge=1,
        le=200,
        description="Frames kept from each window (the rest seed the next). With max_nfev 12 against 10 / 25: the "
        "benchmark 1.8x faster (49.5 against 26.9 frames/s) for +0.2-0.3 % of the torso in real reprojection.",
    )
    max_nfev: int = Field(12, ge=1, description="Levenberg-Marquardt iterations per window, at most (see stride).")
    rtol: float = Field(
        1e-3,
        gt=0.0,
        lt=1.0,
        description="A window is solved when a step lowers its cost by less than this "
        "fraction. 1e-3 against 1e-4: the same scores, gym_bouldering 2.2x faster.",
    )
    calibration_passes: int = Field(
        3,
        ge=0,
        le=5,
        description="Fits of the clip that estimate where the pose model marks each landmark on this climber "
        "(_calibrate.py) before the fit that is kept; 0: the body model's points. Each pass refines the same "
        "offsets from better poses. Benchmark (synthetic MPJPE static_vertical / pan_tall; real reprojection gym / "
        "cypher / moonboard, % of the torso; frames per CPU second): 0: 4.43 / 4.18 cm, 4.6 / 5.2 / 3.4 %, 133-315; "
        "1: 4.15 / 4.04 cm, 3.5 / 4.3 / 2.7 %, 84-211; 2: 4.18 / 3.97 cm, 3.5 / 4.0 / 2.3 %, 80-145; 3: 4.18 / "
        "3.92 cm, 3.0 / 3.9 / 2.3 %, 64-107 (1 and 0 measured before the limit cones).",
    )
    calibration_stride: int = Field(
        8,
        ge=1,
        le=10,
        description="A calibration pass fits every this-many-th frame (the offsets are constant over the clip; "
        "their poses need not be every frame). 8 against 2 (3 passes, same run, load ~1): MPJPE static_vertical / "
        "pan_tall 4.12 / 3.97 cm against 4.18 / 3.92; reprojection gym / cypher / moonboard 2.94 / 3.64 / 2.52 % "
        "against 2.99 / 3.64 / 2.35 %; the fit 2.0x faster (gym 2.5 s against 5.1 s, which put it on the run's "
        "critical path); 4 and 6 in between.",
    )
    landmark_offset_sigma_m: float = Field(
        0.03,
        gt=0.0,
        description="Prior on a landmark's offset from its body-model point, m (each axis): the offsets found on "
        "the benchmark clips are 1-5 cm; 0.05 instead of 0.03 gave the same scores (2 passes, to 0.01 cm and 0.02 %).",
    )
    physics: bool = Field(
        False,
        description="After the kinematic fit, fit a centre-of-mass path the limbs in contact can carry (the "
        "centroidal dynamics under the dynamics stage's contacts and cones, _physics.py) and fit the body again "
        "with its centre of mass drawn to it (physics_target_sigma_m). False: the kinematic fit only. Off by "
        "default: it adds half the kinematic fit's CPU time (gym 3.3 -> 4.9 CPU s) and "
        "leaves every real clip's unsupported share above 10 % (gym 37 -> 24 %, cypher 80 -> 66 %, MoonBoard "
        "28 -> 20 %), with cypher's reprojection 3.6 -> 4.3 % of the torso (README, step 6).",
    )
    physics_force_balance_sigma_n: float = Field(
        20.0,
        gt=0.0,
        description="Sigma of m (c'' - g) - sum f per frame, N (the centroidal fit; the re-fit's momentum rows). "
        "gym_bouldering, with physics_moment_sigma_nm and physics_com_sigma_m (unsupported, reprojection % of the "
        "torso): 5 N / 2 N m / 10 mm: 21.3 %, 3.29 %; 10 / 3 / 3: 23.8 %, 3.11 %; 20 / 5 / 2: 22.1 %, 3.02 %; "
        "20 / 5 / 3 (the defaults): 24.2 %, 2.97 %; 20 / 5 / 10: 25.8 %, 3.19 % (physics off: 37.3 %, 2.94 %; "
        "measured with the re-fit's terms on every frame, before the jerk term).",
    )
    physics_moment_sigma_nm: float = Field(
        5.0,
        gt=0.0,
        description="Sigma of dL/dt - sum (p_i - c) x f_i per frame, N m (the centroidal fit; the re-fit's "
        "momentum rows); see physics_force_balance_sigma_n.",
    )
    physics_com_sigma_m: float = Field(
        0.003,
        gt=0.0,
        description="Prior of the centroidal fit's centre of mass on the kinematic fit's, across the camera's ray, "
        "m: the image fixes it there (3 % of a 0.5 m torso is 1.5 cm); see physics_force_balance_sigma_n.",
    )
    physics_depth_sigma_m: float = Field(
        0.10,
        gt=0.0,
        description="The same along the camera's ray, m: one camera barely sees depth (the real fronto-parallel "
        "fits put the centre of mass 0.42-0.46 m off the wall, the synthetic truth 0.27 m).",
    )
    physics_wall_distance_m: float = Field(
        0.10,
        ge=0.0,
        description="The centroidal fit's centre of mass at least this far out of the wall plane, m (a hanging "
        "climber's is 0.1-0.2 m out; the synthetic truth's 0.27 m).",
    )
    physics_jerk_sigma: float = Field(
        150.0,
        gt=0.0,
        description="Sigma of the centroidal fit's centre-of-mass jerk (third difference), m/s³: a 20 m/s² catch "
        "built up over 0.1 s is 200.",
    )
    physics_cone_sigma_n: float = Field(1.0, gt=0.0, description="Sigma of a foot's force outside a cone facet, N.")
    physics_force_sigma_n: float = Field(
        2000.0, gt=0.0, description="Weak prior on each contact force, N: fixes the squeeze between two hands."
    )
    physics_robust_scale: float = Field(
        10.0,
        gt=0.0,
        description="A frame's balance residual is soft-L1 beyond this many sigmas: a frame the contacts cannot "
        "carry near the kinematic fit (a limb the contacts stage missed) lets go and stays unsupported.",
    )
    physics_iterations: int = Field(
        100, ge=1, le=500, description="Levenberg-Marquardt steps of the centroidal fit, at most."
    )
    physics_momentum: bool = Field(
        True,
        description="The re-fit also asks each frame the centroidal fit carries for the centroidal momentum rate "
        "its forces give (the motion's own second differences, as the dynamics takes them: physics_*_sigma); "
        "False: only the centre of mass's position (physics_target_sigma_m).",
    )
    physics_pin_sigma_m: float = Field(
        0.011,
        gt=0.0,
        description="pin_sigma_m in the physics re-fit: its momentum rows slide the limbs in contact along their "
        "holds. Synthetic contact error / MPJPE, static_vertical and pan_tall: without the re-fit 0.64 / 0.72 cm, "
        "4.12 / 3.97 cm; re-fit at 1.5 cm: 0.67 / 0.76, 4.13 / 3.98; 1.1 cm: 0.47 / 0.60, 4.13 / 4.00; 0.75 cm: "
        "0.32 / 0.43, 4.14 / 4.02.",
    )
    physics_torques: bool = Field(
        False,
        description="The re-fit also asks each frame it gives a momentum rate (physics_momentum) for small joint "
        "torques: with the centroidal fit's limb forces applied at the contact points, the actuated rows of the "
        "inverse dynamics RNEA(q, v, a, f_ext), each over its joint's table 3.1 bound (the dynamics stage's "
        "torque_bounds, its torque_limits column) and physics_torque_sigma (_torques.py). Off: with the forces "
        "held (physics_torque_forces 'centroidal') it moves the unsupported share by at most 2.7 points either way "
        "at sigma 1-3 (labels as contacts, gym / cypher / "
        "MoonBoard 19.3 / 17.4 / 7.9 -> 17.6 / 15.0 / 8.6 % at 1; contacts stage's 24.2 / 65.9 / 20.0 -> 24.2 / "
        "67.2 / 20.0 %, cypher's reprojection 4.31 -> 5.02 % of the torso; README, 'Joint torques in the re-fit').",
    )
    physics_torque_sigma: float = Field(
        1.0,
        gt=0.0,
        description="Sigma of the re-fit's joint torques, in units of each joint's table 3.1 bound: a torque at "
        "the bound costs one sigma (physics_torques). Labels as contacts, unsupported gym / cypher / MoonBoard and "
        "reprojection: 3: 19.3 / 16.7 / 7.9 %, 3.22 / 4.10 / 2.10 %; 1: 17.6 / 15.0 / 8.6 %, 3.24 / 4.15 / 2.12 %; "
        "0.3: 16.8 / 18.4 / 9.9 %, 3.44 / 4.44 / 2.26 % (the re-fit without the term: 19.3 / 17.4 / 7.9 %, "
        "3.22 / 4.09 / 2.10 %). 1 is the middle of these, not a tuned optimum.",
    )
    physics_torque_weighting: Literal["bounds", "dynamics"] = Field(
        "bounds",
        description="How the re-fit weighs each joint torque (physics_torques): 'bounds' over its table 3.1 bound "
        "and physics_torque_sigma; 'dynamics' as the dynamics stage's QP does (its torque_weighting; an "
        "anatomical one's first pass), relative to the QP's weight of a free limb's force (eq. 3.8, 10^4), over "
        "physics_torque_force_sigma_n. Labels as contacts at 34 N: unsupported 18.9 / 16.0 / 7.9 % (gym / "
        "cypher / MoonBoard) against 17.6 / 15.0 / 8.6 % with 'bounds' at sigma 1.",
    )
    physics_torque_force_sigma_n: float = Field(
        34.0,
        gt=0.0,
        description="With physics_torque_weighting 'dynamics': the force at a free limb whose cost in the "
        "dynamics' QP a frame's torques may have at one sigma, N (34 N: the dynamics' unsupported tolerance, 0.05 "
        "body weights of 70 kg). 10 N: labels 18.4 / 17.4 / 8.2 %, gym's reprojection 3.36 % of the torso. With "
        "physics_torque_forces 'free' (and physics_root_sigma_factor 0.2), labels: 34 N 20.1 / 17.1 / 11.6 %, 10 N "
        "7.8 / 11.6 / 8.1 %, 5 N 2.9 / 5.8 / 4.8 %.",
    )
    physics_root_rows: bool = Field(
        False,
        description="The re-fit asks the frames it gives a momentum rate for the 6 root rows of the inverse dynamics "
        "RNEA(q, v, a, f_ext) with the centroidal fit's limb forces instead (the wrench the forces leave "
        "unbalanced, over physics_force_balance_sigma_n and physics_moment_sigma_nm; exact Jacobian, where the "
        "momentum rows' leaves out the velocity-dependent part; _torques.py). Off: with the labels as contacts it "
        "lowers the unsupported share on all three real clips at the same reprojection (gym / cypher / MoonBoard "
        "19.3 / 17.4 / 7.9 -> 16.4 / 16.0 / 7.3 %), with the contacts stage's it does not (24.2 / 65.9 / 20.0 -> "
        "26.2 / 63.5 / 20.1 %; README, 'Joint torques in the re-fit'). With physics_torques at sigma 1: "
        "labels 16.4 / 16.4 / 7.7 %.",
    )
    physics_torque_forces: Literal["centroidal", "free"] = Field(
        "centroidal",
        description="The forces of the torque term (physics_torques): 'centroidal' the centroidal fit's, held; "
        "'free' the limbs' forces unknowns of the fit itself on every frame of the climb proper, costed as the "
        "dynamics' QP costs them (each limb's eq. 3.8 weight relative to a free limb's, over "
        "physics_torque_force_sigma_n; the feet's cones, physics_cone_sigma_n), with the root rows "
        "(physics_root_rows) in place of the momentum rows: with physics_torque_weighting 'dynamics' the fit then "
        "minimises the QP's own cost beside the image (12 more unknowns per frame, still banded). With 5 N and "
        "physics_root_sigma_factor 0.2: unsupported gym / cypher / MoonBoard 2.9 / 5.8 / 4.8 % with the labels as "
        "contacts (19.3 / 17.4 / 7.9 % held), 11.1 / 18.4 / 7.8 % with the contacts stage's (24.2 / 65.9 / 20.0 %), "
        "for reprojection +0.2-0.3 % of the torso (labels) and +0.4-1.3 % (gym 3.51, cypher 5.56 %); synthetic "
        "MPJPE 4.15 / 3.99 cm (4.16 / 4.00); gym 5.4 -> 7.0 CPU s. Off: not every must-show wins (README, 'The "
        "forces as unknowns of the fit').",
    )
    physics_root_sigma_factor: float = Field(
        1.0,
        gt=0.0,
        description="The root rows' sigmas (physics_root_rows) as this multiple of the balance sigmas "
        "(physics_force_balance_sigma_n, physics_moment_sigma_nm, which the centroidal fit keeps). With "
        "physics_torque_forces 'free' at 10 N: 1 leaves gym / cypher / MoonBoard 21.3 / 13.0 / 10.2 % unsupported "
        "(labels), 0.2 (4 N, 1 N m) 7.8 / 11.6 / 8.1 %: the dynamics holds the root balance exactly, and slack in "
        "the fit is force the QP has to put on a free limb.",
    )
    physics_torque_frames: Literal["refit", "carried"] = Field(
        "refit",
        description="Where the inverse-dynamics rows apply (physics_torques, physics_root_rows): 'refit' the "
        "re-fitted frames the centroidal fit carries (those the limbs in contact cannot carry as fitted, and their "
        "neighbours); 'carried' every frame the centroidal fit carries, so also frames whose balance is met as "
        "fitted (these then get the centre-of-mass and momentum terms too). Torques at sigma 1, labels: 19.3 / "
        "14.7 / 9.1 % (gym / cypher / MoonBoard); contacts stage 25.4 / 64.8 / 17.8 %, cypher's reprojection "
        "5.22 % of the torso.",
    )
    physics_rounds: int = Field(
        1, ge=1, le=5, description="Centroidal fit and re-fit, this many times (each from the last re-fit)."
    )
    physics_target_sigma_m: float = Field(
        0.01,
        gt=0.0,
        description="The re-fit's pull of the body's centre of mass to the centroidal fit's, m (each axis).",
    )
    min_landmarks: int = Field(
        8,
        ge=1,
        le=23,
        description="A frame with fewer landmarks seen is marked weak (status 1): its pose comes "
        "from its neighbours, the pins and the priors, not from the image.",
    )
    camera_hfov_deg: float = Field(
        65.0,
        gt=10.0,
        lt=150.0,
        description="Horizontal field of view assumed when the wall mapping does not fix "
        "the focal length (as the contacts stage's camera_hfov_deg: a phone's main camera).",
    )
