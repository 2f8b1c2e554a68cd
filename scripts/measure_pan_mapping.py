"""Per-frame wall-mapping error of a moving-camera clip with truth, with and without the pose-graph smoothing.

Usage::

    python scripts/measure_pan_mapping.py SCENE_DIR [--wall wall.yaml] [--out result.json]
    python scripts/measure_pan_mapping.py --render-marker-pan DIR [--frames 150] [--seed 5]

``SCENE_DIR`` holds ``clip.mp4``, ``truth.npz`` (``wall_H_image`` (N, 3, 3): the true pixels -> wall
plane of every frame, as ``pipeline.synth`` writes it) and ``truth.json`` (``wall.u_range_m``,
``wall.v_range_m``, ``width``, ``height``). The wall config is ``--wall``, else ``SCENE_DIR/wall.yaml``,
else the one ``scripts/score_contacts.py`` writes for a synthetic scene (panel corners at their exact
pixels every second, plus the scene's markers). ``--render-marker-pan DIR`` first renders the marker
pan of the wall tests into ``DIR`` (a fast pan with motion blur past 12 ArUco markers, a climber
hiding some of them; see :func:`render_marker_pan`) and then measures it.

The wall stage scans the clip once (markers, tracking); the frames are then mapped twice: by the
nearest anchor through the tracking chain (``tracking.smoothing: none``) and by the pose graph
(``pose_graph``, the default). Per-frame error: the largest distance on the wall (cm) between the
mapped and the true wall position of a 16 x 9 grid of pixels over the frame (those on the wall).
Prints one JSON object: for each method ``frames``, ``median_cm``, ``p95_cm``, ``max_cm``,
``worst_frame``, ``frames_over_1cm``, ``frames_over_2cm``; and ``pose_graph_s`` (the smoothing's time)
with the machine's load beside it.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import cv2
import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "scripts"))

from pipeline.config import load_yaml  # noqa: E402
from pipeline.synth import look_at_wall, make_wall_texture, render_view, tilted_plane, write_mp4  # noqa: E402
from pipeline.video import probe_video  # noqa: E402
from pipeline.wall import WallConfig, apply_homography  # noqa: E402
from pipeline.wall._config import MarkerConfig  # noqa: E402

#: The marker pan: 8 x 4 m wall, 12 markers of 25 cm on a 4 x 3 grid, 480 x 360 px at 25 fps.
PAN_WALL_M = (8.0, 4.0)
PAN_SIZE = (480, 360)
PAN_MARKERS = [
    MarkerConfig(id=i, size_m=0.25, centre_uv_m=(u, v))
    for i, (u, v) in enumerate((u, v) for v in (0.7, 2.0, 3.3) for u in (1.0, 3.0, 5.0, 7.0))
]


def pan_cameras(frames: int, *, subframes: int = 1, shutter: float = 0.0) -> list[list]:
    """The cameras of each frame's exposure: ``subframes`` of them over ``shutter`` of a frame interval, centred on it.

    A whip pan: yaw 24 -> -24 deg with a smoothstep profile (fastest mid-clip, 0.6 deg/frame at
    150 frames), the tripod swaying 0.3 m and the pitch wobbling by 3 deg.
    """
    views = []
    for k in range(frames):
        times = k + shutter * np.linspace(-0.5, 0.5, subframes) if subframes > 1 else np.array([float(k)])
        views.append([_pan_camera(np.clip(s / (frames - 1), 0.0, 1.0)) for s in times])
    return views


def _pan_camera(s: float):
    ease = s * s * (3 - 2 * s)
    return look_at_wall(
        [4.0 + 0.3 * np.sin(6 * s), 1.8, 4.5], yaw_deg=24 - 48 * ease, pitch_deg=3 * np.sin(9 * s), f_px=400,
        size=PAN_SIZE,
    )  # fmt: skip


def render_marker_pan(out: Path, *, frames: int = 150, seed: int = 5, subframes: int = 6, shutter: float = 0.8) -> Path:
    """Render the marker pan into ``out``: ``clip.mp4``, ``truth.npz``, ``truth.json``, ``wall.yaml``.

    Each frame averages ``subframes`` views over ``shutter`` of the frame interval (motion blur: a
    marker smears by up to ~5 px mid-pan), a "climber" (a dark ellipse near the image centre, where
    a camera following a climber keeps them) hides the markers behind it, and sensor noise.
    """
    out.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(seed)
    texture = make_wall_texture(*PAN_WALL_M, ppm=150, seed=seed, markers=PAN_MARKERS)
    views = pan_cameras(frames, subframes=subframes, shutter=shutter)

    def images():
        for k, exposure in enumerate(views):
            image = np.mean([render_view(texture, c).astype(np.float32) for c in exposure], axis=0)
            _climber(image, k)
            yield np.clip(image + rng.normal(0, 2.0, image.shape), 0, 255).astype(np.uint8)

    write_mp4(out / "clip.mp4", images(), fps=25, crf=16, preset="medium")
    truth = pan_cameras(frames)  # mid-exposure: the blurred image's centre of mass
    image_H_wall = np.stack([v[0].image_H_plane(tilted_plane(0.0)) for v in truth])
    wall_H_image = np.stack([h / h[2, 2] for h in np.linalg.inv(image_H_wall)])
    np.savez(out / "truth.npz", image_H_wall=image_H_wall, wall_H_image=wall_H_image)
    w, h = PAN_SIZE
    wall_extent = {"u_range_m": [0.0, PAN_WALL_M[0]], "v_range_m": [0.0, PAN_WALL_M[1]], "tilt_deg": 0.0}
    meta = {"scene": "marker_pan", "n_frames": frames, "fps": 25, "width": w, "height": h, "camera_motion": "pan",
            "wall": wall_extent}  # fmt: skip
    (out / "truth.json").write_text(json.dumps(meta, indent=1) + "\n")
    wall = {"type": "planar", "tracking": {"camera": "moving"},
            "references": {"markers": {"items": [m.model_dump() for m in PAN_MARKERS]}}}  # fmt: skip
    (out / "wall.yaml").write_text(yaml.safe_dump(wall, sort_keys=False))
    return out


def _climber(image: np.ndarray, k: int) -> None:
    """A climber-sized dark ellipse swaying about the image centre (it hides the wall and its markers)."""
    w, h = image.shape[1], image.shape[0]
    centre = (int(w / 2 + 0.22 * w * np.sin(k / 9)), int(h / 2 + 0.12 * h * np.cos(k / 13)))
    cv2.ellipse(image, centre, (w // 9, h // 3), 0, 0, 360, (60, 60, 200), -1)
    cv2.circle(image, (centre[0], centre[1] - h // 3), w // 28, (150, 170, 230), -1)


def frame_errors_cm(wall_H_image: np.ndarray, mapped: np.ndarray, truth_wall_H: np.ndarray, meta: dict) -> np.ndarray:
    """Per frame, the largest wall-plane error (cm) over a 16 x 9 pixel grid (points on the wall); NaN unmapped."""
    w, h = meta["width"], meta["height"]
    grid = np.stack(np.meshgrid(np.linspace(0, w - 1, 16), np.linspace(0, h - 1, 9)), -1).reshape(-1, 2)
    (u0, u1), (v0, v1) = meta["wall"]["u_range_m"], meta["wall"]["v_range_m"]
    errors = np.full(len(truth_wall_H), np.nan)
    for k, true_H in enumerate(truth_wall_H):
        truth = apply_homography(true_H, grid)
        inside = (truth[:, 0] > u0) & (truth[:, 0] < u1) & (truth[:, 1] > v0) & (truth[:, 1] < v1)
        if mapped[k] and inside.any():
            errors[k] = np.linalg.norm(apply_homography(wall_H_image[k], grid) - truth, axis=1)[inside].max() * 100
    return errors


def summary(errors_cm: np.ndarray) -> dict:
    """frames (mapped), median / p95 / max cm, the worst frame, frames over 1 and 2 cm."""
    e = errors_cm[np.isfinite(errors_cm)]
    return {
        "frames": int(e.size), "median_cm": round(float(np.median(e)), 3),
        "p95_cm": round(float(np.percentile(e, 95)), 3), "max_cm": round(float(e.max()), 3),
        "worst_frame": int(np.nanargmax(errors_cm)), "frames_over_1cm": int((e > 1).sum()),
        "frames_over_2cm": int((e > 2).sum()),
    }  # fmt: skip


def wall_config(scene: Path, given: Path | None) -> WallConfig:
    """``given``, else ``scene/wall.yaml``, else score_contacts' config of a synthetic scene."""
    if given is not None:
        return load_yaml(given, WallConfig)
    if (scene / "wall.yaml").is_file():
        return load_yaml(scene / "wall.yaml", WallConfig)
    from score_contacts import scene_wall_config

    return scene_wall_config(scene)


