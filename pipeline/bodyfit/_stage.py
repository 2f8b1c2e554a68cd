"""The ``bodyfit`` stage kernel and its loader.

Files written:

- ``bodyfit.npz`` — per video frame (N): ``t`` (N,) s, the video's timestamps; ``q`` (N, nq) the
  fitted configuration; ``status`` (N,) int8 (0 fitted to the image, 1 weak: fewer than
  ``min_landmarks`` landmarks seen, its pose comes from its neighbours and the priors, 2 no camera
  for the frame); ``landmarks_seen`` (N,) int; ``reprojection_px`` (N,) median landmark error, px;
  ``reprojection_rel`` (N,) the same over the clip's torso length in px; ``pin_error_m`` (N,) the
  worst pinned limb's distance from its hold, m (NaN: none pinned); ``penetration_m`` (N,) the
  deepest landmark behind the wall, m (0: none); ``camera_K`` (N, 3, 3), ``camera_R_world`` (N, 3, 3),
  ``camera_t_world`` (N, 3) the camera the fit saw each frame through (NaN: none);
  ``landmark_index`` (M,) the BlazePose landmarks fitted, ``landmark_offsets_m`` (M, 3) where the
  pose model marks each on this climber, from its body-model point in its body's frame (m);
  ``landmark_error_px`` (N, M) each fitted landmark's reprojection error, px (NaN: not seen);
- ``trajectory.npz`` — the observed motion for the dynamics stage: ``t``, ``q`` over the climb
  proper (the keyposes' first contact set's start to the last one's end), resampled to a regular
  step (the video's median frame step), and ``observed`` (bool, both frames around it of status 0);
- ``bodyfit.json`` — summary: frames, statuses, median and p90 errors, camera flags, solver effort,
  and ``physics`` (null when off): how far the physics re-fit's centroidal fit moved the centre of
  mass (median, p90, m), its iterations, and how many video frames got the re-fit's terms
  (``refit_frames``) and of those its joint-torque term (``torque_frames``).
"""

from __future__ import annotations

import json
import time
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from threadpoolctl import threadpool_limits

from pipeline.body import BodyModel, build_body_model
from pipeline.bodyfit._calibrate import landmark_offsets
from pipeline.bodyfit._config import BodyFitConfig
from pipeline.bodyfit._evidence import frame_evidence, torso_scale
from pipeline.bodyfit._fit import fit_body
from pipeline.bodyfit._quality import fit_quality
from pipeline.bodyfit._refine import physics_refit
from pipeline.bodyfit._resample import regular_motion
from pipeline.bodyfit._start import start_poses
from pipeline.bodyfit._terms import FitModel, make_fit_model
from pipeline.cache import Artefact
from pipeline.contacts import load_contacts
from pipeline.dynamics import DynamicsConfig
from pipeline.errors import EstimationError
from pipeline.keyposes import load_keyposes
from pipeline.pose2d import load_pose2d
from pipeline.wall import load_wall
from pipeline.wall._camera import wall_cameras

__all__ = ["BODYFIT_NPZ", "TRAJECTORY_NPZ", "BodyFitArtefact", "load_bodyfit", "run_stage"]

BODYFIT_NPZ, TRAJECTORY_NPZ = "bodyfit.npz", "trajectory.npz"


