"""The ``contacts`` stage: pose2d limb points, mapped onto the wall, into holds and contact sets.

Files written:

- ``holds.csv`` — ``id, x, y, z, observations, name`` (wall frame, m; ids "1", "2", … from the
  lowest; on a planar wall the grip points, ``hold_protrusion_m`` out of the wall, as in route
  files; ``name``: the wall's nearest known hold within ``hold_name_radius_m``, e.g. a MoonBoard
  grid hole "F13", empty if none);
- ``contact_sets.csv`` — ``index, t_start, t_end, RF, LF, RH, LH`` (hold id; empty = no contact);
- ``intervals.csv`` — ``limb, hold, t_start, t_end, first_frame, last_frame, kind``: every contact;
  ``kind`` is ``hand``, ``foot`` or ``hook`` (a heel hook: a foot on a hold at or above the hips,
  ``_hooks.py``; the dynamics give it a cone that pulls into the wall);
- ``contacts.npz`` — ``t`` (N,) s, ``limb_xyz`` (N, 4, 3) raw mapped points, ``path`` (N, 4, 3)
  3-frame median, ``hold_per_frame`` (N, 4) int (−1 none), ``holds`` (H, 3) m, ``states`` (N, 4) int
  (the contact model's decoded state: 0 on a hold, 1 moving);
- ``contacts.json`` — summary; ``approximate`` is true when the wall mapping was the
  fronto-parallel fallback (positions then carry its scale error).
"""

from __future__ import annotations

import csv
import json
from collections.abc import Mapping
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from pipeline.body import ClimberConfig
from pipeline.cache import Artefact
from pipeline.contacts._climber import check_climber_seen, check_climber_size, climber_torso_m, torso_on_wall_m
from pipeline.contacts._config import ContactsConfig
from pipeline.contacts._detect import ContactsResult, detect_contacts
from pipeline.contacts._evaluate import name_holds
from pipeline.contacts._flow import limb_flow_speeds
from pipeline.contacts._hold_image import BUSY_MARGIN_S, holds_from_image
from pipeline.contacts._hooks import contact_kinds, hips_px
from pipeline.contacts._intervals import frame_step
from pipeline.contacts._parallax import map_off_wall
from pipeline.errors import EstimationError
from pipeline.pose2d import Pose2D, contact_points, joint_points, load_pose2d
from pipeline.video import VideoInfo, frame_reader, load_video
from pipeline.wall import WallModel, load_wall, plane_to_world, world_to_plane

__all__ = ["LIMBS", "Contacts", "LimbEvidence", "holds_seen", "limb_evidence", "load_contacts", "map_limbs",
           "run_stage"]  # fmt: skip

#: Frames decoded ahead of the optical flow, in a producer thread.
TRACK_PREFETCH = 3

LIMBS = ("RF", "LF", "RH", "LH")


def map_limbs(wall: WallModel, limbs_px: np.ndarray, *, image_size: tuple[int, int] | None = None,
              protrusion_m: float = 0.0, prior_hfov_deg: float = 65.0) -> np.ndarray:  # fmt: skip
    """Limb pixels (N, 4, ≥2) of every frame mapped onto the wall: (N, 4, 3) m, NaN if unmapped.

    With ``protrusion_m`` > 0 and the ``image_size`` (width, height) px, a planar wall's points are
    where each pixel's camera ray meets the plane ``protrusion_m`` out of the wall (the holds' grip
    points; ``_parallax.map_off_wall``); otherwise (and on SfM walls) where it meets the wall.
    """
    if protrusion_m > 0 and image_size is not None and wall.surface is None:
        return map_off_wall(wall, np.asarray(limbs_px, float), image_size, protrusion_m, prior_hfov_deg)
    return np.stack([wall.map_points(k, limbs_px[k, :, :2]).xyz for k in range(len(limbs_px))])


