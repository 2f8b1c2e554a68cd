"""The ``wall`` stage: the wall's geometry and a per-frame image -> wall mapping (§2.3.2)."""

from pipeline.wall._config import WallConfig
from pipeline.wall._geometry import grid_holes, hole_uv, plane_to_world, wall_normal, world_to_plane
from pipeline.wall._homography import HomographyFit, apply_homography, fit_homography
from pipeline.wall._model import PointsOnWall, WallModel, load_wall, map_points
from pipeline.wall._overlay import grid_frame, pixel_grid_overlay
from pipeline.wall._references import MarkerDetector, marker_corners_uv
from pipeline.wall._sfm_register import map_points_sfm
from pipeline.wall._sfm_run import run_sfm
from pipeline.wall._stage import run_stage

__all__ = [
    "HomographyFit",
    "MarkerDetector",
    "PointsOnWall",
    "WallConfig",
    "WallModel",
    "apply_homography",
    "fit_homography",
    "grid_frame",
    "grid_holes",
    "hole_uv",
    "load_wall",
    "map_points",
    "map_points_sfm",
    "marker_corners_uv",
    "pixel_grid_overlay",
    "plane_to_world",
    "run_sfm",
    "run_stage",
    "wall_normal",
    "world_to_plane",
]
