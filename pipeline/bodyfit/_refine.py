"""The physics re-fit: the body fitted again with its centre of mass drawn to a path the contacts can
carry (``_physics.py``), so the observed motion is consistent with the centroidal dynamics under the
dynamics stage's contacts, not only with the landmarks."""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from pipeline.body import BodyModel, body_data, com
from pipeline.bodyfit._config import BodyFitConfig
from pipeline.bodyfit._fit import fit_body
from pipeline.bodyfit._physics import centroidal_fit
from pipeline.bodyfit._resample import regular_motion
from pipeline.bodyfit._terms import FitModel, FrameEvidence
from pipeline.bodyfit._torques import ForceModel
from pipeline.dynamics import (
    ContactSpec,
    DynamicsConfig,
    analysis_availability,
    availability_to_weight,
    configured_contacts,
    hook_frames,
    read_intervals,
    torque_bounds,
    torque_weights,
)
from pipeline.wall._camera import WallCameras

__all__ = ["PhysicsRefit", "physics_refit", "torque_scale"]


@dataclass(frozen=True)
class PhysicsRefit:
    """q (N, nq) the re-fitted poses; com_shift_m (N,) how far the first centroidal fit moved each
    frame's centre of mass from the kinematic fit's (NaN outside the climb proper); iterations of
    the centroidal fits, all rounds; refit_frames, torque_frames: the video frames given the re-fit's
    terms, and of those the inverse-dynamics rows (``physics_torques``, ``physics_root_rows``), in the last
    round."""

    q: np.ndarray
    com_shift_m: np.ndarray
    iterations: int
    refit_frames: int = 0
    torque_frames: int = 0


def camera_rays(cameras: WallCameras, t_frames: np.ndarray, t: np.ndarray, points: np.ndarray) -> np.ndarray:
    """(N, 3) unit rays from the camera of the video frame nearest each time ``t`` (N,) to ``points``."""
    valid = np.flatnonzero(cameras.valid)
    centres = -np.einsum("kba,kb->ka", cameras.camera_R_world[valid], cameras.camera_t_world[valid])
    frame = np.clip(np.searchsorted(t_frames, t), 0, len(t_frames) - 1)
    nearest = valid[np.abs(valid[None, :] - frame[:, None]).argmin(1)]
    rays = points - centres[np.searchsorted(valid, nearest)]
    return rays / np.linalg.norm(rays, axis=1, keepdims=True)


def physics_refit(fm: FitModel, t: np.ndarray, q: np.ndarray, evidence: list[FrameEvidence], q_start: np.ndarray,
                  climb: slice, fitted: np.ndarray, cameras: WallCameras, intervals: Path,
                  wall_normal: np.ndarray, wall_offset: float, dynamics: DynamicsConfig) -> PhysicsRefit:  # fmt: skip
    """The fit ``q`` (N, nq) at times ``t`` re-fitted with its centre of mass drawn, over the climb
    proper ``climb``, to the centroidal fit's (``_physics.centroidal_fit``) under the contacts of
    ``intervals`` (the contacts stage's CSV) as the dynamics stage models them (``dynamics``)."""
    body = fm.body
    frames = np.arange(len(t))[climb]
    shift = np.full(len(t), np.nan)
    iterations, torque_frames = 0, 0
    for _ in range(fm.config.physics_rounds):  # each round from the last one's poses: its contact points, dL/dt
        t_reg, q_reg, _ = regular_motion(body, t[climb], q[climb], fitted[climb])
        dt = float(t_reg[1] - t_reg[0])
        alpha = analysis_availability(t_reg, read_intervals(intervals), dynamics.transition_s)
        contacts = configured_contacts(alpha, dynamics, wall_normal, hook_frames(intervals, t_reg))
        rays = camera_rays(cameras, t, t_reg, com(body, body_data(body), q_reg))
        cf = centroidal_fit(body, q_reg, dt, contacts, rays, (wall_normal, wall_offset), fm.config)
        target = np.stack([np.interp(t[frames], t_reg, cf.c[:, a]) for a in range(3)], axis=1)
        nearest = np.clip(np.searchsorted(t_reg, t[frames] - 0.5 * dt), 0, len(t_reg) - 1)
        cfg = fm.config
        carried = cf.carried(cfg.physics_force_balance_sigma_n, cfg.physics_moment_sigma_nm)
        held = cfg.model_copy(update={"physics_com_sigma_m": 1e-5, "physics_depth_sigma_m": 1e-5,
                                      "physics_robust_scale": 1e6})  # fmt: skip
        as_fitted = centroidal_fit(body, q_reg, dt, contacts, rays, (wall_normal, wall_offset), held)
        need = _dilated(~as_fitted.carried(cfg.physics_force_balance_sigma_n, cfg.physics_moment_sigma_nm))
        refit, changed, torque_frames = list(evidence), np.zeros(len(t), bool), 0
        free = cfg.physics_torques and cfg.physics_torque_forces == "free"
        if free:  # the forces unknowns of the fit, costed as the QP costs them, on every frame, the root balanced
            cfg = cfg.model_copy(update={"physics_root_rows": True})
            models = force_models(contacts, dynamics, cfg)
        scale = torque_scale(body, cfg, dynamics)
        inverse = cfg.physics_torques or cfg.physics_root_rows  # rows of the inverse dynamics with the forces
        if inverse and cfg.physics_torque_frames == "carried":  # the torques of balanced frames too
            need = need | carried
        for k, c, j in zip(frames, target, nearest, strict=True):
            if free:
                refit[k] = replace(evidence[k], com_target=c, contact_forces=cf.f[j], torque_scale=scale,
                                   force_model=models[j])  # fmt: skip
                changed[k] = True
                torque_frames += 1
            elif need[j]:  # a frame the limbs in contact carry as fitted stays as it is
                rate = cf.rate[j] if cfg.physics_momentum and carried[j] else None
                forces = cf.f[j] if inverse and rate is not None else None
                if forces is not None and cfg.physics_root_rows:  # the root rows take the momentum rows' place
                    rate = None
                refit[k] = replace(evidence[k], com_target=c, momentum_rate=rate, contact_forces=forces,
                                   torque_scale=scale)  # fmt: skip
                changed[k] = True
                torque_frames += forces is not None
        q = fit_body(fm, t, refit, q_start, q_init=q, only=changed).q
        c_kin = np.stack([np.interp(t[frames], t_reg, cf.c_kin[:, a]) for a in range(3)], axis=1)
        shift[frames] = np.linalg.norm(target - c_kin, axis=1) if not iterations else shift[frames]
        iterations += cf.iterations
    return PhysicsRefit(q, shift, iterations, int(changed.sum()), torque_frames)


