"""Compare pose2d as it read frames before (decode, then models, in turn) with the stage now; prints one JSON object.

The reference decodes every frame to contiguous upright BGR (``iter_frames``) on the calling
thread and runs the models with 2 onnxruntime threads, as the stage did before; the stage now
(``pose_frames``) decodes ahead in a producer thread, skips the contiguous copy and runs the
models on 1 thread. Both track the climber with the same config.

Printed per clip: ``frames``, ``detected`` (reference, fast), ``detected_both``, and over frames
detected by both the landmark differences in pixels of the displayed frame, raw (model output)
and smoothed (stage output): ``max``, ``p99``, ``median``; ``max_limb_px`` for the four limb end
points; ``visibility_max_abs``. Without ``--clip``: the bench's 1080p clip (if made), the
rotated phone clip of ``../shared/data`` and the synthetic fixture clips
``fixtures/scenes/*/clip.mp4``.

Usage::

    python scripts/compare_pose_inputs.py [--clip PATH ...] [--threads 2]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from pipeline.pose2d import (
    Pose2dConfig,
    decode_budget,
    initial_state,
    limb_points,
    load_models,
    pose_frames,
    track_step,
)
from pipeline.video import iter_frames, probe_video

ROOT = Path(__file__).resolve().parents[1]
BENCH_CLIP = Path("/tmp/climbtime_bench_1080p_300.mp4")
PHONE_CLIP = ROOT / ".." / "shared" / "data" / "clips" / "gym_bouldering.mp4"  # rotated 270 deg


def _track(models, info, cfg: Pose2dConfig, frames) -> np.ndarray:
    """(N, 33, 6): smoothed [x, y, conf] then raw [x, y, conf], NaN where not detected."""
    stop = max(1, int(np.searchsorted(np.asarray(info.timestamps_s), cfg.select_window_s, side="right")))
    window = ((t, im) for k, t, im in frames(stop) if k % cfg.select_stride == 0)
    state = initial_state(models, window, cfg)
    poses = [track_step(models, im, t, state, cfg) for _, t, im in frames(None)]
    return np.array([np.concatenate([p.landmarks, p.raw], axis=1) for p in poses])


def _stats(d: np.ndarray) -> dict[str, float]:
    return {"max": float(np.max(d)), "p99": float(np.percentile(d, 99)), "median": float(np.median(d))}


def compare(clip: Path, threads: int) -> dict:
    """Track ``clip`` both ways and compare (see the module docstring)."""
    info, cfg = probe_video(clip), Pose2dConfig(threads=threads)
    ref = _track(load_models(threads), info, cfg, lambda stop: iter_frames(info, stop=stop))
    models = load_models(decode_budget(threads)["model_threads"])
    fast = _track(models, info, cfg, lambda stop: pose_frames(info, cfg, stop))
    det_ref, det_fast = ~np.isnan(ref[:, 0, 0]), ~np.isnan(fast[:, 0, 0])
    both = det_ref & det_fast
    px = lambda a, b: np.linalg.norm(a[..., :2] - b[..., :2], axis=-1)  # noqa: E731
    r, f = ref[both], fast[both]
    out = {"clip": str(clip), "frames": info.frames, "size": [info.width, info.height]}
    out |= {"detected": [int(det_ref.sum()), int(det_fast.sum())], "detected_both": int(both.sum())}
    if both.any():
        out["smoothed_px"] = _stats(px(r[..., :3], f[..., :3]))
        out["raw_px"] = _stats(px(r[..., 3:], f[..., 3:]))
        out["max_limb_px"] = float(np.max(px(limb_points(r[..., :3]), limb_points(f[..., :3]))))
        out["visibility_max_abs"] = float(np.max(np.abs(r[..., 2] - f[..., 2])))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--clip", type=Path, nargs="*", default=None)
    ap.add_argument("--threads", type=int, default=2)
    args = ap.parse_args()
    clips = args.clip or [
        c for c in [BENCH_CLIP, PHONE_CLIP, *sorted(ROOT.glob("fixtures/scenes/*/clip.mp4"))] if c.is_file()
    ]
    results = [compare(c, args.threads) for c in clips]
    print(json.dumps({"threads": args.threads, "clips": results}, indent=1))


if __name__ == "__main__":
    main()
