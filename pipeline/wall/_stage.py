"""The ``wall`` stage kernel: per-frame image -> wall mapping into ``wall.json`` + ``mapping.npz``.

``mapping.npz`` (N frames, no pickles):
    wall_H_image (N, 3, 3) float64: pixels (x, y) -> wall-plane (u, v) m; NaN where unmapped.
    mapped (N,) bool; reprojection_error_px (N,) float: RMS of the references at the frame's
    anchor (NaN for the fallback); inliers (N,) int; anchor_frame (N,) int (-1: none);
    tracking_rmse_px (N,) float; timestamps_s (N,) float; tilt_deg () float; approximate () bool.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path

import cv2
import numpy as np
from threadpoolctl import threadpool_limits

from pipeline.body._config import ClimberConfig
from pipeline.cache import Artefact
from pipeline.errors import ConfigError, EstimationError
from pipeline.pose2d import load_pose2d
from pipeline.progress import track
from pipeline.video import iter_frames, load_video
from pipeline.video._probe import VideoInfo
from pipeline.wall._body_scale import body_scale, reference_lengths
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


@contextmanager
def _single_threaded() -> Iterator[None]:
    # One thread for BLAS and OpenCV over the whole planar stage (scan and solve), so that the
    # mapping cannot depend on how parallel reductions or keypoint lists are split between threads.
    # On the synthetic clips 1 or 2 threads gave bit-identical mappings (2-core machine): the
    # run-to-run spread seen before (pan 1.1-3.1 cm) came from the test clips themselves, which x264
    # encoded differently from run to run (see :func:`pipeline.synth.write_mp4`).
    previous = cv2.getNumThreads()
    cv2.setNumThreads(1)
    try:
        with threadpool_limits(limits=1):
            yield
    finally:
        cv2.setNumThreads(previous)


def run_stage(config: WallConfig, climber: ClimberConfig, *, inputs: Mapping[str, Artefact], out: Path) -> None:
    """Map every frame of ``inputs["video"]`` onto the wall; write ``out/wall.json`` and ``out/mapping.npz``.

    ``type: fronto_parallel`` without ``fronto_parallel.climber_height_px`` takes its scale from the
    climber's 2D pose in ``inputs["pose2d"]`` (segment lengths vs the body model's; see ``_body_scale``).
    ``type: sfm`` reconstructs the wall from ``sfm.photos`` (or the clip's frames) and registers the clip
    to it (see :func:`pipeline.wall.run_sfm` for its files).

    Raises
    ------
    EstimationError
        When no frame at all can be mapped (bad references): the message says which and why.
    ConfigError
        Fronto-parallel fallback with neither ``climber_height_px`` nor a usable pose.
    ExtraNotInstalledError
        ``type: sfm`` without the SfM extra (pycolmap, open3d: ``pip install 'climbtime[sfm]'``).
    """
    info = load_video(inputs["video"])
    if config.type == "sfm":
        clip = Path(info.source_path)
        run_sfm(config.sfm.photos or clip, out, config.sfm, clip=clip)
        return
    refs = point_references(config, info.timestamps_s, (info.width, info.height))
    with _single_threaded():
        refs, track = _scan(config, info, refs)
    # the pose is read after the scan: a run side by side scans the video while pose2d is still computing
    scale = _fronto_scale(config, climber, inputs) if config.type == "fronto_parallel" else None
    with _single_threaded():
        mapping = _solve(config, info, refs, track, scale)
    if not mapping.mapped.any():
        raise EstimationError(f"wall: no frame could be mapped: {mapping.reason[0]}; check wall.yaml references")
    write_artefact(out, config, info, mapping, refs, track, scale=scale)


def _scan(config: WallConfig, info: VideoInfo, refs: Correspondences) -> tuple[Correspondences, Track | None]:
    """One decoding pass: detect markers and/or track features, only when needed."""
    detectors = _detectors(config)
    moving = config.tracking.camera == "moving"
    if not detectors and not moving:
        return refs, None
    chain = ChainBuilder(config.tracking, info.frames)
    refs = {t: (px.copy(), uv.copy()) for t, (px, uv) in refs.items()}
    for t, _, image in track(iter_frames(info), total=info.frames, description="wall: frames"):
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
    config: WallConfig, info: VideoInfo, refs: Correspondences, track: Track | None, scale: dict | None
) -> FrameMapping:
    opts = {"ransac_px": config.tracking.ransac_px, "max_rmse_px": config.tracking.max_reprojection_px}
    if scale is not None:
        H = fronto_parallel_homography(info.width, info.height, scale["metres_per_px"])
        frame, fit = config.fronto_parallel.frame, HomographyFit(True, "", H, float("nan"), np.zeros(0, bool))
        return (
            solve_moving(track, {frame: fit})
            if track is not None
            else solve_constant(info.frames, fit, frame, reason="")
        )
    if track is None:
        return solve_static(info.frames, refs, **opts)
    size = (info.width, info.height)
    return solve_moving(track, fit_anchors(refs, **opts), refs, size=size, smoothing=config.tracking.smoothing)


def _fronto_scale(config: WallConfig, climber: ClimberConfig, inputs: Mapping[str, Artefact]) -> dict:
    """Scale of the fallback (recorded in wall.json): the given ``climber_height_px``, else the 2D pose's."""
    height_px = config.fronto_parallel.climber_height_px
    if height_px is not None:
        return {"scale_source": "climber_height_px", "climber_height_px": height_px,
                "px_per_m": height_px / climber.height_m, "metres_per_px": climber.height_m / height_px}  # fmt: skip
    hint = (
        "give fronto_parallel.climber_height_px in wall.yaml (the climber's standing height in pixels; read it "
        "off `climbtime wall frame VIDEO --at T`), or give references"
    )
    if "pose2d" not in inputs:
        raise ConfigError(f"wall.yaml: type fronto_parallel without a pose2d artefact to take the scale from: {hint}")
    scale = body_scale(_pose_landmarks(inputs["pose2d"]), reference_lengths(climber))
    if not scale:
        raise ConfigError(f"wall.yaml: type fronto_parallel: no scale from the 2D pose ({scale.reason}): {hint}")
    return {"scale_source": "pose", "climber_height_px": scale.px_per_m * climber.height_m,
            "px_per_m": scale.px_per_m, "metres_per_px": 1.0 / scale.px_per_m, "frames_used": scale.frames_used,
            "per_segment_px_per_m": scale.per_segment}  # fmt: skip


def _pose_landmarks(artefact: Artefact) -> np.ndarray:
    """(N, 33, 3) landmarks of the detected frames (NaN elsewhere)."""
    pose = load_pose2d(artefact)
    landmarks = pose.landmarks.astype(float).copy()
    landmarks[~pose.detected.astype(bool)] = np.nan
    return landmarks