def run_stage(config: ContactsConfig, climber: ClimberConfig, *, inputs: Mapping[str, Artefact], out: Path) -> None:
    """Detect contacts and write the files listed in the module docstring into ``out``."""
    pose, wall = load_pose2d(inputs["pose2d"]), load_wall(inputs["wall"])
    check_climber_seen(pose.landmarks_raw, min_share=config.min_climber_share)
    if not wall.approximate:  # the fallback's scale is the climber's height: nothing to check
        check_climber_size(torso_on_wall_m(pose.landmarks_raw, wall), climber_torso_m(climber), climber.height_m)
    ev = limb_evidence(pose, wall, load_video(inputs["video"]) if "video" in inputs else None, config)
    result = detect_contacts(pose.t, ev.xyz, ev.confidence, config, joints=ev.joints, flow_speed=ev.flow_speed)
    if config.hold_from_image and wall.surface is None and "video" in inputs and len(result.holds):
        result = holds_seen(result, wall, pose.landmarks_raw, (pose.width, pose.height), load_video(inputs["video"]),
                            config)  # fmt: skip
    if not result.sets:
        raise EstimationError(
            "contacts: no contact set found (no limb was seen resting on the wall); check the pose2d detection "
            "rate in pose2d.json and that the climber is in view (--climber-box X0,Y0,X1,Y1 picks the climber)"
        )
    names = list(wall.holds)
    hold_names = name_holds(result.holds, names, np.array([wall.holds[k] for k in names]).reshape(-1, 3),
                            radius_m=config.hold_name_radius_m)  # fmt: skip
    hips = map_limbs(wall, hips_px(pose.landmarks_raw), image_size=(pose.width, pose.height),
                     protrusion_m=config.hold_protrusion_m, prior_hfov_deg=config.camera_hfov_deg)[:, 0, 1]  # fmt: skip
    kinds = contact_kinds(result.intervals, result.interval_holds, result.holds, hips)
    _write(out, result, ev.xyz, hold_names, kinds, approximate=wall.approximate)


@dataclass(frozen=True)
class LimbEvidence:
    """What the contact model sees of the limbs: contact points ``xyz`` and last joints ``joints``
    (N, 4, 3) m on the wall, the limbs' pose ``confidence`` (N, 4), their image ``flow_speed``
    (N, 4) m/s (None without a video or on an SfM wall), and the contact points in pixels ``px``."""

    xyz: np.ndarray
    joints: np.ndarray
    confidence: np.ndarray
    flow_speed: np.ndarray | None
    px: np.ndarray


def limb_evidence(pose: Pose2D, wall: WallModel, info: VideoInfo | None, config: ContactsConfig) -> LimbEvidence:
    """The limbs' evidence from a pose2d result, its wall mapping and (for the flow) the video ``info``."""
    limbs = contact_points(pose.landmarks_raw, foot_reach=config.foot_reach, hand_reach=config.hand_reach)

    def on_wall(points_px: np.ndarray) -> np.ndarray:
        return map_limbs(wall, points_px, image_size=(pose.width, pose.height), protrusion_m=config.hold_protrusion_m,
                         prior_hfov_deg=config.camera_hfov_deg)  # fmt: skip

    flow = None
    if config.flow and wall.surface is None and info is not None:
        frames = frame_reader(info, prefetch=TRACK_PREFETCH, threads=1, copy=False)(range(len(pose.t)))
        flow = limb_flow_speeds(frames, pose.t, wall.wall_H_image, limbs, (info.width, info.height),
                                radius_m=config.flow_radius_m)  # fmt: skip
    return LimbEvidence(on_wall(limbs), on_wall(joint_points(pose.landmarks_raw)), limbs[:, :, 2], flow, limbs)


