"""The synthetic world (issue 5): scenes, a deterministic renderer and exact ground truth.

``render_scene(load_scene("scene.yaml"), out)`` writes ``clip.mp4``, ``truth.npz``,
``truth.json`` (and ``sweep/`` photos); the formats are documented in ``fixtures/scenes/README.md``.
"""

from pipeline.synth._api import RenderResult, SceneWorld, build_world, render_empty_wall, render_scene
from pipeline.synth._camera import Camera, camera_path, intrinsics, look_at, project
from pipeline.synth._io import write_json, write_mp4, write_npz
from pipeline.synth._scene import Scene, load_scene
from pipeline.synth._surface import WallSurface, make_surface
from pipeline.synth._truth import TRUTH_VERSION

__all__ = [
    "TRUTH_VERSION",
    "Camera",
    "RenderResult",
    "Scene",
    "SceneWorld",
    "WallSurface",
    "build_world",
    "camera_path",
    "intrinsics",
    "load_scene",
    "look_at",
    "make_surface",
    "project",
    "render_empty_wall",
    "render_scene",
    "write_json",
    "write_mp4",
    "write_npz",
]
