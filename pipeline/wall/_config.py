"""Config of the ``wall`` stage (``wall.yaml``).

Wall coordinates
----------------
References are given in 2D *wall-plane* coordinates ``(u, v)`` in metres: ``u`` along the
wall's horizontal edge (to the right, seen from the climber's side), ``v`` up the wall's surface
(along its slope, not vertically). The 3D wall frame W of DESIGN.md is gravity aligned (x right,
y up, z out of the wall towards the camera) with its origin at the plane-coordinate origin. A wall
overhanging by ``tilt_deg`` = θ leans towards the camera as it rises, so

    X_W = (u, v cos θ, v sin θ),   wall normal n_W = (0, -sin θ, cos θ).

A vertical wall (θ = 0) is the plane z = 0. The relation is implemented in
:func:`pipeline.wall.plane_to_world`.

Example ``wall.yaml``::

    type: planar
    plane: {tilt_deg: 40}
    grid: {preset: moonboard}
    references:
      points:
        - {hole: A18, pixels: {0: [31.5, 110.0]}}
        - {wall_uv_m: [1.22, 2.44], pixels: {"12.5s": [400.0, 80.0]}}
      markers:
        dictionary: DICT_4X4_50
        items:
          - {id: 3, size_m: 0.15, centre_uv_m: [0.5, 1.0]}
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Literal

from pydantic import Field, field_validator, model_validator

from pipeline.config._base import StrictModel

__all__ = [
    "ARUCO_DICTIONARIES",
    "CharucoConfig",
    "FrontoParallelConfig",
    "GridConfig",
    "KnownDistance",
    "MarkerConfig",
    "MarkersConfig",
    "PlaneConfig",
    "ReferencePoint",
    "ReferencesConfig",
    "SfmConfig",
    "TrackingConfig",
    "WallConfig",
]

# Predefined ArUco/AprilTag dictionaries of OpenCV (cv2.aruco.DICT_*), by name.
ARUCO_DICTIONARIES = (
    "DICT_4X4_50", "DICT_4X4_100", "DICT_4X4_250", "DICT_4X4_1000",
    "DICT_5X5_50", "DICT_5X5_100", "DICT_5X5_250", "DICT_5X5_1000",
    "DICT_6X6_50", "DICT_6X6_100", "DICT_6X6_250", "DICT_6X6_1000",
    "DICT_7X7_50", "DICT_7X7_100", "DICT_7X7_250", "DICT_7X7_1000",
    "DICT_ARUCO_ORIGINAL", "DICT_APRILTAG_16h5", "DICT_APRILTAG_25h9",
    "DICT_APRILTAG_36h10", "DICT_APRILTAG_36h11",
)  # fmt: skip

# MoonBoard (2016/2019/2024 layouts): 11 columns A-K x 18 rows of T-nut holes. Moon Climbing's
# build guide puts the holes on a 200 mm square grid (row 1 at the bottom, column A on the left,
# seen from the climber's side); the board is set at 40 degrees (or 25) of overhang. The spacing
# only scales the wall coordinates: pixel reprojection errors of a homography do not depend on it.
_MOONBOARD = {"columns": "ABCDEFGHIJK", "rows": 18, "spacing_m": (0.2, 0.2)}

_TIME_KEY = re.compile(r"^\d+(\.\d+)?s$")

Pixel = tuple[float, float]


class PlaneConfig(StrictModel):
    """Geometry of a planar wall."""

    tilt_deg: float = Field(
        0.0, ge=-10.0, le=80.0, description="Overhang angle from vertical, degrees (positive leans out)."
    )


class GridConfig(StrictModel):
    """A regular grid of holes with lettered columns and numbered rows (hole names like ``A1``).

    Hole ``<column><row>`` is at ``u = origin_u + i * spacing_u``, ``v = origin_v + (row - 1) *
    spacing_v`` with ``i`` the column's index in ``columns``.
    """

    preset: Literal["moonboard", "custom"] = Field(
        "moonboard", description="'moonboard' fixes columns/rows/spacing to the MoonBoard's; 'custom' takes yours."
    )
    columns: str = Field(_MOONBOARD["columns"], min_length=2, description="Column letters, left to right.")
    rows: int = Field(_MOONBOARD["rows"], ge=2, description="Number of rows, numbered 1 (bottom) up.")
    spacing_m: tuple[float, float] = Field(_MOONBOARD["spacing_m"], description="Hole spacing (along u, along v), m.")
    origin_uv_m: tuple[float, float] = Field((0.0, 0.0), description="Wall-plane coordinates of hole <first col>1.")

    @model_validator(mode="after")
    def _preset_matches(self) -> GridConfig:
        if self.preset == "moonboard":
            given = {"columns": self.columns, "rows": self.rows, "spacing_m": tuple(self.spacing_m)}
            if given != _MOONBOARD:
                raise ValueError(
                    "preset 'moonboard' fixes columns, rows and spacing_m; use preset: custom to change them"
                )
        if min(self.spacing_m) <= 0:
            raise ValueError("spacing_m must be positive")
        return self


class ReferencePoint(StrictModel):
    """A point of known wall position and its pixel position (x, y) in one or more frames.

    ``pixels`` keys are frame indices (``12``) or times in seconds (``"12.5s"``).
    """

    name: str = Field("", description="Optional label, used in messages.")
    wall_uv_m: tuple[float, float] | None = Field(None, description="Wall-plane coordinates (u, v), m.")
    hole: str | None = Field(None, description="A grid hole name such as 'A18' (needs a grid).")
    offset_uv_m: tuple[float, float] = Field(
        (0.0, 0.0), description="Added to the hole's position: for a mark at a known offset from a grid hole."
    )
    pixels: dict[int | str, Pixel] = Field(..., min_length=1, description="Frame -> pixel (x, y).")

    @model_validator(mode="after")
    def _one_position(self) -> ReferencePoint:
        if (self.wall_uv_m is None) == (self.hole is None):
            raise ValueError("give exactly one of wall_uv_m or hole")
        if self.hole is None and self.offset_uv_m != (0.0, 0.0):
            raise ValueError("offset_uv_m applies to a hole; add it to wall_uv_m instead")
        return self

    @field_validator("pixels", mode="before")
    @classmethod
    def _digit_keys_are_frames(cls, value: object) -> object:
        # A run folder stores its config as JSON-compatible YAML, where a frame index 12 becomes "12".
        if isinstance(value, dict):
            return {int(k) if isinstance(k, str) and k.isdigit() else k: v for k, v in value.items()}
        return value

    @field_validator("pixels")
    @classmethod
    def _keys(cls, value: dict[int | str, Pixel]) -> dict[int | str, Pixel]:
        for key in value:
            if isinstance(key, str) and not _TIME_KEY.match(key):
                raise ValueError(f"pixels key {key!r} must be a frame index (12) or a time like '12.5s'")
            if isinstance(key, int) and key < 0:
                raise ValueError(f"pixels key {key} must be a frame index >= 0")
        return value


class MarkerConfig(StrictModel):
    """One square ArUco marker stuck flat on the wall, upright unless rotated."""

    id: int = Field(..., ge=0, description="Marker id in the dictionary.")
    size_m: float = Field(..., gt=0.0, description="Side of the black square, m.")
    centre_uv_m: tuple[float, float] = Field(..., description="Wall-plane coordinates of its centre, m.")
    rotation_deg: float = Field(0.0, description="In-plane rotation, counter-clockwise, degrees.")


class MarkersConfig(StrictModel):
    """ArUco markers on the wall."""

    dictionary: Literal[ARUCO_DICTIONARIES] = Field("DICT_4X4_50", description="cv2.aruco predefined dictionary.")
    items: list[MarkerConfig] = Field(default_factory=list, description="The markers, by id.")

    @field_validator("items")
    @classmethod
    def _unique_ids(cls, value: list[MarkerConfig]) -> list[MarkerConfig]:
        ids = [m.id for m in value]
        if len(ids) != len(set(ids)):
            raise ValueError(f"marker ids must be unique, got {ids}")
        return value


class CharucoConfig(StrictModel):
    """A ChArUco board stuck flat on the wall (cv2.aruco.CharucoBoard); its inner chessboard corners are references.

    Board coordinates are OpenCV's (x right, y down from the printed board's top-left corner);
    on the wall the board's top-left corner is at ``top_left_uv_m``, upright unless rotated.
    """

    dictionary: Literal[ARUCO_DICTIONARIES] = Field("DICT_4X4_50", description="cv2.aruco predefined dictionary.")
    squares: tuple[int, int] = Field(..., description="Squares along x and y (columns, rows).")
    square_m: float = Field(..., gt=0.0, description="Side of a chessboard square, m.")
    marker_m: float = Field(..., gt=0.0, description="Side of a marker inside a square, m.")
    top_left_uv_m: tuple[float, float] = Field(
        ..., description="Wall-plane coordinates of the board's top-left corner."
    )
    rotation_deg: float = Field(0.0, description="In-plane rotation, counter-clockwise, degrees.")

    @model_validator(mode="after")
    def _sizes(self) -> CharucoConfig:
        if self.marker_m >= self.square_m or min(self.squares) < 2:
            raise ValueError("a ChArUco board needs >= 2 x 2 squares and marker_m < square_m")
        return self


class ReferencesConfig(StrictModel):
    """What ties images to the wall: hand-given points, ArUco markers and/or a ChArUco board."""

    points: list[ReferencePoint] = Field(default_factory=list, description="Points with known wall coords.")
    markers: MarkersConfig | None = Field(None, description="ArUco markers on the wall.")
    charuco: CharucoConfig | None = Field(None, description="A ChArUco board on the wall.")


class TrackingConfig(StrictModel):
    """How images are tied to each other (moving camera) and how good a mapping must be."""

    camera: Literal["static", "moving"] = Field(
        "static", description="'static': one homography for the clip; 'moving': frame-to-frame tracking."
    )
    features: Literal["sift", "orb"] = Field("sift", description="OpenCV feature detector for tracking.")
    max_features: int = Field(2000, ge=50, description="Features per frame.")
    ratio: float = Field(0.75, gt=0.0, lt=1.0, description="Lowe's ratio test threshold.")
    ransac_px: float = Field(2.0, gt=0.0, description="RANSAC inlier threshold, pixels (tracking and references).")
    min_inliers: int = Field(25, ge=8, description="Fewer inliers than this: the link fails (frame unmapped).")
    keyframe_ratio: float = Field(
        0.35,
        gt=0.0,
        lt=1.0,
        description="A frame whose inliers fall below this fraction of the keyframe's features "
        "becomes the next keyframe (short links: little wide-baseline error; few links: little drift).",
    )
    refine_keyframes: bool = Field(True, description="Refine keyframe links by ECC image alignment (less drift).")
    ecc_max_shift_px: float = Field(3.0, gt=0.0, description="An ECC refinement moving the frame more is rejected.")
    max_side_px: int = Field(960, ge=160, description="Frames are downscaled to this longest side for tracking.")
    max_reprojection_px: float = Field(5.0, gt=0.0, description="A reference fit worse than this is rejected.")
    smoothing: Literal["pose_graph", "none"] = Field(
        "pose_graph",
        description="Moving camera: 'pose_graph' solves all frames' homographies jointly from the tracking links "
        "and every frame's references (robust loss); 'none' maps each frame through its nearest reference frame.",
    )


class FrontoParallelConfig(StrictModel):
    """Fallback without references: the wall is the image plane, scaled by the climber's height.

    The scale is ``climber.height_m / climber_height_px``. Give ``climber_height_px`` (read it
    off ``climbtime wall frame``: top of the head to the heel of a straight-standing climber) or
    leave it out: the stage then takes the scale from the pose2d artefact (body segment lengths in
    pixels vs the body model's; a lower bound on px/m because of foreshortening).
    """

    climber_height_px: float | None = Field(None, gt=0.0, description="Climber's standing height in pixels.")
    frame: int = Field(0, ge=0, description="Frame whose image plane defines the wall (moving camera).")


class KnownDistance(StrictModel):
    """A known distance fixing the SfM scale: between the positions of two photos (e.g. tripod spots)."""

    photo_a: str = Field(..., description="File name of the first photo.")
    photo_b: str = Field(..., description="File name of the second photo.")
    distance_m: float = Field(..., gt=0.0, description="Distance between the two camera positions, m.")


class SfmConfig(StrictModel):
    """Structure from motion of a non-planar wall (``climbtime wall sfm``)."""

    photos: Path | None = Field(None, description="Folder of wall photos; default: the clip's own frames.")
    max_features: int = Field(4096, ge=500, description="SIFT features per photo (pycolmap).")
    clip_stride: int = Field(1, ge=1, description="Register every n-th clip frame (others stay unmapped).")
    clip_hfov_deg: float = Field(65.0, gt=10.0, lt=170.0, description="First guess of the clip camera's field of view.")
    every_n_frames: int = Field(10, ge=1, description="When given a video: use every n-th frame.")
    known_distance: KnownDistance | None = Field(None, description="Fixes the scale; without it the unit is arbitrary.")
    max_planes: int = Field(4, ge=1, description="Wall faces to fit (open3d RANSAC).")
    plane_distance_m: float = Field(0.02, gt=0.0, description="RANSAC inlier distance of a face, m.")
    hold_min_views: int = Field(3, ge=2, description="A hold must be found in this many photos.")


class WallConfig(StrictModel):
    """The wall's geometry and the references that tie images to it."""

    type: Literal["planar", "sfm", "fronto_parallel"] = Field(
        "fronto_parallel", description="How the wall is modelled; see DESIGN.md."
    )
    plane: PlaneConfig = Field(default_factory=PlaneConfig, description="Planar wall geometry.")
    grid: GridConfig | None = Field(None, description="A regular grid of holes (e.g. a MoonBoard).")
    references: ReferencesConfig = Field(default_factory=ReferencesConfig, description="Reference points/markers.")
    tracking: TrackingConfig = Field(default_factory=TrackingConfig, description="Camera motion handling.")
    sfm: SfmConfig = Field(default_factory=SfmConfig, description="Settings of the SfM reconstruction.")
    fronto_parallel: FrontoParallelConfig = Field(
        default_factory=FrontoParallelConfig, description="Settings of the no-reference fallback."
    )

    @model_validator(mode="after")
    def _consistent(self) -> WallConfig:
        holes = [p.hole for p in self.references.points if p.hole is not None]
        if holes and self.grid is None:
            raise ValueError(f"reference points name grid holes ({holes[0]}, ...) but no grid is given")
        refs = self.references
        has_refs = bool(refs.points) or bool(refs.markers and refs.markers.items) or refs.charuco is not None
        if self.type == "planar" and not has_refs:
            raise ValueError("type 'planar' needs references (points or markers); use type: fronto_parallel without")
        return self
