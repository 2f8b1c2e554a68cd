"""Compare pose2d with the exact ground truth of a rendered synthetic scene; prints one JSON object.

Usage::

    python scripts/eval_pose2d_synth.py fixtures/scenes/static_vertical [more scene folders...]

Each folder holds ``clip.mp4`` and ``truth.npz`` (written by the synthetic-world renderer).
Errors are pixel distances, over frames where pose2d detected the climber and the truth point is
inside the image: joints (BlazePose shoulders, elbows, wrists, hips, knees, ankles, heels vs the
truth's joint centres) and limb end points (pose2d's RF, LF, RH, LH vs the truth's contact
points: toe tips on the sole and mid fingers, so feet differ by construction: pose2d's foot point
is mid-sole). ``person_height_px`` (median head-top to heel span) puts the errors in scale.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from pipeline.pose2d import Pose2dConfig, limb_points, pose_arrays, track_clip
from pipeline.video import probe_video

# BlazePose landmark index -> truth landmark name.
JOINTS = {11: "l_shoulder", 12: "r_shoulder", 13: "l_elbow", 14: "r_elbow", 15: "l_wrist", 16: "r_wrist",
          23: "l_hip", 24: "r_hip", 25: "l_knee", 26: "r_knee", 27: "l_ankle", 28: "r_ankle",
          29: "l_heel", 30: "r_heel"}  # fmt: skip


def _stats(err: np.ndarray) -> dict[str, float]:
    err = err[np.isfinite(err)]
    if err.size == 0:
        return {"median": float("nan"), "p90": float("nan"), "n": 0}
    return {"median": float(np.median(err)), "p90": float(np.percentile(err, 90)), "n": int(err.size)}


def evaluate(scene: Path) -> dict:
    """pose2d vs truth on one scene folder."""
    info = probe_video(scene / "clip.mp4")
    cfg = Pose2dConfig()
    arrays = pose_arrays(track_clip(info, cfg), info, cfg)
    truth = np.load(scene / "truth.npz", allow_pickle=False)
    names = json.loads((scene / "truth.json").read_text())["landmarks"]
    n = min(len(arrays["t"]), len(truth["t"]))
    det = arrays["detected"][:n]
    lm, gt = arrays["landmarks"][:n], truth["landmarks_px"][:n]
    inside = lambda p: (p[..., 0] >= 0) & (p[..., 0] < info.width) & (p[..., 1] >= 0) & (p[..., 1] < info.height)  # noqa: E731
    joint_err = {}
    for k, name in JOINTS.items():
        g = gt[:, names.index(name)]
        e = np.linalg.norm(lm[:, k, :2] - g, axis=-1)
        joint_err[name] = _stats(np.where(det & inside(g), e, np.nan))
    limbs, gl = limb_points(lm), truth["contacts_px"][:n]
    limb_err = {}
    for j, name in enumerate(("RF", "LF", "RH", "LH")):
        e = np.linalg.norm(limbs[:, j, :2] - gl[:, j], axis=-1)
        limb_err[name] = _stats(np.where(det & inside(gl[:, j]), e, np.nan))
    span = np.linalg.norm(gt[:, names.index("head_top")] - gt[:, names.index("r_heel")], axis=-1)
    all_joints = np.concatenate([[v["median"]] for v in joint_err.values()])
    return {
        "frames": n,
        "detection_rate": float(det.mean()),
        "person_height_px": float(np.median(span)),
        "joint_median_of_medians_px": float(np.nanmedian(all_joints)),
        "joints_px": joint_err,
        "limbs_px": limb_err,
    }


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("scenes", nargs="+", type=Path, help="rendered scene folders (clip.mp4 + truth)")
    print(json.dumps({s.name: evaluate(s) for s in p.parse_args().scenes}, indent=1))


if __name__ == "__main__":
    main()