def holds_seen(result: ContactsResult, wall: WallModel, landmarks_px: np.ndarray, size: tuple[int, int],
               info: VideoInfo, config: ContactsConfig) -> ContactsResult:  # fmt: skip
    """``result`` with each hold at the centre of the hold seen in the video ``info`` where one is
    found (``_hold_image``: frames in which no limb is on it and the body, BlazePose's
    ``landmarks_px`` (N, 33, ≥2) in images of ``size`` (width, height) px, is away), else where the
    limbs were; a planar wall's mapping."""
    n, dt = len(result.t), frame_step(result.t)
    busy, margin = np.zeros((n, len(result.holds)), bool), round(BUSY_MARGIN_S / dt)
    on, frames_by_limb = np.zeros_like(busy), np.zeros((len(result.holds), 4), int)
    for iv, h in zip(result.intervals, result.interval_holds, strict=True):
        busy[max(0, iv.first - margin) : iv.last + margin + 1, h] = True
        on[iv.first : iv.last + 1, h] = True
        frames_by_limb[h, iv.limb] += iv.last - iv.first + 1
    limb_of = np.where(frames_by_limb.any(axis=1), np.argmax(frames_by_limb, axis=1), -1)  # the limb most on it
    out_of_wall = config.hold_protrusion_m * wall.normal
    uv = world_to_plane(result.holds - out_of_wall, wall.tilt_deg)
    uv, _ = holds_from_image(uv, busy, frame_reader(info, copy=False), wall.wall_H_image, wall.mapped, landmarks_px,
                             size, on_m=config.hold_on_m, resting=(on, limb_of))  # fmt: skip
    return replace(result, holds=plane_to_world(uv, wall.tilt_deg) + out_of_wall)


def _write(out: Path, r: ContactsResult, xyz: np.ndarray, hold_names: list[str | None], kinds: list[str], *,
           approximate: bool) -> None:  # fmt: skip
    with open(out / "holds.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["id", "x", "y", "z", "observations", "name"])
        for h, (p, n, name) in enumerate(zip(r.holds, r.observations, hold_names, strict=True)):
            w.writerow([str(h + 1), *(f"{v:.4f}" for v in p), int(n), name or ""])
    with open(out / "contact_sets.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["index", "t_start", "t_end", *LIMBS])
        for i, s in enumerate(r.sets):
            w.writerow([i, f"{s.t_start:.4f}", f"{s.t_end:.4f}", *("" if h < 0 else str(h + 1) for h in s.holds)])
    with open(out / "intervals.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["limb", "hold", "t_start", "t_end", "first_frame", "last_frame", "kind"])
        for iv, h, kind in zip(r.intervals, r.interval_holds, kinds, strict=True):
            w.writerow([LIMBS[iv.limb], str(h + 1), f"{iv.t_start:.4f}", f"{iv.t_end:.4f}", iv.first, iv.last, kind])
    np.savez(
        out / "contacts.npz",
        t=r.t,
        limb_xyz=xyz,
        path=r.path,
        hold_per_frame=r.hold_per_frame,
        holds=r.holds,
        states=r.states,
    )
    summary = {
        "format": "climbtime.contacts/1",
        "sets": len(r.sets),
        "holds": len(r.holds),
        "contacts": len(r.intervals),
        "approximate": approximate,
    }
    (out / "contacts.json").write_text(json.dumps(summary, indent=1) + "\n")


@dataclass(frozen=True)
class Contacts:
    """The contacts artefact: its tables' paths and per-frame arrays (see module docstring)."""

    contact_sets_csv: Path
    holds_csv: Path
    intervals_csv: Path
    t: np.ndarray
    path: np.ndarray
    hold_per_frame: np.ndarray
    holds: np.ndarray
    approximate: bool


def load_contacts(artefact: Artefact) -> Contacts:
    """Load the ``contacts`` artefact."""
    meta = json.loads(artefact.file("contacts.json").read_text())
    with np.load(artefact.file("contacts.npz"), allow_pickle=False) as z:
        arrays = {k: z[k] for k in ("t", "path", "hold_per_frame", "holds")}
    return Contacts(
        artefact.file("contact_sets.csv"),
        artefact.file("holds.csv"),
        artefact.file("intervals.csv"),
        approximate=bool(meta["approximate"]),
        **arrays,
    )
