"""Benchmark the video front end (decode + pose2d + mapping + contacts) on a 1080p clip; prints one JSON object.

Without ``--clip`` a 1080x1920 (portrait 1080p) H.264 clip is synthesised once into /tmp by
upscaling the first frames of ``../shared/data/clips/moonboard_bluebird.mp4`` with PyAV.

The frames reach the models as in the pose2d stage (``pipeline.pose2d.pose_frames``):
decoded, converted to BGR and rotated upright ahead in a producer thread (``decode_budget``:
with 2 threads, one decodes while the models run on the other on 1 onnxruntime thread), not
copied when no rotation is needed.

Printed: ``fps`` (frames per second through all four parts together), ``width``, ``height``,
``frames``, ``threads``, ``stages_ms_per_frame`` (``decode``: time the main thread waits for
the next decoded frame, i.e. the decoding that the overlap did not hide; ``pose2d``: tracking,
i.e. crop + landmark model every frame + detector when lost; ``mapping``: limb points onto the
wall with each frame's homography (``pipeline.contacts.map_limbs``); ``contacts``:
``detect_contacts`` on the whole clip (features, the contact model decoded by Viterbi), per frame;
``tracking``: the limbs' image flow (``pipeline.contacts.limb_flow_speeds``: a decoding pass over
the clip, optical flow of the four limb patches from each frame to the next), per frame;
``holds_image``: the holds seen in the video (``pipeline.contacts.holds_seen``: a second such
pass, for the frames the holds' patches need, and the rectified patches), per frame; ``total``;
``decode_producer``: the producer
thread's own time per frame (decoding + conversion), which runs *at the same time* as pose2d,
so the parts no longer add up to ``total`` when it is non-zero), ``budget`` (model threads,
decode threads, prefetch depth), ``cpu_ms_per_frame`` (process CPU time, all
threads: what the front end costs on shared cores), ``models_ms_per_call`` (detector and
landmark model on the budget's model threads, median and minimum over frames, warm),
``detected_rate``, ``redetections``, ``contact_sets`` and ``load_1min`` (``os.getloadavg``
before the run: other processes share the cores).

The wall mapping is the MoonBoard fixture's (``fixtures/walls/moonboard_bluebird.yaml``) with its
reference pixels scaled to the 1080p clip: a real homography per frame, as the wall stage writes.

Before commit acf9e52 the front end decoded on the calling thread (``decode`` was the whole
decoding + conversion + copy) and ran the models on 2 spinning onnxruntime threads; to measure
it, run this script from ``git archive c58a9ca pipeline scripts fixtures/walls`` unpacked
elsewhere, with ``PYTHONPATH`` set to that folder.

Usage::

    python scripts/bench_video.py [--clip PATH] [--frames 300] [--threads 2]
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import time
from collections.abc import Iterator
from fractions import Fraction
from pathlib import Path

import av
import cv2
import numpy as np

from pipeline.config import load_yaml
from pipeline.contacts import ContactsConfig, detect_contacts, holds_seen, limb_flow_speeds
from pipeline.pose2d import (
    Pose2dConfig,
    TrackState,
    decode_budget,
    detect_people,
    estimate_landmarks,
    load_models,
    track_step,
)
from pipeline.pose2d._geometry import roi_from_points
from pipeline.pose2d._limbs import joint_points, limb_points
from pipeline.video import frame_reader, iter_frames, prefetch, probe_video
from pipeline.wall import WallConfig, WallModel, fit_homography, hole_uv

SOURCE = Path("../shared/data/clips/moonboard_bluebird.mp4")
WALL = Path(__file__).resolve().parents[1] / "fixtures" / "walls" / "moonboard_bluebird.yaml"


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


def moonboard_wall(info, source_width: int = 360) -> WallModel:
    """The MoonBoard fixture's homography for a clip upscaled from ``source_width``, every frame."""
    config, k = load_yaml(WALL, WallConfig), info.width / source_width
    uv = np.array([hole_uv(config.grid, p.hole) + p.offset_uv_m for p in config.references.points])
    px = np.array([next(iter(p.pixels.values())) for p in config.references.points]) * k + (k - 1) / 2
    fit = fit_homography(px, uv)
    n = info.frames
    homographies = np.repeat(fit.H[None], n, 0)
    return WallModel("planar", False, config.plane.tilt_deg, homographies, np.ones(n, bool), np.zeros(n),
                     np.zeros(n, int), np.asarray(info.timestamps_s, float), {})  # fmt: skip


