"""Accuracy of the wall stage on every truth we have; prints one JSON object.

Usage: .venv/bin/python scripts/bench_wall.py [--skip-sfm]

- synthetic_static: oblique static camera, 5 ArUco markers, a moving occluder (tests/wall helpers);
  max / median wall-plane error (cm) over a dense pixel grid on the wall.
- synthetic_pan: 10 s hand-held pan at 25 fps, references in frame 0 only; max error over the clip (cm).
- scene_static_vertical / scene_overhang: the renderer's scenes (fixtures/scenes), errors (cm) of the
  visible wall-grid points mapped with map_points.
- moonboard: held-out grid holes of the real clip re-projected with the 5 hand-typed points (px).
- sfm_dihedral: scale from a known distance between two photo spots, face normal errors (deg), holds
  within 3 cm of a true hold's axis (foot to top) after a similarity alignment on the camera centres,
  and wall points of 3 registered clip frames mapped by ray casting (cm).
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import cv2
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "wall"))

from test_moonboard import CLIP, WALL_YAML, _held_out  # noqa: E402
from test_sfm import SCENE, _axis_distance  # noqa: E402
from test_synth_scenes import SCENES, _overhang_config, _truth, _visible_grid  # noqa: E402
from wall_helpers import MARKERS, SIZE, exact_pixels, render_clip, run_wall, similarity, wall_errors_m  # noqa: E402

from pipeline.config import load_yaml  # noqa: E402
from pipeline.synth import look_at_wall, tilted_plane  # noqa: E402
from pipeline.wall import WallConfig, apply_homography, map_points  # noqa: E402


def _cm(errors_m: np.ndarray) -> dict:
    e = np.asarray(errors_m) * 100
    return {"max_cm": round(float(np.nanmax(e)), 3), "median_cm": round(float(np.nanmedian(e)), 3)}


def synthetic_static(tmp: Path) -> dict:
    camera = look_at_wall([2.6, 1.2, 3.8], yaw_deg=15, pitch_deg=8, f_px=420, size=SIZE)
    clip = render_clip(tmp / "static.mp4", [camera] * 50, seed=1, markers=MARKERS, wall_size_m=(4.0, 3.2))
    config = WallConfig(type="planar", references={"markers": {"items": [m.model_dump() for m in MARKERS]}})
    _, model = run_wall(config, clip.path, tmp / "s")
    w, h = SIZE
    grid = np.stack(np.meshgrid(np.linspace(0, w - 1, 40), np.linspace(0, h - 1, 30)), -1).reshape(-1, 2)
    truth = apply_homography(np.linalg.inv(camera.image_H_plane(tilted_plane(0.0))), grid)
    inside = np.all((truth > 0) & (truth < [4.0, 3.2]), axis=1)
    return _cm(np.linalg.norm(apply_homography(model.wall_H_image[0], grid) - truth, axis=1)[inside])


def synthetic_pan(tmp: Path) -> dict:
    n = 250
    cameras = [look_at_wall([4.0 + 0.3 * np.sin(k / 40), 1.6, 4.5], yaw_deg=22 - 44 * k / (n - 1),
                            pitch_deg=3 * np.sin(k / 30), f_px=420, size=SIZE) for k in range(n)]  # fmt: skip
    clip = render_clip(tmp / "pan.mp4", cameras, seed=2)
    uv = np.array([[1.0, 0.8], [3.0, 0.9], [1.2, 3.0], [3.2, 2.8]])
    points = [
        {"wall_uv_m": list(u), "pixels": {0: list(p)}} for u, p in zip(uv, exact_pixels(cameras[0], uv), strict=True)
    ]
    config = WallConfig(
        type="planar", references={"points": points}, tracking={"camera": "moving", "max_features": 800}
    )
    start = time.perf_counter()
    _, model = run_wall(config, clip.path, tmp / "p")
    errors = wall_errors_m(model, clip)
    return {**_cm(errors), "frames": n, "seconds": n / 25, "stage_s": round(time.perf_counter() - start, 1)}


def scenes(tmp: Path) -> dict:
    out = {}
    _, model = run_wall(
        load_yaml(ROOT / "fixtures/demo/wall.yaml", WallConfig), SCENES / "static_vertical/clip.mp4", tmp / "v"
    )
    xyz, px = _visible_grid(_truth("static_vertical"), 0, (640, 360))
    out["scene_static_vertical"] = _cm(np.linalg.norm(map_points(model, 0, px).xyz - xyz, axis=1))
    for corners in (True, False):
        _, model = run_wall(_overhang_config(corners=corners), SCENES / "overhang/clip.mp4", tmp / f"o{corners}")
        xyz, px = _visible_grid(_truth("overhang"), 0, (640, 360))
        key = "scene_overhang_" + ("corners_and_markers" if corners else "markers_only")
        out[key] = _cm(np.linalg.norm(map_points(model, 0, px).xyz - xyz, axis=1))
    return out


def moonboard(tmp: Path) -> dict:
    if not CLIP.is_file():
        return {"skipped": f"{CLIP} absent"}
    config = load_yaml(WALL_YAML, WallConfig)
    _, model = run_wall(config, CLIP, tmp / "m")
    names, uv, pixels = _held_out(config)
    e = np.linalg.norm(apply_homography(np.linalg.inv(model.wall_H_image[0]), uv) - pixels, axis=1)
    return {
        "held_out_holes": len(names), "max_px": round(float(e.max()), 2), "median_px": round(float(np.median(e)), 2),
        "reference_rmse_px": round(float(model.reprojection_error_px[0]), 3),
    }  # fmt: skip


def sfm(tmp: Path) -> dict:
    with np.load(SCENE / "sweep" / "sweep.npz") as sweep:
        centres = np.array([-R.T @ t for R, t in zip(sweep["camera_R_world"], sweep["camera_t_world"], strict=True)])
    known = {
        "photo_a": "photo_000.jpg",
        "photo_b": "photo_023.jpg",
        "distance_m": float(np.linalg.norm(centres[0] - centres[23])),
    }
    config = WallConfig(type="sfm", sfm={"photos": SCENE / "sweep", "max_features": 2048, "clip_stride": 37,
                                         "known_distance": known, "hold_min_views": 4})  # fmt: skip
    start = time.perf_counter()
    out, model = run_wall(config, SCENE / "clip.mp4", tmp / "sfm")
    elapsed = time.perf_counter() - start
    meta = json.loads((out / "wall.json").read_text())
    with np.load(out / "cameras.npz") as cams:
        names = json.loads((SCENE / "sweep" / "sweep.json").read_text())["photos"]
        s, R, t = similarity(cams["world_T_camera"][:, :3, 3], centres[[names.index(str(n)) for n in cams["names"]]])
    truth = np.load(SCENE / "truth.npz")
    normals = [np.degrees(np.arccos(np.clip(truth["wall_grid_normal"] @ (R @ p["normal_W"]), -1, 1))).min()
               for p in meta["planes"]]  # fmt: skip
    found = np.array([h["xyz_m"] for h in meta["holds"]]) * s @ R.T + t
    uv, phi = truth["holds_uv"], np.radians(25.0)
    foot = np.stack([uv[:, 0] * np.cos(phi), uv[:, 1], np.abs(uv[:, 0]) * np.sin(phi)], axis=1)
    d = _axis_distance(found, foot, truth["holds_W"])
    return {
        "scale_vs_truth": round(s, 4), "faces": len(meta["planes"]),
        "normal_error_deg": [round(float(a), 3) for a in normals],
        "holds_detected": len(found), "detected_within_3cm": int((d.min(1) < 0.03).sum()),
        "true_holds_found_within_3cm": int((d.min(0) < 0.03).sum()), "true_holds": len(foot),
        "median_hold_error_cm": round(float(np.median(d.min(1)) * 100), 2),
        "clip_wall_points": _clip_errors(model, truth, s, R, t), "seconds": round(elapsed, 1),
    }  # fmt: skip


def _clip_errors(model, truth, s, R, t) -> dict:
    errors = []
    for frame in np.flatnonzero(model.mapped):
        rvec = cv2.Rodrigues(truth["camera_R_world"][frame])[0]
        px = cv2.projectPoints(truth["wall_grid_W"], rvec, truth["camera_t_world"][frame], truth["K"], truth["dist"])[0]
        px = px.reshape(-1, 2)
        seen = np.all((px >= 0) & (px <= [639, 359]), axis=1)
        hits = map_points(model, int(frame), px[seen]).xyz * s @ R.T + t
        errors.append(np.linalg.norm(hits - truth["wall_grid_W"][seen], axis=1))
    e = np.concatenate(errors) * 100
    return {"frames": int(model.mapped.sum()), "median_cm": round(float(np.nanmedian(e)), 2),
            "p90_cm": round(float(np.nanpercentile(e, 90)), 2), "max_cm": round(float(np.nanmax(e)), 2)}  # fmt: skip


def main() -> None:
    with tempfile.TemporaryDirectory() as folder:
        tmp = Path(folder)
        result = {"synthetic_static": synthetic_static(tmp), "synthetic_pan": synthetic_pan(tmp), **scenes(tmp),
                  "moonboard": moonboard(tmp)}  # fmt: skip
        if "--skip-sfm" not in sys.argv:
            result["sfm_dihedral"] = sfm(tmp)
    print(json.dumps(result))


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--skip-sfm", action="store_true", help="leave out the SfM dihedral (the slowest part)")
    parser.parse_args()  # main() reads --skip-sfm from sys.argv
    main()
