"""Writing the ``wall`` artefact: ``wall.json`` (summary, holds, per-frame quality) + ``mapping.npz``."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from pipeline.video._probe import VideoInfo
from pipeline.wall._chain import Track
from pipeline.wall._config import WallConfig
from pipeline.wall._geometry import grid_holes, plane_to_world, wall_normal
from pipeline.wall._model import FORMAT, MAPPING_NPZ, WALL_JSON
from pipeline.wall._references import Correspondences
from pipeline.wall._solve import FrameMapping

__all__ = ["write_artefact"]

_APPROX_NOTE = (
    "APPROXIMATE: no references; the wall is taken as the image plane of frame {frame}, scaled by the "
    "climber's height. Distances are rough (perspective ignored), positions are relative."
)
_POSE_NOTE = (
    " The scale comes from the 2D pose's segment lengths (see scale): foreshortening makes it a lower bound "
    "on px/m, so wall distances tend to come out too long."
)


def write_artefact(
    out: Path,
    config: WallConfig,
    info: VideoInfo,
    mapping: FrameMapping,
    refs: Correspondences,
    track: Track | None,
    *,
    scale: dict | None = None,
) -> None:
    """Write ``out/mapping.npz`` and ``out/wall.json`` (see the module docs of ``_stage``).

    ``scale``: how the fronto-parallel fallback got its scale (``scale_source``, ``px_per_m``, ...),
    written as ``wall.json``'s ``scale`` (null for other types).
    """
    approximate = config.type == "fronto_parallel"
    tilt = 0.0 if approximate else config.plane.tilt_deg
    np.savez(
        out / MAPPING_NPZ, wall_H_image=mapping.wall_H_image, mapped=mapping.mapped,
        reprojection_error_px=mapping.reprojection_error_px, inliers=mapping.inliers,
        anchor_frame=mapping.anchor_frame, tracking_rmse_px=mapping.tracking_rmse_px,
        timestamps_s=np.asarray(info.timestamps_s, float), tilt_deg=np.float64(tilt), approximate=np.bool_(approximate),
        **_track_arrays(track, info.frames),
    )  # fmt: skip
    meta = _summary(config, info, mapping, refs, approximate, tilt)
    meta["scale"] = scale
    if scale is not None and scale["scale_source"] == "pose":
        meta["note"] += _POSE_NOTE
    (out / WALL_JSON).write_text(json.dumps(meta, indent=1, allow_nan=False, default=_json_default) + "\n")


def _track_arrays(track: Track | None, n: int) -> dict[str, np.ndarray]:
    """Moving camera: image t -> its segment root's image, and the segment (identity / 0 for a static camera)."""
    if track is None:
        return {"root_H_image": np.broadcast_to(np.eye(3), (n, 3, 3)).copy(), "segment": np.zeros(n, int)}
    return {"root_H_image": track.root_H_image, "segment": track.segment}


def _summary(config, info, mapping, refs, approximate, tilt) -> dict:
    return {
        "format": FORMAT,
        "type": config.type,
        "approximate": approximate,
        "note": _APPROX_NOTE.format(frame=config.fronto_parallel.frame) if approximate else "",
        "camera": config.tracking.camera,
        "plane": {"tilt_deg": tilt, "point_W_m": [0.0, 0.0, 0.0], "normal_W": wall_normal(tilt).tolist()},
        "frames": info.frames, "width": info.width, "height": info.height,
        "mapped_frames": int(mapping.mapped.sum()),
        "unmapped_frames": np.flatnonzero(~mapping.mapped).tolist(),
        "reference_frames": sorted(refs),
        "quality": _quality(mapping),
        "holds": _holds(config, tilt),
        "per_frame": [_frame(mapping, t, info.timestamps_s[t]) for t in range(info.frames)],
    }  # fmt: skip


def _quality(mapping: FrameMapping) -> dict:
    err = mapping.reprojection_error_px[mapping.mapped]
    finite = err[np.isfinite(err)]
    quality = {
        "reprojection_error_px_median": float(np.median(finite)) if finite.size else None,
        "reprojection_error_px_max": float(finite.max()) if finite.size else None,
        "anchors": sorted({int(a) for a in mapping.anchor_frame if a >= 0}),
    }
    if mapping.smoothing:  # moving camera: how its frames were tied together (see _pose_graph)
        quality["smoothing"] = mapping.smoothing
    return quality


def _holds(config: WallConfig, tilt: float) -> list[dict]:
    if config.grid is None:
        return []
    names, uv = grid_holes(config.grid)
    xyz = plane_to_world(uv, tilt)
    return [{"name": n, "uv_m": u.tolist(), "xyz_m": x.tolist()} for n, u, x in zip(names, uv, xyz, strict=True)]


def _frame(mapping: FrameMapping, t: int, t_s: float) -> dict:
    err = mapping.reprojection_error_px[t]
    return {
        "frame": t, "t_s": t_s, "mapped": bool(mapping.mapped[t]),
        "reprojection_error_px": float(err) if np.isfinite(err) else None,
        "inliers": int(mapping.inliers[t]), "anchor_frame": int(mapping.anchor_frame[t]),
        "unmapped_reason": mapping.reason[t],
    }  # fmt: skip


def _json_default(value: object) -> object:
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError(f"not JSON serialisable: {type(value)}")
