"""The ``pose2d`` stage: the climber's 2D landmarks and limb end points in every frame.

Files written (pixels are in the displayed, upright frame, OpenCV convention: centre of pixel
(0, 0) at (0, 0), x right, y down; N = number of frames):

``pose2d.npz`` (no pickles)
    ``t`` (N,) float64 s, the video stage's timestamps;
    ``landmarks`` (N, 33, 3) float64 [x_px, y_px, conf], One-Euro smoothed; conf = BlazePose
    visibility (probability of being in view and not occluded); NaN x, y and conf 0 where not
    detected; landmark names in :data:`LANDMARK_NAMES`;
    ``landmarks_raw`` (N, 33, 3) the same, unsmoothed;
    ``landmark_presence`` (N, 33) float64, probability that each landmark is inside the frame;
    ``world_landmarks`` (N, 33, 3) float64, BlazePose's own 3D landmarks, m: origin between the
    hips, x right and y down along the image's axes, z away from the camera (NaN where not detected);
    ``visible`` (N, 33) bool, conf >= ``landmark_min_conf`` (False = occluded/unreliable: the
    position is the model's guess and is kept, flagged, not replaced);
    ``limbs`` (N, 4, 3) float64 [x_px, y_px, conf] end points in RF, LF, RH, LH order
    (see :mod:`pipeline.pose2d._limbs`), from the smoothed landmarks;
    ``detected`` (N,) bool; ``redetected`` (N,) bool (the person detector ran on that frame);
    ``pose_score`` (N,) float64, the landmark model's pose-presence score (0 when not detected);
    ``roi`` (N, 5) float64 [cx_px, cy_px, width_px, height_px, rotation_rad], the region the
    landmark model looked at (NaN when not detected);
    ``image_size`` (2,) int64 [width, height] of the displayed frame.
``pose2d.json``
    summary: frames, detected frames, detection rate, re-detections, frame size, how the climber
    was chosen, and the model files with their sha256.
"""

from __future__ import annotations

import json
from collections.abc import Iterator, Mapping
from pathlib import Path

import numpy as np

from pipeline.cache import Artefact
from pipeline.errors import ConfigError
from pipeline.pose2d._config import Pose2dConfig
from pipeline.pose2d._limbs import limb_points
from pipeline.pose2d._models import PoseModels, load_models, model_hashes
from pipeline.pose2d._track import FramePose, initial_state, track_step
from pipeline.progress import track
from pipeline.video import VideoInfo, iter_frames, load_video

__all__ = ["POSE2D_JSON", "POSE2D_NPZ", "decode_budget", "pose_arrays", "pose_frames", "run_stage", "track_clip"]

POSE2D_NPZ = "pose2d.npz"
POSE2D_JSON = "pose2d.json"


# Frames decoded ahead of the models when decoding has its own thread.
PREFETCH_FRAMES = 3


def decode_budget(threads: int) -> dict[str, int]:
    """How ``threads`` CPU threads are shared: ``model_threads`` (onnxruntime intra-op, on the
    calling thread), ``decode_threads`` (FFmpeg codec threads) and ``prefetch`` (frames decoded
    ahead in a producer thread; 0 = decoding and the models take turns on one thread).

    With 2 or more threads one decodes while the others run the models.

    >>> decode_budget(2)
    {'model_threads': 1, 'decode_threads': 1, 'prefetch': 3}
    """
    if not isinstance(threads, int) or threads < 1:
        raise ValueError(f'Parameter "threads" must be an int >= 1, got {threads!r}')
    prefetch = PREFETCH_FRAMES if threads >= 2 else 0
    return {"model_threads": max(1, threads - 1), "decode_threads": 1, "prefetch": prefetch}


def pose_frames(info: VideoInfo, cfg: Pose2dConfig, stop: int | None = None) -> Iterator[tuple[int, float, np.ndarray]]:
    """``(index, t_s, image)`` as the stage feeds them to the models: the frames of
    ``iter_frames`` (same pixels), decoded, converted and rotated ahead in a producer thread
    per :func:`decode_budget`, not copied when no rotation is needed."""
    budget = decode_budget(cfg.threads)
    return iter_frames(info, stop=stop, prefetch=budget["prefetch"], threads=budget["decode_threads"], copy=False)