def force_models(contacts: ContactSpec, dynamics: DynamicsConfig, config: BodyFitConfig) -> list[ForceModel]:
    """Per regular frame, the limbs' forces costed as the dynamics' QP costs them (``physics_torque_forces``
    'free'): each limb's eq. 3.8 weight relative to a free limb's (10^4) over ``physics_torque_force_sigma_n``,
    so that a residual of 1 costs what that force at a free limb costs the QP; the feet's cones."""
    n = len(contacts.weights)
    weight = np.sqrt(contacts.weights / availability_to_weight(0.0)) / config.physics_torque_force_sigma_n
    facets = np.zeros((n, 4, contacts.n_facets, 3))
    facets[:, np.flatnonzero(contacts.unilateral)] = contacts.cone_rows(n)
    return [ForceModel(weight[k], facets[k], config.physics_cone_sigma_n) for k in range(n)]


def torque_scale(body: BodyModel, config: BodyFitConfig, dynamics: DynamicsConfig) -> np.ndarray:
    """(nv,) what the re-fit's inverse-dynamics rows multiply each generalised force by, 0 where a row is
    left out: the 6 root rows (``physics_root_rows``) over the balance sigmas (``physics_force_balance_sigma_n``,
    ``physics_moment_sigma_nm``) times ``physics_root_sigma_factor``; the joint torques (``physics_torques``)
    by ``physics_torque_weighting``: 1 / (table 3.1 bound x ``physics_torque_sigma``), or the dynamics QP's
    own torque weight over its weight of a free limb's force (eq. 3.8 at availability 0), so that a residual
    of 1 costs what ``physics_torque_force_sigma_n`` at a free limb costs the QP."""
    scale = np.zeros(body.nv)
    if config.physics_root_rows:
        sigma = np.repeat([config.physics_force_balance_sigma_n, config.physics_moment_sigma_nm], 3)
        scale[:6] = 1.0 / (config.physics_root_sigma_factor * sigma)
    if not config.physics_torques:
        return scale
    if config.physics_torque_weighting == "bounds":
        scale[6:] = 1.0 / (torque_bounds(body, dynamics.torque_limits) * config.physics_torque_sigma)
        return scale
    scheme = dynamics.torque_weighting if dynamics.torque_weighting in ("uniform", "limb") else "linear"
    w_tau = torque_weights(body, scheme, source=dynamics.torque_limits, ankles=dynamics.ankle_weights,
                           normalise=dynamics.normalise_torque_weights)  # fmt: skip
    scale[6:] = np.sqrt(w_tau / availability_to_weight(0.0)) / config.physics_torque_force_sigma_n
    return scale


def _dilated(frames: np.ndarray) -> np.ndarray:
    """(N,) bool: ``frames`` and their two neighbours each side (they share their second differences)."""
    inner = frames.copy()
    inner[[0, -1]] = False
    return np.convolve(inner, np.ones(5), mode="same") > 0