def run_stage(bodyfit: BodyFitConfig, dynamics: DynamicsConfig | None = None, *, inputs: Mapping[str, Artefact],
              out: Path) -> None:  # fmt: skip
    """Fit the body to the ``pose2d`` landmarks of every frame, with the ``wall``'s cameras and the
    ``contacts``' holds; seeded by the ``keyposes``; then (``bodyfit.physics``) again with its centre
    of mass on a path the contacts, as ``dynamics`` models them, can carry."""
    t0 = time.perf_counter()
    pose, wall, contacts = load_pose2d(inputs["pose2d"]), load_wall(inputs["wall"]), load_contacts(inputs["contacts"])
    route, keyposes = load_keyposes(inputs["keyposes"])
    body = build_body_model(route.climber)
    fm = make_fit_model(body, bodyfit)
    cameras = wall_cameras(wall, (pose.width, pose.height), bodyfit.camera_hfov_deg)
    if not cameras.valid.any():
        raise EstimationError("bodyfit: no frame of the clip has a camera (the wall stage mapped none); check the "
                              "wall references (wall.yaml) and re-run")  # fmt: skip
    pins = np.full((pose.frames, 4, 3), np.nan)
    on = contacts.hold_per_frame >= 0
    pins[on] = contacts.holds[contacts.hold_per_frame[on]]
    normal, offset = wall.normal, _wall_offset(wall)
    landmarks = pose.landmarks if bodyfit.smoothed_landmarks else pose.landmarks_raw
    evidence, seen = frame_evidence(fm, landmarks, pose.world_landmarks, cameras, pins, normal, offset,
                                    bodyfit)  # fmt: skip
    q_start = start_poses(route, keyposes.q, pose.t)
    with threadpool_limits(1):  # small dense blocks: BLAS threads only contend for the cores
        fm, offsets = _calibrated_model(fm, body, pose.t, evidence, q_start, bodyfit)
        fit = fit_body(fm, pose.t, evidence, q_start, progress=True)
        q = fit.q
        status = np.where(~cameras.valid, 2, np.where(seen < bodyfit.min_landmarks, 1, 0)).astype(np.int8)
        climb = _climb_span(route, pose.t)
        physics = None
        if bodyfit.physics:
            refit_config = bodyfit.model_copy(update={"pin_sigma_m": bodyfit.physics_pin_sigma_m})
            physics = physics_refit(make_fit_model(body, refit_config, offsets), pose.t, q, evidence, q_start, climb,
                                    status == 0, cameras, inputs["contacts"].file("intervals.csv"), normal, offset,
                                    dynamics or DynamicsConfig())  # fmt: skip
            q = physics.q
    quality = fit_quality(fm, q, evidence, torso_scale(landmarks, bodyfit.min_visibility))
    out.mkdir(parents=True, exist_ok=True)
    np.savez(out / BODYFIT_NPZ, t=pose.t, q=q, status=status, landmarks_seen=seen, camera_K=cameras.K,
             camera_R_world=cameras.camera_R_world, camera_t_world=cameras.camera_t_world,
             landmark_index=fm.landmark_index, landmark_offsets_m=offsets, **quality)  # fmt: skip
    t_reg, q_reg, observed = regular_motion(body, pose.t[climb], q[climb], status[climb] == 0)
    np.savez(out / TRAJECTORY_NPZ, t=t_reg, q=q_reg, observed=observed)
    summary = {
        "format": "climbtime.bodyfit/1", "frames": int(pose.frames),
        "status_counts": {"fitted": int((status == 0).sum()), "weak": int((status == 1).sum()),
                          "no_camera": int((status == 2).sum())},
        "camera": {"focal_px": float(np.nanmedian(cameras.K[:, 0, 0])), "approximate": cameras.approximate},
        "reprojection_rel_median": _stat(quality["reprojection_rel"][status == 0], 50),
        "reprojection_rel_p90": _stat(quality["reprojection_rel"][status == 0], 90),
        "reprojection_px_median": _stat(quality["reprojection_px"][status == 0], 50),
        "pin_error_m_median": _stat(quality["pin_error_m"], 50),
        "penetration_m_max": float(np.nanmax(quality["penetration_m"])),
        "landmark_offset_m_max": round(float(np.linalg.norm(offsets, axis=1).max()), 4),
        "physics": None if physics is None else {
            "com_shift_m_median": _stat(physics.com_shift_m, 50), "com_shift_m_p90": _stat(physics.com_shift_m, 90),
            "centroidal_iterations": physics.iterations, "refit_frames": physics.refit_frames,
            "torque_frames": physics.torque_frames},
        "solver_evaluations": int(sum(fit.nfev)), "wall_s": round(time.perf_counter() - t0, 3),
    }  # fmt: skip
    (out / "bodyfit.json").write_text(json.dumps(summary, indent=1) + "\n")