def _window(info: VideoInfo, cfg: Pose2dConfig) -> Iterator[tuple[float, np.ndarray]]:
    stop = max(1, int(np.searchsorted(np.asarray(info.timestamps_s), cfg.select_window_s, side="right")))
    for index, t, image in pose_frames(info, cfg, stop):
        if index % cfg.select_stride == 0:
            yield t, image


def track_clip(info: VideoInfo, cfg: Pose2dConfig, models: PoseModels | None = None) -> list[FramePose]:
    """Choose the climber, then follow them through every frame of the clip (with a progress bar).

    Frames are decoded ahead in a producer thread while the models run (:func:`pose_frames`).
    """
    models = models or load_models(decode_budget(cfg.threads)["model_threads"])
    state = initial_state(models, _window(info, cfg), cfg)
    frames = track(pose_frames(info, cfg), total=info.frames, description="pose2d")
    return [track_step(models, image, t, state, cfg) for _, t, image in frames]


def pose_arrays(poses: list[FramePose], info: VideoInfo, cfg: Pose2dConfig) -> dict[str, np.ndarray]:
    """The arrays of ``pose2d.npz`` (see the module docstring) from per-frame poses."""
    landmarks = np.array([p.landmarks for p in poses], float).reshape(-1, 33, 3)
    return {
        "t": np.asarray(info.timestamps_s[: len(poses)], float),
        "landmarks": landmarks,
        "landmarks_raw": np.array([p.raw for p in poses], float).reshape(-1, 33, 3),
        "landmark_presence": np.array([p.presence for p in poses], float).reshape(-1, 33),
        "world_landmarks": np.array([p.world for p in poses], float).reshape(-1, 33, 3),
        "visible": landmarks[..., 2] >= cfg.landmark_min_conf,
        "limbs": limb_points(landmarks),
        "detected": np.array([p.detected for p in poses], bool),
        "redetected": np.array([p.redetected for p in poses], bool),
        "pose_score": np.array([p.score for p in poses], float),
        "roi": np.array([p.roi for p in poses], float).reshape(-1, 5),
        "image_size": np.array([info.width, info.height], np.int64),
    }


def _summary(arrays: dict[str, np.ndarray], cfg: Pose2dConfig) -> dict:
    n, hits = len(arrays["t"]), int(arrays["detected"].sum())
    return {
        "frames": n,
        "detected_frames": hits,
        "detection_rate": hits / n if n else 0.0,
        "redetections": int(arrays["redetected"].sum()),
        "width": int(arrays["image_size"][0]),
        "height": int(arrays["image_size"][1]),
        "climber_selection": "climber_box hint" if cfg.climber_box is not None else "automatic",
        "models": model_hashes(),
        "limb_order": ["RF", "LF", "RH", "LH"],
    }


def _check_box_in_frame(box: tuple[float, float, float, float] | None, info: VideoInfo) -> None:
    """A ``--climber-box`` must overlap the (displayed) frame, or it can pick no one."""
    if box is None:
        return
    x0, y0, x1, y1 = box
    if x1 <= 0 or y1 <= 0 or x0 >= info.width or y0 >= info.height:
        raise ConfigError(f"pose2d: --climber-box {tuple(box)} lies outside the {info.width}x{info.height} frame; "
                          "give X0,Y0,X1,Y1 in pixels of the displayed video (climbtime wall frame VIDEO --at T "
                          "--out frame.png shows a pixel grid)")  # fmt: skip


def run_stage(config: Pose2dConfig, *, inputs: Mapping[str, Artefact], out: Path) -> None:
    """Write ``out/pose2d.npz`` and ``out/pose2d.json`` for the clip of ``inputs["video"]``."""
    info = load_video(inputs["video"])
    _check_box_in_frame(config.climber_box, info)
    arrays = pose_arrays(track_clip(info, config), info, config)
    np.savez_compressed(out / POSE2D_NPZ, **arrays)
    (out / POSE2D_JSON).write_text(json.dumps(_summary(arrays, config), indent=1) + "\n")
