"""Helpers of the wall tests: synthetic clips with exact truth (PyAV), running the stage, measuring errors."""

from __future__ import annotations

import json
from dataclasses import dataclass
from functools import partial
from pathlib import Path

import cv2
import numpy as np

from pipeline.body._config import ClimberConfig
from pipeline.cache import Artefact
from pipeline.synth import Camera, make_wall_texture, render_view, tilted_plane, write_mp4
from pipeline.video import probe_video
from pipeline.wall import WallConfig, WallModel, apply_homography, load_wall, run_stage
from pipeline.wall._config import MarkerConfig

SIZE = (480, 360)
#: The wall tests' encoder: the synthetic world's bit-exact H.264 writer, 25 fps, crf 16.
write_clip = partial(write_mp4, fps=25, crf=16, preset="medium")


@dataclass(frozen=True)
class SyntheticClip:
    """A rendered clip and its truth: the camera of every frame."""

    path: Path
    cameras: list[Camera]
    markers: list[MarkerConfig]
    wall_size_m: tuple[float, float]


def climber_blob(image: np.ndarray, k: int) -> None:
    """Draw a moving, textured "climber" that occludes the wall (features on it must be rejected)."""
    w, h = image.shape[1], image.shape[0]
    centre = (int(w / 2 + 0.25 * w * np.sin(k / 25)), int(h / 2 + 0.1 * h * np.cos(k / 17)))
    cv2.ellipse(image, centre, (w // 12, h // 4), 0, 0, 360, (60, 60, 200), -1)
    cv2.circle(image, (centre[0], centre[1] - h // 4), w // 30, (150, 170, 230), -1)


def render_clip(path: Path, cameras: list[Camera], *, seed: int, markers=(), wall_size_m=(8.0, 4.0)) -> SyntheticClip:
    """Render and encode the clip: wall + climber + sensor noise, 25 fps."""
    rng = np.random.default_rng(seed)
    texture = make_wall_texture(*wall_size_m, ppm=150, seed=seed, markers=markers)

    def frames():
        for k, camera in enumerate(cameras):
            image = render_view(texture, camera)
            climber_blob(image, k)
            yield np.clip(image + rng.normal(0, 2.0, image.shape), 0, 255).astype(np.uint8)

    write_clip(path, frames())
    return SyntheticClip(path, cameras, list(markers), wall_size_m)


def video_artefact(clip: Path, folder: Path) -> Artefact:
    """The video stage's artefact for ``clip`` (its ``video.json``), as the wall stage receives it."""
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "video.json").write_text(json.dumps(probe_video(clip).to_json()))
    return Artefact("video", "test", folder)


def run_wall(config: WallConfig, clip: Path, tmp: Path, climber: ClimberConfig | None = None) -> tuple[Path, WallModel]:
    """Run the wall stage on ``clip`` into ``tmp/wall`` and load its model."""
    out = tmp / "wall"
    out.mkdir(parents=True)
    run_stage(config, climber or ClimberConfig(), inputs={"video": video_artefact(clip, tmp / "video")}, out=out)
    return out, load_wall(Artefact("wall", "test", out))


def wall_errors_m(model: WallModel, clip: SyntheticClip, *, tilt_deg: float = 0.0) -> np.ndarray:
    """Per frame, the largest wall-plane error (m) over a 12 x 9 pixel grid of points on the wall."""
    w, h = clip.cameras[0].size
    grid = np.stack(np.meshgrid(np.linspace(0, w - 1, 12), np.linspace(0, h - 1, 9)), -1).reshape(-1, 2)
    errors = np.full(len(clip.cameras), np.nan)
    for k, camera in enumerate(clip.cameras):
        truth = apply_homography(np.linalg.inv(camera.image_H_plane(tilted_plane(tilt_deg))), grid)
        inside = np.all((truth > 0) & (truth < np.array(clip.wall_size_m)), axis=1)
        if model.mapped[k] and inside.any():
            est = apply_homography(model.wall_H_image[k], grid)
            errors[k] = np.linalg.norm(est - truth, axis=1)[inside].max()
    return errors


def exact_pixels(camera: Camera, uv: np.ndarray, tilt_deg: float = 0.0) -> np.ndarray:
    """Truth pixel positions (N, 2) of wall-plane points (N, 2) m in ``camera``."""
    return apply_homography(camera.image_H_plane(tilted_plane(tilt_deg)), uv)


MARKERS = [
    MarkerConfig(id=i, size_m=0.3, centre_uv_m=c)
    for i, c in enumerate([(0.6, 0.6), (3.4, 0.6), (0.6, 2.6), (3.4, 2.6), (2.0, 1.6)])
]


def similarity(src: np.ndarray, dst: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
    """Similarity dst ~ s R src + t (least squares, Umeyama 1991): the SfM frame onto the truth's."""
    ms, md = src.mean(0), dst.mean(0)
    a, b = src - ms, dst - md
    U, S, Vt = np.linalg.svd(b.T @ a / len(src))
    D = np.diag([1.0, 1.0, np.sign(np.linalg.det(U @ Vt))])
    R = U @ D @ Vt
    s = float((S * np.diag(D)).sum() / ((a**2).sum() / len(src)))
    return s, R, md - s * R @ ms
