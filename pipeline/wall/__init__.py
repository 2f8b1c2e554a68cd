"""The ``wall`` stage: the wall's geometry and a per-frame image -> wall mapping (§2.3.2)."""

import lazy_loader

# Names load with their submodule on first use: importing the package (or its config, for
# pipeline.config) does not load the stage's heavy libraries.
__getattr__, __dir__, __all__ = lazy_loader.attach(
    __name__,
    submod_attrs={
        "_config": ["WallConfig"],
        "_geometry": [
            "MAX_WALL_TILT_DEG",
            "grid_holes",
            "hole_uv",
            "plane_to_world",
            "wall_normal",
            "wall_rotation",
            "world_to_plane",
        ],
        "_homography": ["HomographyFit", "apply_homography", "fit_homography"],
        "_model": ["PointsOnWall", "WallModel", "load_wall", "map_points"],
        "_overlay": ["grid_frame", "pixel_grid_overlay"],
        "_references": ["MarkerDetector", "marker_corners_uv"],
        "_sfm_register": ["map_points_sfm"],
        "_sfm_run": ["run_sfm"],
        "_stage": ["run_stage"],
    },
)
