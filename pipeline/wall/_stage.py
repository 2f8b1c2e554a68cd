"""The ``wall`` stage kernel: per-frame image -> wall mapping into ``wall.json`` + ``mapping.npz``.

``mapping.npz`` (N frames, no pickles):
    wall_H_image (N, 3, 3) float64: pixels (x, y) -> wall-plane (u, v) m; NaN where unmapped.
    mapped (N,) bool; reprojection_error_px (N,) float: RMS of the references at the frame's
    anchor (NaN for the fallback); inliers (N,) int; anchor_frame (N,) int (-1: none);
    tracking_rmse_px (N,) float; timestamps_s (N,) float; tilt_deg () float; approximate () bool.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np
from rich.progress import track as progress

from pipeline.body._config import ClimberConfig
from pipeline.cache import Artefact
from pipeline.errors import ConfigError, EstimationError
from pipeline.video import iter_frames, load_video
from pipeline.video._probe import VideoInfo
from pipeline.wall._chain import ChainBuilder, Track
from pipeline.wall._config import WallConfig
from pipeline.wall._homography import HomographyFit
from pipeline.wall._references import CharucoDetector, Correspondences, MarkerDetector, point_references
from pipeline.wall._sfm_run import run_sfm
from pipeline.wall._solve import (
    FrameMapping,
    fit_anchors,
    fronto_parallel_homography,
    solve_constant,
    solve_moving,
    solve_static,
)
from pipeline.wall._write import write_artefact

__all__ = ["run_stage"]


def run_stage(config: WallConfig, climber: ClimberConfig, *, inputs: Mapping[str, Artefact], out: Path) -> None:
    """Map every frame of ``inputs["video"]`` onto the wall; write ``out/wall.json`` and ``out/mapping.npz``.

    ``type: sfm`` reconstructs the wall from ``sfm.photos`` (or the clip's frames) and registers the clip
    to it (see :func:`pipeline.wall.run_sfm` for its files).

    Raises
    ------
    EstimationError
        When no frame at all can be mapped (bad references): the message says which and why.
    """
    info = load_video(inputs["video"])
    if config.type == "sfm":
        clip = Path(info.source_path)
        run_sfm(config.sfm.photos or clip, out, config.sfm, clip=clip)
        return
    refs = point_references(config, info.timestamps_s)
    refs, track = _scan(config, info, refs)
    mapping = _solve(config, climber, info, refs, track)
    if not mapping.mapped.any():
        raise EstimationError(f"wall: no frame could be mapped: {mapping.reason[0]}; check wall.yaml references")
    write_artefact(out, config, info, mapping, refs, track)


def _scan(config: WallConfig, info: VideoInfo, refs: Correspondences) -> tuple[Correspondences, Track | None]:
    """One decoding pass: detect markers and/or track features, only when needed."""
    detectors = _detectors(config)
    moving = config.tracking.camera == "moving"
    if not detectors and not moving:
        return refs, None
    chain = ChainBuilder(config.tracking, info.frames)
    refs = {t: (px.copy(), uv.copy()) for t, (px, uv) in refs.items()}
    for t, _, image in progress(iter_frames(info), total=info.frames, description="wall: frames", transient=True):
        for detect in detectors:
            _add(refs, t, *detect(image))
        if moving:
            chain.push(t, image)
    return refs, chain.result() if moving else None


def _detectors(config: WallConfig) -> list:
    refs, found = config.references, []
    if refs.markers and refs.markers.items:
        found.append(MarkerDetector(refs.markers))
    if refs.charuco is not None:
        found.append(CharucoDetector(refs.charuco))
    return found


def _add(refs: Correspondences, t: int, px: np.ndarray, uv: np.ndarray) -> None:
    if len(px):
        old_px, old_uv = refs.get(t, (np.zeros((0, 2)), np.zeros((0, 2))))
        refs[t] = (np.vstack([old_px, px]), np.vstack([old_uv, uv]))


def _solve(
    config: WallConfig, climber: ClimberConfig, info: VideoInfo, refs: Correspondences, track: Track | None
) -> FrameMapping:
    opts = {"ransac_px": config.tracking.ransac_px, "max_rmse_px": config.tracking.max_reprojection_px}
    if config.type == "fronto_parallel":
        frame, fit = config.fronto_parallel.frame, _fronto_fit(config, climber, info)
        return (
            solve_moving(track, {frame: fit})
            if track is not None
            else solve_constant(info.frames, fit, frame, reason="")
        )
    if track is None:
        return solve_static(info.frames, refs, **opts)
    return solve_moving(track, fit_anchors(refs, **opts))


def _fronto_fit(config: WallConfig, climber: ClimberConfig, info: VideoInfo) -> HomographyFit:
    height_px = config.fronto_parallel.climber_height_px
    if height_px is None:
        raise ConfigError(
            "wall.yaml: type fronto_parallel needs fronto_parallel.climber_height_px (the climber's standing "
            "height in pixels; read it off `climbtime wall frame VIDEO --at T`), or give references"
        )
    H = fronto_parallel_homography(info.width, info.height, climber.height_m / height_px)
    return HomographyFit(True, "", H, float("nan"), np.zeros(0, bool))
