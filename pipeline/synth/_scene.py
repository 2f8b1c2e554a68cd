"""Scene schema (``scene.yaml``): wall, holds, climber, motion, camera, video, render, photo sweep.

Every default lives here. ``load_scene`` validates a file into :class:`Scene` (errors name the file
and the key); paths inside a scene are relative to the scene file.
"""

from __future__ import annotations

from pathlib import Path
from typing import Literal

from pydantic import Field, model_validator

from pipeline.body._config import ClimberConfig
from pipeline.config._base import StrictModel
from pipeline.config._load import read_yaml_mapping, validate_section
from pipeline.synth._scene_wall import HoldsConfig, SceneWall

__all__ = [
    "Appearance",
    "CameraSpec",
    "MotionSpec",
    "MoveSpec",
    "RenderSpec",
    "Scene",
    "ScheduleSpec",
    "ShakeSpec",
    "SweepSpec",
    "VideoSpec",
    "load_scene",
]

RGB = tuple[int, int, int]


class Appearance(StrictModel):
    """How the climber looks (RGB colours)."""

    skin: RGB = (224, 172, 140)
    hair: RGB = (60, 40, 25)
    shirt: RGB = (200, 40, 40)
    pants: RGB = (40, 50, 90)
    shoes: RGB = (30, 30, 30)
    shoe_rand: RGB = (230, 200, 40)
    chalk_bag: bool = Field(True, description="A chalk bag on the lower back.")
    chalk_bag_colour: RGB = (30, 120, 60)


class MoveSpec(StrictModel):
    """Timing of one move (from contact set k to k+1) in a given schedule."""

    duration_s: float = Field(gt=0.05, le=20.0, description="Time of the move itself, s.")
    pause_s: float = Field(0.0, ge=0.0, le=30.0, description="Time in set k before the move starts, s.")
    hesitation: float = Field(
        0.0, ge=0.0, lt=1.0, description="Fraction of the move done, then undone, before the real move (0: none)."
    )
    hesitation_s: float = Field(0.6, gt=0.0, le=10.0, description="Duration of the hesitation (out and back), s.")


class ScheduleSpec(StrictModel):
    """A given timing: per move, or the same for every move."""

    move_s: float = Field(1.0, gt=0.05, le=20.0, description="Default move duration, s.")
    pause_s: float = Field(0.4, ge=0.0, le=30.0, description="Default pause in each set before its move, s.")
    final_pause_s: float = Field(0.5, ge=0.0, le=30.0, description="Time held in the last set, s.")
    moves: tuple[MoveSpec, ...] = Field((), description="Per-move overrides, in move order.")


class MotionSpec(StrictModel):
    """Where the climber's motion q(t) comes from."""

    source: Literal["test", "route"] = Field(
        "test", description="'test': scripted motion around the default pose (no contacts); 'route': keyposes."
    )
    timing: Literal["schedule", "optimal"] = Field(
        "schedule", description="route: the given schedule, or the timing optimiser's output."
    )
    sets: tuple[int, int] | None = Field(None, description="route: first and last contact set (0-based) to climb.")
    schedule: ScheduleSpec = Field(default_factory=ScheduleSpec, description="route + schedule: the timing.")
    duration_s: float = Field(3.0, gt=0.0, le=120.0, description="test: clip duration, s.")
    root_uv_m: tuple[float, float] = Field((0.0, 1.0), description="test: root position on the wall (u, v), m.")
    climb_speed_m_s: float = Field(0.15, ge=0.0, le=2.0, description="test: speed up the wall, m/s.")


class ShakeSpec(StrictModel):
    """Handheld shake: smooth seeded noise on the camera's rotation and position."""

    rotation_deg: float = Field(0.0, ge=0.0, le=10.0, description="RMS rotation jitter, deg.")
    translation_m: float = Field(0.0, ge=0.0, le=0.5, description="RMS position jitter, m.")
    frequency_hz: float = Field(1.2, gt=0.05, le=15.0, description="Typical jitter frequency, Hz.")


