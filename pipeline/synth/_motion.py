"""The climber's motion q(t) sampled at the frame times, and its exact contacts.

``source: test`` is a scripted test motion around the body model's default pose (it climbs the
wall slowly, sways and flexes elbows and knees; no limb is on a hold). ``source: route`` climbs a
route's contact sets through ``pipeline.keyposes`` / ``pipeline.trajectory`` (see ``_route_motion``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipeline.body import LIMBS, BodyModel, default_pose, pose_from_rotations
from pipeline.synth._scene import Scene
from pipeline.synth._surface import WallSurface

__all__ = ["ContactInterval", "Motion", "frame_times", "test_motion"]


@dataclass(frozen=True)
class ContactInterval:
    """One contact set held still: its index in the route, hold per limb, exact start/end times (s)."""

    index: int
    holds: tuple[str | None, ...]
    t_start: float
    t_end: float


@dataclass(frozen=True)
class Motion:
    """q(t) at the frame times and the contacts.

    Attributes
    ----------
    t : ndarray, shape (N,)
        Frame times, s.
    q : ndarray, shape (N, nq)
        Body configuration per frame (pinocchio layout, see ``pipeline/body/README.md``).
    contact_hold : ndarray, shape (N, 4), str
        Hold id each limb (RF, LF, RH, LH) touches at each frame, '' when free.
    intervals : tuple[ContactInterval, ...]
        The contact sets, with the exact times they are held still.
    kind : str
        "test" or "route".
    """

    t: np.ndarray
    q: np.ndarray
    contact_hold: np.ndarray
    intervals: tuple[ContactInterval, ...]
    kind: str


def frame_times(duration_s: float, fps: int) -> np.ndarray:
    """Frame times ``k / fps`` for k = 0 .. round(duration * fps) - 1, s."""
    n = max(1, round(duration_s * fps))
    return np.arange(n) / fps


def test_motion(scene: Scene, body: BodyModel, surface: WallSurface) -> Motion:
    """A scripted test motion (not a climb): the default pose, parallel to the wall, moving.

    The root starts at ``motion.root_uv_m``, 0.35 m out from the wall, rises at
    ``climb_speed_m_s`` and sways sideways; elbows and knees flex periodically; the whole body is
    tilted like a planar wall. No limb is in contact (``contact_hold`` is all '').
    """
    spec = scene.motion
    t = frame_times(spec.duration_s, scene.video.fps)
    base = default_pose(body)
    tilt = np.radians(scene.wall.tilt_deg) if surface.is_planar else 0.0
    q = np.stack([_test_pose(body, base, spec.root_uv_m, spec.climb_speed_m_s, tk, tilt, surface) for tk in t])
    holds = np.full((len(t), len(LIMBS)), "", dtype="<U16")
    return Motion(t, q, holds, (), "test")


def _test_pose(body, base, root_uv, speed, tk, tilt, surface: WallSurface) -> np.ndarray:
    uv = np.array([[root_uv[0] + 0.12 * np.sin(2 * np.pi * 0.4 * tk), root_uv[1] + speed * tk]])
    root = surface.to_world(uv)[0] + 0.35 * surface.normal(uv)[0]
    bend = 0.35 * np.sin(2 * np.pi * 0.7 * tk)
    rotations = {}
    for joint in ("r_elbow", "l_elbow", "r_knee", "l_knee"):
        sign = 1.0 if joint.startswith("r") else -1.0
        rotations[joint] = float(base[body.idx_q[joint]][0] + sign * bend * (0.8 if "elbow" in joint else 0.5))
    q = pose_from_rotations(body, root, {}, root_rotation=(tilt, 0.0, 0.0))
    for name, sl in body.idx_q.items():
        if name != "root":
            q[sl] = base[sl]
    for joint, angle in rotations.items():
        q[body.idx_q[joint]] = angle
    return q
