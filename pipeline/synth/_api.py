"""``render_scene``: a scene -> ``clip.mp4`` + ``truth.npz`` + ``truth.json`` (+ ``sweep/``) in a folder."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from pipeline.body import BodyModel, body_data, build_body_model, com, forward_kinematics
from pipeline.progress import track
from pipeline.route import Route, load_route
from pipeline.synth._background import WallLook, make_wall_look
from pipeline.synth._camera import Camera, camera_path
from pipeline.synth._figure import figure_primitives, make_figure
from pipeline.synth._holds import HoldInstance, hold_primitives, place_holds
from pipeline.synth._io import write_mp4
from pipeline.synth._motion import Motion, test_motion
from pipeline.synth._render import FrameRenderer, make_renderer, render_frame_with_ids
from pipeline.synth._route_motion import route_motion
from pipeline.synth._scene import Scene
from pipeline.synth._surface import WallSurface, make_surface
from pipeline.synth._sweep import write_sweep
from pipeline.synth._texture import make_texture
from pipeline.synth._truth import truth_arrays, write_truth
from pipeline.synth._visibility import visible_points

__all__ = ["RenderResult", "SceneWorld", "build_world", "render_empty_wall", "render_scene"]

#: A truth point belongs to the body parts whose surface is this close (m, for a 1.75 m climber).
_OWNER_TOL_M = 0.03


@dataclass(frozen=True)
class SceneWorld:
    """Everything derived from a scene before rendering: geometry, looks, motion, cameras."""

    scene: Scene
    surface: WallSurface
    route: Route | None
    holds: list[HoldInstance]
    look: WallLook
    body: BodyModel
    motion: Motion
    cameras: list[Camera]


@dataclass(frozen=True)
class RenderResult:
    """What :func:`render_scene` wrote: the clip, the truth files, the sweep photos (maybe none)."""

    clip: Path
    truth_npz: Path
    truth_json: Path
    sweep: tuple[Path, ...]
    n_frames: int


def _motion(scene: Scene, body: BodyModel, surface: WallSurface, route: Route | None) -> Motion:
    if scene.motion.source == "test":
        return test_motion(scene, body, surface)
    return route_motion(scene, body, surface, route)


def build_world(scene: Scene) -> SceneWorld:
    """Wall, holds, body, motion and the camera of every frame of ``scene``."""
    surface = make_surface(scene.wall)
    route = load_route(scene.resolve(scene.holds.route)) if scene.holds.route else None
    holds = place_holds(scene.holds, route, surface, scene.seed)
    look = make_wall_look(surface, make_texture(scene.wall, scene.seed), hold_primitives(holds, surface, scene.seed),
                          scene.render.light_dir, scene.render.ambient)  # fmt: skip
    body = build_body_model(scene.climber)
    motion = _motion(scene, body, surface, route)
    track_W = com(body, body_data(body), motion.q).reshape(-1, 3)
    size = (scene.video.width, scene.video.height)
    cameras = camera_path(scene.camera, size, track_W, 1.0 / scene.video.fps, scene.seed)
    return SceneWorld(scene, surface, route, holds, look, body, motion, cameras)


def _subframe_qs(world: SceneWorld, k: int) -> list[np.ndarray]:
    """Configurations averaged into frame k (motion blur: shutter centred on the frame time)."""
    n, q = world.scene.render.blur_subframes, world.motion.q
    if n == 1 or len(q) == 1:
        return [q[k]]
    offsets = (np.arange(n) + 0.5) / n - 0.5
    pos = np.clip(k + offsets * world.scene.render.shutter, 0, len(q) - 1)
    lo = np.floor(pos).astype(int)
    hi = np.minimum(lo + 1, len(q) - 1)
    return [_blend(world.body, q[a], q[b], p - a) for a, b, p in zip(lo, hi, pos, strict=True)]


def _blend(body: BodyModel, qa: np.ndarray, qb: np.ndarray, w: float) -> np.ndarray:
    """Configuration a fraction ``w`` of the way from qa to qb (on the configuration manifold)."""
    return pin.interpolate(body.model, qa, qb, float(w))


def _frames(world: SceneWorld, renderer: FrameRenderer, truth: dict[str, np.ndarray], visible: list):
    """Yield the clip's frames; append each frame's (landmarks, contacts) visibility to ``visible``."""
    seed, figure = world.scene.seed, renderer.figure
    data = body_data(world.body)
    points_px = np.concatenate([truth["landmarks_px"], truth["contacts_px"]], axis=1)
    points_W = np.concatenate([truth["landmarks_W"], truth["contacts_W"]], axis=1)
    tol = _OWNER_TOL_M * figure.scale
    for k in track(range(len(world.cameras)), description=f"rendering {world.scene.name}"):
        qs, rng = _subframe_qs(world, k), np.random.default_rng([seed, 505, k])
        image, ids = render_frame_with_ids(renderer, world.cameras[k], qs, rng)
        forward_kinematics(world.body, data, world.motion.q[k])
        visible.append(visible_points(figure_primitives(figure, data), points_W[k], points_px[k], ids, tol))
        yield image


def render_scene(scene: Scene, out: Path) -> RenderResult:
    """Render ``scene`` into folder ``out`` (created): clip.mp4, truth.npz, truth.json, sweep/.

    Deterministic: the same scene (seed included) gives byte-identical files.
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    world = build_world(scene)
    figure = make_figure(world.body, scene.appearance)
    cam0 = world.cameras[0]
    renderer = make_renderer(world.look, figure, scene.render, cam0.K, cam0.dist, cam0.size, scene.seed)
    truth, visible = truth_arrays(world.motion, figure, world.cameras, world.surface, world.holds), []
    n = write_mp4(out / "clip.mp4", _frames(world, renderer, truth, visible), fps=scene.video.fps,
                  crf=scene.video.crf, preset=scene.video.preset)  # fmt: skip
    n_l = truth["landmarks_px"].shape[1]
    truth["landmarks_visible"] = np.array(visible)[:, :n_l]
    truth["contacts_visible"] = np.array(visible)[:, n_l:]
    write_truth(out, scene, world.motion, figure, world.holds, truth)
    sweep = write_sweep(out / "sweep", scene.sweep, world.look, scene.render, scene.seed) if scene.sweep.views else []
    return RenderResult(out / "clip.mp4", out / "truth.npz", out / "truth.json", tuple(sweep), n)


def render_empty_wall(scene: Scene, out: Path, *, frames: int | None = None) -> Path:
    """The clip of ``scene`` with nobody on the wall (same walls, holds, camera path, lens and
    noise), its first ``frames`` frames (default all), as ``out`` (an .mp4): the input that the
    contacts stage must refuse with "no climber found"."""
    world = build_world(scene)
    cam0 = world.cameras[0]
    renderer = make_renderer(world.look, None, scene.render, cam0.K, cam0.dist, cam0.size, scene.seed)
    n = len(world.cameras) if frames is None else min(frames, len(world.cameras))
    images = (render_frame_with_ids(renderer, world.cameras[k], [], np.random.default_rng([scene.seed, 505, k]))[0]
              for k in range(n))  # fmt: skip
    write_mp4(Path(out), images, fps=scene.video.fps, crf=scene.video.crf, preset=scene.video.preset)
    return Path(out)