class CameraSpec(StrictModel):
    """The video camera: placement, how it moves, intrinsics and lens."""

    motion: Literal["static", "pan", "follow"] = Field(
        "static", description="static tripod; pan (fixed position, turns to the climber); follow (moves with them)."
    )
    position_m: tuple[float, float, float] = Field((0.0, 1.5, 4.5), description="Camera centre in W, m.")
    look_at_m: tuple[float, float, float] = Field((0.0, 1.6, 0.0), description="Aim point in W (static), m.")
    lag_s: float = Field(0.4, gt=0.0, le=5.0, description="pan/follow: time constant of the tracking, s.")
    hfov_deg: float = Field(60.0, gt=10.0, lt=150.0, description="Horizontal field of view, deg.")
    distortion: tuple[float, float, float, float, float] = Field(
        (0.0, 0.0, 0.0, 0.0, 0.0), description="OpenCV (k1, k2, p1, p2, k3)."
    )
    shake: ShakeSpec = Field(default_factory=ShakeSpec, description="Handheld shake (zero: none).")


class VideoSpec(StrictModel):
    """The clip: size, frame rate, encoding."""

    fps: int = Field(25, ge=25, le=60, description="Frames per second.")
    width: int = Field(640, ge=64, le=1920, multiple_of=2, description="Pixels.")
    height: int = Field(360, ge=64, le=1080, multiple_of=2, description="Pixels.")
    crf: int = Field(23, ge=0, le=51, description="libx264 constant rate factor (higher = smaller, worse).")
    preset: Literal["ultrafast", "veryfast", "fast", "medium", "slow"] = Field("medium", description="libx264.")


class RenderSpec(StrictModel):
    """Image formation."""

    supersample: int = Field(1, ge=1, le=4, description="Render at this factor, then area-average.")
    blur_subframes: int = Field(1, ge=1, le=16, description="Motion blur: sub-frames averaged per frame.")
    shutter: float = Field(0.5, gt=0.0, le=1.0, description="Exposure time as a fraction of the frame interval.")
    noise_sigma: float = Field(2.0, ge=0.0, le=50.0, description="Gaussian sensor noise, 8-bit levels.")
    light_dir: tuple[float, float, float] = Field((-0.35, 0.6, 1.0), description="Direction towards the light, W.")
    ambient: float = Field(0.45, ge=0.0, le=1.0, description="Ambient share of the lighting.")


class SweepSpec(StrictModel):
    """A photo sweep of the wall alone (no climber), for structure-from-motion tests (§2.3.2)."""

    views: int = Field(0, ge=0, le=400, description="Number of photos (0: no sweep).")
    width: int = Field(960, ge=64, le=4096)
    height: int = Field(720, ge=64, le=4096)
    hfov_deg: float = Field(60.0, gt=10.0, lt=150.0)
    distances_m: tuple[float, ...] = Field((3.0, 5.0), min_length=1, description="Distances from the wall, m.")
    heights_m: tuple[float, float] = Field((0.5, 2.5), description="Camera heights range, m.")
    jpeg_quality: int = Field(92, ge=50, le=100)


class Scene(StrictModel):
    """A synthetic scene: everything needed to render a clip and its ground truth."""

    name: str = Field("scene", description="Used in the truth files.")
    seed: int = Field(0, ge=0, description="Seed of every random choice (texture, holds, noise, shake).")
    wall: SceneWall = Field(default_factory=SceneWall)
    holds: HoldsConfig = Field(default_factory=HoldsConfig)
    climber: ClimberConfig = Field(default_factory=ClimberConfig)
    appearance: Appearance = Field(default_factory=Appearance)
    motion: MotionSpec = Field(default_factory=MotionSpec)
    camera: CameraSpec = Field(default_factory=CameraSpec)
    video: VideoSpec = Field(default_factory=VideoSpec)
    render: RenderSpec = Field(default_factory=RenderSpec)
    sweep: SweepSpec = Field(default_factory=SweepSpec)
    base_dir: Path = Field(Path("."), description="Folder relative paths resolve against (set by load_scene).")

    @model_validator(mode="after")
    def _check(self) -> Scene:
        if self.motion.source == "route" and self.holds.route is None:
            raise ValueError("motion.source 'route' needs holds.route (the route.yaml to climb)")
        return self

    def resolve(self, path: Path) -> Path:
        """``path`` relative to the scene file's folder."""
        return path if path.is_absolute() else self.base_dir / path


def load_scene(path: Path) -> Scene:
    """Load and validate ``scene.yaml``; a bad key is a ConfigError naming the file and the key."""
    data = read_yaml_mapping(Path(path))
    data.setdefault("base_dir", str(Path(path).resolve().parent))
    return validate_section(Scene, data, source=str(path))
