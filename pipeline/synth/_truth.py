"""Ground truth next to a clip: ``truth.npz`` (arrays per frame) and ``truth.json`` (tables, metadata).

The format is documented in ``fixtures/scenes/README.md``; ``TRUTH_VERSION`` changes with it.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from pipeline.body import LIMBS, body_data, com, forward_kinematics
from pipeline.synth._camera import Camera, project
from pipeline.synth._figure import Figure, landmark_names, landmarks
from pipeline.synth._holds import HoldInstance
from pipeline.synth._io import write_json, write_npz
from pipeline.synth._motion import Motion
from pipeline.synth._scene import Scene
from pipeline.synth._surface import WallSurface
from pipeline.synth._texture import panel_corners_uv

__all__ = ["TRUTH_VERSION", "camera_arrays", "truth_arrays", "wall_arrays", "write_truth"]

TRUTH_VERSION = 1
_GRID_M = 0.1


def camera_arrays(cameras: list[Camera], surface: WallSurface) -> dict[str, np.ndarray]:
    """K (3, 3), dist (5,), camera_R_world (N, 3, 3), camera_t_world (N, 3); planar: image_H_wall, wall_H_image."""
    out = {
        "K": cameras[0].K,
        "dist": cameras[0].dist,
        "camera_R_world": np.stack([c.R for c in cameras]),
        "camera_t_world": np.stack([c.t for c in cameras]),
    }
    if surface.is_planar:
        B = surface.plane_basis()
        H = np.stack([c.image_H_plane(B) for c in cameras])
        out["image_H_wall"] = H
        out["wall_H_image"] = np.stack([h / h[2, 2] for h in np.linalg.inv(H)])
    return out


def wall_arrays(surface: WallSurface, holds: list[HoldInstance]) -> dict[str, np.ndarray]:
    """Static wall truth: panel corners, holds, a 10 cm grid of surface points with normals."""
    corners = panel_corners_uv(surface.spec)
    (u0, u1), (v0, v1) = surface.spec.u_range_m, surface.spec.v_range_m
    gu, gv = np.meshgrid(np.arange(u0, u1 + 1e-9, _GRID_M), np.arange(v0, v1 + 1e-9, _GRID_M))
    grid = np.column_stack([gu.ravel(), gv.ravel()])
    return {
        "panel_corners_uv": corners,
        "panel_corners_W": surface.to_world(corners),
        "holds_W": np.array([h.point for h in holds]).reshape(-1, 3),
        "holds_uv": np.array([h.uv for h in holds]).reshape(-1, 2),
        "wall_grid_uv": grid,
        "wall_grid_W": surface.to_world(grid),
        "wall_grid_normal": surface.normal(grid),
    }


def truth_arrays(motion: Motion, figure: Figure, cameras: list[Camera], surface: WallSurface,
                 holds: list[HoldInstance]) -> dict[str, np.ndarray]:  # fmt: skip
    """Every per-frame array of ``truth.npz`` (see the README for names, shapes, units, frames)."""
    body, data = figure.body, body_data(figure.body)
    marks, contacts = [], []
    for q in motion.q:
        forward_kinematics(body, data, q)
        marks.append(landmarks(figure, data))
        contacts.append(np.stack([data.oMf[f].translation for f in body.contact_frame_ids]))
    marks, contacts = np.array(marks), np.array(contacts)
    static = wall_arrays(surface, holds)
    per_frame = {
        "landmarks_px": np.stack([project(c, m) for c, m in zip(cameras, marks, strict=True)]),
        "contacts_px": np.stack([project(c, p) for c, p in zip(cameras, contacts, strict=True)]),
        "holds_px": np.stack([project(c, static["holds_W"]) for c in cameras]),
        "panel_corners_px": np.stack([project(c, static["panel_corners_W"]) for c in cameras]),
    }
    return {
        "t": motion.t,
        "q": motion.q,
        "com_W": com(body, data, motion.q).reshape(-1, 3),
        "landmarks_W": marks,
        "contacts_W": contacts,
        "contact_hold": motion.contact_hold,
        "in_contact": motion.contact_hold != "",
        **camera_arrays(cameras, surface),
        **static,
        **per_frame,
    }


def _metadata(scene: Scene, motion: Motion, figure: Figure, holds: list[HoldInstance], n_frames: int) -> dict:
    spec = scene.wall
    return {
        "format": "climbtime-synth-truth",
        "version": TRUTH_VERSION,
        "scene": scene.name,
        "seed": scene.seed,
        "fps": scene.video.fps,
        "width": scene.video.width,
        "height": scene.video.height,
        "n_frames": n_frames,
        "limbs": list(LIMBS),
        "landmarks": list(landmark_names(figure.body)),
        "motion": motion.kind,
        "camera_motion": scene.camera.motion,
        "wall": {
            "shape": spec.shape,
            "tilt_deg": spec.tilt_deg,
            "u_range_m": list(spec.u_range_m),
            "v_range_m": list(spec.v_range_m),
            "panel_size_m": [1.22, 2.44],
            "panel_origin_uv_m": list(spec.panel_origin),
            "fold_u_m": spec.fold_u_m,
            "fold_deg": spec.fold_deg,
            "bulge": spec.bulge.model_dump(mode="json"),
            # only an asymmetric dihedral's: the other scenes' truth stays as it was rendered
            **({} if spec.fold_left_deg is None else {"fold_left_deg": spec.fold_left_deg}),
        },
        "holds": [
            {
                "id": h.id,
                "type": h.type,
                "source": h.source,
                "colour_rgb": list(h.colour),
                "point_W": [round(float(x), 9) for x in h.point],
                "uv_m": [round(float(x), 9) for x in h.uv],
            }
            for h in holds
        ],
        "contact_sets": [
            {"index": c.index, "holds": list(c.holds), "t_start": round(c.t_start, 9), "t_end": round(c.t_end, 9)}
            for c in motion.intervals
        ],
        "climber": scene.climber.model_dump(mode="json"),
    }


def write_truth(out: Path, scene: Scene, motion: Motion, figure: Figure, holds: list[HoldInstance],
                arrays: dict[str, np.ndarray]) -> None:  # fmt: skip
    """Write ``arrays`` (:func:`truth_arrays` + visibility) as ``truth.npz``, the metadata as ``truth.json``."""
    write_npz(out / "truth.npz", arrays)
    write_json(out / "truth.json", _metadata(scene, motion, figure, holds, len(motion.t)))