def measure(scene: Path, config: WallConfig) -> dict:
    """Scan ``scene/clip.mp4`` once, map it both ways, score both against the truth."""
    from pipeline.wall._references import point_references
    from pipeline.wall._solve import fit_anchors, solve_moving
    from pipeline.wall._stage import _scan, _single_threaded

    meta = json.loads((scene / "truth.json").read_text())
    with np.load(scene / "truth.npz", allow_pickle=False) as npz:
        truth_wall_H = npz["wall_H_image"]
    info = probe_video(scene / "clip.mp4")
    config = config.model_copy(update={"tracking": config.tracking.model_copy(update={"camera": "moving"})})
    opts = {"ransac_px": config.tracking.ransac_px, "max_rmse_px": config.tracking.max_reprojection_px}
    with _single_threaded():
        refs, track = _scan(config, info, point_references(config, info.timestamps_s, (info.width, info.height)))
        anchors = fit_anchors(refs, **opts)
        result = {"scene": str(scene), "frames_in_clip": info.frames, "reference_frames": len(refs)}
        chain = solve_moving(track, anchors, refs, smoothing="none")
        result["chain"] = summary(frame_errors_cm(chain.wall_H_image, chain.mapped, truth_wall_H, meta))
        size = (info.width, info.height)
        load = os.getloadavg()[0]
        start = time.perf_counter()
        graph = solve_moving(track, anchors, refs, size=size, smoothing="pose_graph")
        result["pose_graph_s"], result["load_1min"] = round(time.perf_counter() - start, 3), round(load, 2)
        result["pose_graph"] = summary(frame_errors_cm(graph.wall_H_image, graph.mapped, truth_wall_H, meta))
        result["pose_graph_info"] = graph.smoothing
    return result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("scene", type=Path, nargs="?", help="folder with clip.mp4, truth.npz, truth.json")
    parser.add_argument("--wall", type=Path, help="wall.yaml (default: SCENE/wall.yaml or one from the truth)")
    parser.add_argument("--render-marker-pan", type=Path, metavar="DIR", help="render the marker pan into DIR first")
    parser.add_argument("--frames", type=int, default=150, help="frames of the rendered marker pan")
    parser.add_argument("--seed", type=int, default=5, help="seed of the rendered marker pan")
    parser.add_argument("--out", type=Path, help="also write the JSON here")
    args = parser.parse_args()
    if args.render_marker_pan is not None:
        scene = render_marker_pan(args.render_marker_pan, frames=args.frames, seed=args.seed)
    elif args.scene is not None:
        scene = args.scene
    else:
        parser.error("give SCENE or --render-marker-pan DIR")
    result = measure(scene, wall_config(scene, args.wall))
    text = json.dumps(result, indent=1)
    print(text)
    if args.out:
        args.out.write_text(text + "\n")


if __name__ == "__main__":
    main()