class _Timed:
    """Wrap an iterator, adding up the wall time its ``next`` takes (in whichever thread runs it)."""

    def __init__(self, items: Iterator) -> None:
        self.items, self.seconds = items, 0.0

    def __iter__(self) -> Iterator:
        while True:
            t0 = time.perf_counter()
            item = next(self.items, None)
            self.seconds += time.perf_counter() - t0
            if item is None:
                return
            yield item


def _cpu_s() -> float:
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime


def front_end(models, info, cfg: Pose2dConfig, wall: WallModel) -> dict:
    """One pass of decode + pose2d + mapping over the clip, then contacts, timing each part per frame.

    The frames come as ``pose_frames`` makes them, with the producer's own time measured inside.
    """
    state, decode, pose, mapping, hits, redet = TrackState(), 0.0, 0.0, 0.0, 0, 0
    times, limbs, xyz, marks, joints, joints_xyz = [], [], [], [], [], []
    budget = decode_budget(cfg.threads)
    producer = _Timed(iter_frames(info, threads=budget["decode_threads"], copy=False))
    frames = prefetch(iter(producer), budget["prefetch"]) if budget["prefetch"] else iter(producer)
    t_start, cpu_start = time.perf_counter(), _cpu_s()
    while True:
        t0 = time.perf_counter()
        item = next(frames, None)
        t1 = time.perf_counter()
        if item is None:
            break
        p = track_step(models, item[2], item[1], state, cfg)
        t2 = time.perf_counter()
        limbs.append(limb_points(p.landmarks))
        marks.append(p.landmarks)
        xyz.append(wall.map_points(item[0], limbs[-1][:, :2]).xyz)  # as map_limbs does, frame by frame
        joints.append(joint_points(p.landmarks))  # the contact model's joint_speed feature
        joints_xyz.append(wall.map_points(item[0], joints[-1][:, :2]).xyz)
        times.append(item[1])
        t3 = time.perf_counter()
        decode, pose, mapping = decode + t1 - t0, pose + t2 - t1, mapping + t3 - t2
        hits, redet = hits + p.detected, redet + p.redetected
    t4 = time.perf_counter()
    t_all, limbs_px = np.array(times), np.array(limbs)
    flow = limb_flow_speeds(frame_reader(info, prefetch=3, threads=1, copy=False)(range(len(t_all))), t_all,
                            wall.wall_H_image, limbs_px, (info.width, info.height))  # fmt: skip
    t5 = time.perf_counter()
    found = detect_contacts(t_all, np.array(xyz), limbs_px[:, :, 2], ContactsConfig(), joints=np.array(joints_xyz),
                            flow_speed=flow)  # fmt: skip
    t5b = time.perf_counter()
    found = holds_seen(found, wall, np.array(marks), (info.width, info.height), info, ContactsConfig())
    t6 = time.perf_counter()
    tracking, contacts, holds_image = t5 - t4, t5b - t5, t6 - t5b
    total, cpu = t6 - t_start, _cpu_s() - cpu_start
    n, overlapped = info.frames, producer.seconds if budget["prefetch"] else 0.0
    return {
        "fps": n / total,
        "stages_ms_per_frame": {"decode": 1e3 * decode / n, "pose2d": 1e3 * pose / n, "mapping": 1e3 * mapping / n,
                                "contacts": 1e3 * contacts / n, "tracking": 1e3 * tracking / n,
                                "holds_image": 1e3 * holds_image / n,
                                "total": 1e3 * total / n,
                                "decode_producer": 1e3 * overlapped / n},
        "budget": budget,
        "cpu_ms_per_frame": 1e3 * cpu / n,
        "detected_rate": hits / n,
        "redetections": redet,
        "contact_sets": len(found.sets),
    }  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--clip", type=Path, default=None)
    ap.add_argument("--frames", type=int, default=300, help="frames of the synthesised clip")
    ap.add_argument("--threads", type=int, default=2)
    args = ap.parse_args()
    clip = args.clip or synthesise_1080p(SOURCE, Path(f"/tmp/climbtime_bench_1080p_{args.frames}.mp4"), args.frames)
    info, cfg = probe_video(clip), Pose2dConfig(threads=args.threads)
    models = load_models(decode_budget(cfg.threads)["model_threads"])
    result = {"clip": str(clip), "width": info.width, "height": info.height, "frames": info.frames}
    result |= {"threads": cfg.threads, "load_1min": os.getloadavg()[0]}
    result |= front_end(models, info, cfg, moonboard_wall(info))
    result["models_ms_per_call"] = model_timings(models, info, cfg)
    print(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