@dataclass(frozen=True)
class BodyFitArtefact:
    """A ``bodyfit`` artefact's arrays: per video frame ``t``, ``q``, ``status``, the cameras ``K``,
    ``R``, ``t_cam`` and the quality arrays (``quality``: name -> (N,), and ``landmark_error_px`` (N, M)
    per fitted landmark, ``landmark_index`` (M,) which BlazePose landmarks those are); the observed
    motion for the dynamics, ``motion_t``, ``motion_q``, ``motion_observed`` (regular steps, the climb
    proper)."""

    t: np.ndarray
    q: np.ndarray
    status: np.ndarray
    K: np.ndarray
    R: np.ndarray
    t_cam: np.ndarray
    quality: dict[str, np.ndarray]
    motion_t: np.ndarray
    motion_q: np.ndarray
    motion_observed: np.ndarray
    landmark_index: np.ndarray

    @property
    def fitted(self) -> np.ndarray:
        """(N,) bool: frames whose pose was fitted to the image (status 0)."""
        return self.status == 0


_QUALITY = (
    "landmarks_seen",
    "reprojection_px",
    "reprojection_rel",
    "pin_error_m",
    "penetration_m",
    "landmark_error_px",
)


def load_bodyfit(artefact: Artefact) -> BodyFitArtefact:
    """Read ``bodyfit.npz`` and ``trajectory.npz`` of a ``bodyfit`` artefact."""
    with np.load(artefact.file(BODYFIT_NPZ), allow_pickle=False) as z:
        fit = {k: z[k] for k in z.files}
    with np.load(artefact.file(TRAJECTORY_NPZ), allow_pickle=False) as z:
        motion = {k: z[k] for k in ("t", "q", "observed")}
    return BodyFitArtefact(
        fit["t"], fit["q"], fit["status"], fit["camera_K"], fit["camera_R_world"], fit["camera_t_world"],
        {k: fit[k] for k in _QUALITY}, motion["t"], motion["q"], motion["observed"], fit["landmark_index"],
    )  # fmt: skip


def _calibrated_model(fm: FitModel, body: BodyModel, t: np.ndarray, evidence: list, q_start: np.ndarray,
                      config: BodyFitConfig) -> tuple[FitModel, np.ndarray]:  # fmt: skip
    """The fit model with each landmark where the pose model marks it on this climber, and those
    offsets (M, 3): ``calibration_passes`` fits of every ``calibration_stride``-th frame, each followed
    by the offsets that best explain its pixels (:func:`landmark_offsets`)."""
    offsets = np.zeros((fm.n_landmarks, 3))
    frames = np.arange(0, len(t), config.calibration_stride)
    if len(frames) < 3:
        return fm, offsets
    for _ in range(config.calibration_passes):
        sub = [evidence[k] for k in frames]
        q = fit_body(fm, t[frames], sub, q_start[frames]).q
        offsets = landmark_offsets(fm, q, sub, offsets)
        fm = make_fit_model(body, config, offsets)
    return fm, offsets


def _climb_span(route, t: np.ndarray) -> slice:
    """The frames of the climb proper: from the first contact set's start to the last one's end."""
    starts = [cs.t_start for cs in route.contact_sets if cs.t_start is not None]
    ends = [cs.t_end for cs in route.contact_sets if cs.t_end is not None]
    if not starts or not ends:
        return slice(0, len(t))
    first = int(np.searchsorted(t, min(starts) - 1e-6))
    last = int(np.searchsorted(t, max(ends) + 1e-6, side="right"))
    return slice(first, max(last, first + 3))


def _wall_offset(wall) -> float:
    """``offset`` of the plane ``normal · X = offset`` the body stays in front of (SfM: the largest face)."""
    if wall.surface is not None:
        return -float(max(wall.surface.planes, key=lambda p: p.inliers).offset)  # Plane: n·X + offset = 0
    return 0.0


def _stat(x: np.ndarray, pct: float) -> float | None:
    x = x[np.isfinite(x)]
    return round(float(np.percentile(x, pct)), 5) if len(x) else None
