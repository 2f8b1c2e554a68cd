"""Benchmark the video front end (decode + pose2d) on a 1080p clip; prints one JSON object.

Without ``--clip`` a 1080x1920 (portrait 1080p) H.264 clip is synthesised once into /tmp by
upscaling the first frames of ``../shared/data/clips/moonboard_bluebird.mp4`` with PyAV.

Printed: ``fps`` (frames per second through decode + pose2d together), ``width``, ``height``,
``frames``, ``threads``, ``stages_ms_per_frame`` (``decode``: decoding + rotation to upright
BGR; ``pose2d``: tracking, i.e. landmark model every frame + detector when lost; ``total``),
``models_ms_per_call`` (detector and landmark model, median and minimum over frames, warm),
``detected_rate`` and ``redetections``. Mapping and contacts are not included yet.

Usage::

    python scripts/bench_video.py [--clip PATH] [--frames 300] [--threads 2]
"""

from __future__ import annotations

import argparse
import json
import time
from fractions import Fraction
from pathlib import Path

import av
import cv2
import numpy as np

from pipeline.pose2d import Pose2dConfig, TrackState, detect_people, estimate_landmarks, load_models, track_step
from pipeline.pose2d._geometry import roi_from_points
from pipeline.video import iter_frames, probe_video

SOURCE = Path("../shared/data/clips/moonboard_bluebird.mp4")


def synthesise_1080p(source: Path, target: Path, frames: int) -> Path:
    """Upscale the first ``frames`` frames of ``source`` to 1080x1920 H.264 (done once)."""
    if target.is_file():
        return target
    info = probe_video(source)
    tmp = target.with_suffix(".part.mp4")
    with av.open(str(tmp), "w") as out:
        stream = out.add_stream("libx264", rate=Fraction(30))
        stream.width, stream.height, stream.pix_fmt = 1080, 1920, "yuv420p"
        stream.options = {"preset": "veryfast", "crf": "20"}
        for _, _, image in iter_frames(info, stop=frames):
            big = cv2.resize(image, (1080, 1920), interpolation=cv2.INTER_CUBIC)
            out.mux(stream.encode(av.VideoFrame.from_ndarray(big, format="bgr24")))
        out.mux(stream.encode())
    tmp.rename(target)
    return target


def model_timings(models, info, cfg: Pose2dConfig, n: int = 40) -> dict[str, float]:
    """Median and minimum ms of one detector / landmark call on frames of the clip (warm).

    The minimum is the cost on an idle machine; the median includes other processes' load.
    """
    det, lm = [], []
    for _, _, image in iter_frames(info, stop=n):
        t0 = time.perf_counter()
        found = detect_people(models, image, min_score=cfg.detect_min_score, nms_iou=cfg.nms_iou)
        t1 = time.perf_counter()
        if found:
            estimate_landmarks(models, image, roi_from_points(found[0].keypoints[0], found[0].keypoints[1]))
            lm.append(time.perf_counter() - t1)
        det.append(t1 - t0)
    det, lm = 1e3 * np.array(det[3:]), 1e3 * np.array(lm[3:] or [np.nan])
    return {
        "detector_median": float(np.median(det)),
        "detector_min": float(np.min(det)),
        "landmarks_median": float(np.median(lm)),
        "landmarks_min": float(np.min(lm)),
    }


def front_end(models, info, cfg: Pose2dConfig) -> dict:
    """One pass of decode + pose2d tracking over the clip, timing each part per frame."""
    state, decode, pose, hits, redet = TrackState(), 0.0, 0.0, 0, 0
    frames = iter_frames(info)
    t_start = time.perf_counter()
    while True:
        t0 = time.perf_counter()
        item = next(frames, None)
        t1 = time.perf_counter()
        if item is None:
            break
        p = track_step(models, item[2], item[1], state, cfg)
        decode, pose = decode + t1 - t0, pose + time.perf_counter() - t1
        hits, redet = hits + p.detected, redet + p.redetected
    wall = time.perf_counter() - t_start
    n = info.frames
    return {
        "fps": n / wall,
        "stages_ms_per_frame": {"decode": 1e3 * decode / n, "pose2d": 1e3 * pose / n, "total": 1e3 * wall / n},
        "detected_rate": hits / n,
        "redetections": redet,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--clip", type=Path, default=None)
    ap.add_argument("--frames", type=int, default=300, help="frames of the synthesised clip")
    ap.add_argument("--threads", type=int, default=2)
    args = ap.parse_args()
    clip = args.clip or synthesise_1080p(SOURCE, Path(f"/tmp/climbtime_bench_1080p_{args.frames}.mp4"), args.frames)
    info, cfg = probe_video(clip), Pose2dConfig(threads=args.threads)
    models = load_models(cfg.threads)
    result = {"clip": str(clip), "width": info.width, "height": info.height, "frames": info.frames}
    result |= {"threads": cfg.threads, **front_end(models, info, cfg)}
    result["models_ms_per_call"] = model_timings(models, info, cfg)
    print(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
