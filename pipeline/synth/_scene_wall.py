"""Scene schema, part 1: the wall and its holds (see ``fixtures/scenes/README.md``).

Wall-plane coordinates ``(u, v)`` (m) follow ``pipeline.wall``: ``u`` along the wall to the right,
``v`` up the wall's surface; the wall frame W is gravity aligned (x right, y up, z towards the
camera). Colours are RGB triples, 0-255.
"""

from __future__ import annotations

from pathlib import Path
from typing import Literal

from pydantic import Field, model_validator

from pipeline.config._base import StrictModel

__all__ = [
    "PANEL_SIZE_M",
    "SHAPES",
    "BulgeConfig",
    "HoldItem",
    "HoldsConfig",
    "MarkerItem",
    "MarkersSpec",
    "SceneWall",
]

#: Plywood panel (width along u, height along v), m: the thesis's 1.22 m x 2.44 m planks (§2.3.2).
PANEL_SIZE_M: tuple[float, float] = (1.22, 2.44)
SHAPES = ("planar", "dihedral", "bulge")
RGB = tuple[int, int, int]


class BulgeConfig(StrictModel):
    """A smooth bump on a vertical wall: ``z = height * exp(-r^2 / (2 sigma^2))``, r from the centre."""

    centre_uv_m: tuple[float, float] = Field((0.0, 2.0), description="Centre of the bulge (u, v), m.")
    sigma_m: float = Field(0.6, gt=0.05, le=5.0, description="Gaussian width, m.")
    height_m: float = Field(0.35, gt=0.0, le=2.0, description="Protrusion at the centre, m (towards the camera).")


class MarkerItem(StrictModel):
    """One ArUco marker printed flat on the wall (upright, white quiet zone of a quarter side)."""

    id: int = Field(ge=0, description="Marker id in the dictionary.")
    size_m: float = Field(gt=0.01, le=1.0, description="Side of the black square, m.")
    centre_uv_m: tuple[float, float] = Field(description="Centre (u, v), m.")


class MarkersSpec(StrictModel):
    """ArUco markers on the wall."""

    dictionary: str = Field("DICT_4X4_50", pattern=r"^DICT_\w+$", description="cv2.aruco predefined dictionary.")
    items: tuple[MarkerItem, ...] = Field((), description="The markers.")


class SceneWall(StrictModel):
    """The wall: a surface of textured plywood panels with visible joints, optional markers."""

    shape: Literal[SHAPES] = Field("planar", description="planar (vertical or overhanging), dihedral or bulge.")
    tilt_deg: float = Field(0.0, ge=-10.0, le=60.0, description="planar: overhang from vertical, deg (+ leans out).")
    u_range_m: tuple[float, float] = Field((-1.83, 1.83), description="Extent along u, m.")
    v_range_m: tuple[float, float] = Field((0.0, 4.88), description="Extent along v, m (0 = floor).")
    panel_origin_uv_m: tuple[float, float] | None = Field(
        None, description="A panel corner (u, v), m; default the wall's lower-left corner."
    )
    fold_u_m: float = Field(0.0, description="dihedral: u of the corner line, m.")
    fold_deg: float = Field(
        25.0, ge=-75.0, le=75.0, description="dihedral: each face's turn, deg; + = inside corner (open book)."
    )
    fold_left_deg: float | None = Field(
        None, ge=-75.0, le=75.0, description="dihedral: the left face's (u < fold_u_m) own turn, deg; default fold_deg."
    )
    bulge: BulgeConfig = Field(default_factory=BulgeConfig, description="bulge: the bump.")
    ppm: float = Field(250.0, ge=50.0, le=1000.0, description="Texture resolution, texels per metre.")
    markers: MarkersSpec | None = Field(None, description="Optional ArUco markers.")

    @model_validator(mode="after")
    def _check(self) -> SceneWall:
        if self.u_range_m[1] <= self.u_range_m[0] or self.v_range_m[1] <= self.v_range_m[0]:
            raise ValueError("u_range_m and v_range_m must be (min, max) with min < max")
        if self.shape != "planar" and self.tilt_deg != 0.0:
            raise ValueError(f"tilt_deg is for planar walls; shape {self.shape!r} is vertical")
        if self.shape != "dihedral" and self.fold_left_deg is not None:
            raise ValueError(f"fold_left_deg is for dihedral walls, not shape {self.shape!r}")
        return self

    @property
    def fold_left(self) -> float:
        """dihedral: the left face's turn, deg (``fold_left_deg``, or ``fold_deg`` when symmetric)."""
        return self.fold_deg if self.fold_left_deg is None else self.fold_left_deg

    @property
    def panel_origin(self) -> tuple[float, float]:
        """Panel grid origin (u, v), m."""
        return self.panel_origin_uv_m or (self.u_range_m[0], self.v_range_m[0])


class HoldItem(StrictModel):
    """A hold given in the scene (in addition to a route's)."""

    id: str = Field(min_length=1, description="Unique hold id.")
    uv_m: tuple[float, float] = Field(description="Position on the wall surface (u, v), m.")
    type: str = Field("jug", description="Hold kind (route HOLD_TYPES): sets the shape.")
    colour: RGB | None = Field(None, description="RGB; default drawn from the palette.")


class HoldsConfig(StrictModel):
    """Holds: a route's (its contact points), inline items and seeded decoration."""

    route: Path | None = Field(None, description="route.yaml whose holds are rendered (relative to the scene).")
    items: tuple[HoldItem, ...] = Field((), description="Inline holds.")
    extra: int = Field(12, ge=0, le=500, description="Decorative holds at seeded random places.")
    protrusion_m: float = Field(0.04, gt=0.005, le=0.3, description="Default distance of a hold point from the wall.")
