"""The synthetic world (issue 5): scenes, a deterministic renderer and exact ground truth.

``render_scene(load_scene("scene.yaml"), out)`` writes ``clip.mp4``, ``truth.npz``,
``truth.json`` (and ``sweep/`` photos); the formats are documented in ``fixtures/scenes/README.md``.
"""

import lazy_loader

# Names load with their submodule on first use: importing the package (or its config, for
# pipeline.config) does not load the stage's heavy libraries.
__getattr__, __dir__, __all__ = lazy_loader.attach(
    __name__,
    submod_attrs={
        "_api": ["RenderResult", "SceneWorld", "build_world", "render_empty_wall", "render_scene"],
        "_camera": ["Camera", "camera_path", "intrinsics", "look_at", "pinhole", "plane_homography", "project"],
        "_flat_wall": ["WallTexture", "look_at_wall", "make_wall_texture", "render_view", "tilted_plane"],
        "_io": ["write_json", "write_mp4", "write_npz"],
        "_paint": ["fbm", "paint_aruco", "paste_tile"],
        "_scene": ["Scene", "load_scene"],
        "_surface": ["WallSurface", "make_surface"],
        "_truth": ["TRUTH_VERSION"],
    },
)
