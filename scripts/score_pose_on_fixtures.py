"""Detection rate of the pose2d stage (BlazePose) on the synthetic fixture clips, against their truth.

For every ``fixtures/scenes/<name>/clip.mp4`` the clip is tracked with the default ``Pose2dConfig``
and each frame's four limb end points (RF, LF, RH, LH) are compared, in pixels, with the truth:

- ``contact``: the body model's contact points (toe tip on the sole, mid-fingers), ``contacts_px``;
- ``matched``: the same end points as pose2d defines them (feet: middle of heel and toe tip; hands:
  the contact point), projected from the truth's 3D points with the truth's cameras.

A frame counts as found when all four limbs are within ``--px`` (10) pixels. ``*_lr_free`` also
accepts the climber's left/right swapped as a whole (a pose model seeing a back may swap sides).
``all_limbs_visible``: share of frames where no limb end point is hidden behind another body part.
Prints one JSON object. Usage: .venv/bin/python scripts/score_pose_on_fixtures.py [--px 10] [NAME ...]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from pipeline.pose2d import Pose2dConfig, limb_points, load_models, track_clip
from pipeline.synth import Camera, project
from pipeline.video import probe_video

SCENES = Path(__file__).resolve().parents[1] / "fixtures" / "scenes"
SWAP = [1, 0, 3, 2]  # RF<->LF, RH<->LH


def matched_truth(truth) -> np.ndarray:
    """(N, 4, 2) px: feet = mid heel-toe, hands = contact point, projected with the truth's cameras."""
    names = list(json.loads((truth["_folder"] / "truth.json").read_text())["landmarks"])
    heels = truth["landmarks_W"][:, [names.index("r_heel"), names.index("l_heel")]]
    pts = truth["contacts_W"].copy()
    pts[:, :2] = (pts[:, :2] + heels) / 2
    out = []
    for k in range(len(pts)):
        cam = Camera(truth["K"], truth["camera_R_world"][k], truth["camera_t_world"][k], truth["dist"], (0, 0))
        out.append(project(cam, pts[k]))
    return np.array(out)


def _rates(pred: np.ndarray, ref: np.ndarray, px: float) -> dict[str, float]:
    err = np.linalg.norm(pred - ref, axis=2)
    err_sw = np.linalg.norm(pred[:, SWAP] - ref, axis=2)
    ok = np.all(err <= px, axis=1)
    ok_sw = ok | np.all(err_sw <= px, axis=1)
    limb = np.nanmedian(np.where(np.isfinite(err), err, np.nan), axis=0)
    return {"rate": round(float(ok.mean()), 3), "rate_lr_free": round(float(ok_sw.mean()), 3),
            "median_err_px_per_limb": [round(float(e), 1) for e in limb]}  # fmt: skip


def score(name: str, models, px: float) -> dict:
    folder = SCENES / name
    truth = dict(np.load(folder / "truth.npz", allow_pickle=False))
    truth["_folder"] = folder
    poses = track_clip(probe_video(folder / "clip.mp4"), Pose2dConfig(), models)
    landmarks = np.array([p.landmarks for p in poses], float).reshape(-1, 33, 3)
    pred = limb_points(landmarks)[..., :2]
    detected = np.array([p.detected for p in poses], bool)
    return {
        "frames": len(poses),
        "detected": round(float(detected.mean()), 3),
        "contact": _rates(pred, truth["contacts_px"], px),
        "matched": _rates(pred, matched_truth(truth), px),
        "all_limbs_visible": round(float(truth["contacts_visible"].all(axis=1).mean()), 3),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("names", nargs="*")
    parser.add_argument("--px", type=float, default=10.0)
    args = parser.parse_args()
    names = args.names or sorted(p.stem for p in SCENES.glob("*.yaml"))
    models = load_models(Pose2dConfig().threads)
    print(json.dumps({"px": args.px, "clips": {n: score(n, models, args.px) for n in names}}))


if __name__ == "__main__":
    main()
