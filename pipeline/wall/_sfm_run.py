"""``climbtime wall sfm``: reconstruct a non-planar wall and write its model (``wall.json``, PLY, cameras)."""

from __future__ import annotations

import json
import tempfile
from pathlib import Path

import cv2
import numpy as np

from pipeline.video import iter_frames, probe_video
from pipeline.wall._config import SfmConfig
from pipeline.wall._model import FORMAT, MAPPING_NPZ, WALL_JSON
from pipeline.wall._sfm import Reconstruction, fit_planes, orient_to_wall, reconstruct
from pipeline.wall._sfm_extra import require_sfm, sfm_module
from pipeline.wall._sfm_holds import Hold, detect_holds
from pipeline.wall._sfm_register import register_clip

__all__ = ["CAMERAS_NPZ", "POINTS_PLY", "run_sfm"]

POINTS_PLY, CAMERAS_NPZ = "points.ply", "cameras.npz"


def run_sfm(source: Path, out: Path, config: SfmConfig, *, clip: Path | None = None, stride: int = 1) -> dict:
    """Reconstruct the wall seen in ``source`` (photo folder or video) into ``out``; returns the wall.json dict.

    Writes ``out/wall.json`` (type "sfm": planes, holds with normals, scale flag), ``out/points.ply``
    (the cloud in W, coloured) and ``out/cameras.npz`` (names (N,), world_T_camera (N, 4, 4), K (N, 3, 3)).
    With ``clip``, its frames (every ``config.clip_stride``-th) are registered to the model and ``out/mapping.npz``
    holds world_T_camera (N, 4, 4) W (NaN: unregistered), camera_params (N, 5) COLMAP RADIAL
    [f, cx, cy, k1, k2], mapped (N,) bool, inliers (N,) int.

    Raises
    ------
    ExtraNotInstalledError
        (exit code 6) Without the SfM extra (``pip install 'climbtime[sfm]'``), before anything is written.
    """
    require_sfm()  # before any folder or file is made
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="climbtime-sfm-") as work:
        meta = _reconstruct_into(Path(source), out, Path(work), config, clip)
    (out / WALL_JSON).write_text(json.dumps(meta, indent=1) + "\n")
    return meta


def _reconstruct_into(source: Path, out: Path, work: Path, config: SfmConfig, clip: Path | None) -> dict:
    known = None if config.known_distance is None else tuple(config.known_distance.model_dump().values())
    rec = reconstruct(Path(source), work, max_features=config.max_features,
                      every_n_frames=config.every_n_frames, known_distance=known)  # fmt: skip
    plane_opts = {"max_planes": config.max_planes, "distance_m": config.plane_distance_m}
    rec = orient_to_wall(rec, fit_planes(rec.points_W, **plane_opts), known)
    planes = fit_planes(rec.points_W, **plane_opts)
    photos = Path(source) if Path(source).is_dir() else work / "frames"
    holds = detect_holds(rec, photos, planes, min_views=config.hold_min_views)
    _write_cloud(out / POINTS_PLY, rec)
    _write_cameras(out / CAMERAS_NPZ, rec)
    meta = _summary(rec, planes, holds)
    if clip is not None:
        info = probe_video(Path(clip))
        grey = (cv2.cvtColor(image, cv2.COLOR_BGR2GRAY) for _, _, image in iter_frames(info))
        options = {"max_features": config.max_features, "stride": config.clip_stride, "hfov_deg": config.clip_hfov_deg}
        reg = register_clip(rec, work / "database.db", grey, **options)
        np.savez(out / MAPPING_NPZ, world_T_camera=reg.world_T_camera, camera_params=reg.camera_params,
                 mapped=reg.registered, inliers=reg.inliers, size=np.array(reg.size),
                 approximate=np.bool_(not rec.scale_known), timestamps_s=np.asarray(info.timestamps_s))  # fmt: skip
        meta["clip"] = {"file": MAPPING_NPZ, "frames": len(reg.registered), "registered": int(reg.registered.sum())}
    return meta


def _write_cloud(path: Path, rec: Reconstruction) -> None:
    o3d = sfm_module("open3d")
    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(rec.points_W))
    cloud.colors = o3d.utility.Vector3dVector(rec.colours / 255.0)
    o3d.io.write_point_cloud(str(path), cloud, write_ascii=False)


def _write_cameras(path: Path, rec: Reconstruction) -> None:
    names = sorted(rec.world_T_camera)
    np.savez(path, names=np.array(names), world_T_camera=np.stack([rec.world_T_camera[n] for n in names]),
             K=np.stack([rec.K[n] for n in names]))  # fmt: skip


def _summary(rec: Reconstruction, planes: list, holds: list[Hold]) -> dict:
    return {
        "format": FORMAT,
        "type": "sfm",
        "approximate": not rec.scale_known,
        "note": "" if rec.scale_known else "scale unknown: give sfm.known_distance; lengths are in COLMAP units",
        "planes": [{"normal_W": p.normal.tolist(), "offset_m": p.offset, "inliers": p.inliers} for p in planes],
        "holds": [
            {
                "name": f"h{k}",
                "xyz_m": h.centre_W.tolist(),
                "normal_W": h.normal_W.tolist(),
                "protrusion_m": h.protrusion_m,
                "views": h.views,
            }
            for k, h in enumerate(holds)
        ],
        "points": {"file": POINTS_PLY, "count": len(rec.points_W)},
        "cameras": {"file": CAMERAS_NPZ, "count": len(rec.world_T_camera)},
    }
