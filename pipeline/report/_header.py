"""The report's header: which clip, when the report was made, who climbed and how the wall was found."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from datetime import UTC, datetime

from pipeline.body import ClimberConfig

__all__ = ["ReportHeader", "climber_defaulted", "describe_wall", "report_header"]


@dataclass(frozen=True)
class ReportHeader:
    """``clip``: the clip's file name; ``made_utc``: when the report was made (ISO 8601, UTC);
    ``wall``: how the wall was found, one sentence; ``wall_approximate``: the fronto-parallel fallback
    (or an SfM wall of unknown scale); ``wall_type``: ``wall.json``'s ``type``."""

    clip: str
    made_utc: str
    mass_kg: float
    height_m: float
    climber_defaulted: bool
    wall: str
    wall_approximate: bool
    wall_type: str = "fronto_parallel"

    def to_json(self) -> dict:
        return asdict(self)


def climber_defaulted(climber: ClimberConfig) -> bool:
    """True when neither the mass nor the height was given (no ``--climber``, no ``climber`` section):
    the climber is pydantic's default, 65 kg and 1.75 m.

    ``climbtime stage`` re-runs read the run's ``config.yaml``, which writes every value out, so there
    the values count as given.
    """
    return not ({"mass_kg", "height_m"} & climber.model_fields_set)


def describe_wall(wall_json: dict, wall_config: dict) -> str:
    """One sentence on how the wall was found, from the wall stage's ``wall.json`` and its config
    section (the artefact's manifest)."""
    kind = wall_json.get("type")
    if kind == "sfm":
        scale = "scale unknown (no known distance)" if wall_json.get("approximate") else "scale from a known distance"
        return f"Non-planar wall reconstructed by structure from motion (SfM), {scale}."
    if kind == "fronto_parallel" or wall_json.get("approximate"):
        scale = wall_json.get("scale") or {}
        source = {"pose": "the 2D pose's segment lengths", "climber_height_px": "the climber's height in pixels"}
        how = source.get(scale.get("scale_source"), "the climber's height")
        return (
            f"APPROXIMATE: no references; the wall is the image plane (fronto-parallel), scaled by {how} "
            f"({scale.get('px_per_m', float('nan')):.0f} px/m), and assumed vertical: its tilt could not be "
            "measured from the video (give plane.tilt_deg in wall.yaml for an overhang)."
        )
    refs = wall_config.get("references") or {}
    found = []
    if refs.get("points"):
        found.append(f"{len(refs['points'])} measured reference points")
    if (refs.get("markers") or {}).get("items"):
        found.append(f"{len(refs['markers']['items'])} ArUco markers")
    if refs.get("charuco"):
        found.append("a ChArUco board")
    if wall_config.get("grid"):
        found.append(f"the {wall_config['grid'].get('preset') or 'hold'} grid")
    tilt = (wall_json.get("plane") or {}).get("tilt_deg", 0.0)
    error = (wall_json.get("quality") or {}).get("reprojection_error_px_median")
    quality = "" if error is None else f", reprojection error {error:.2f} px (median)"
    return (
        f"Planar wall, tilt {tilt:g}° as the wall config gives it (plane.tilt_deg; not measured from the video), "
        f"mapped from {' and '.join(found) or 'references'}{quality}; {wall_json.get('camera', 'static')} camera."
    )


def report_header(clip: str, climber: ClimberConfig, wall_json: dict, wall_config: dict) -> ReportHeader:
    """The header of a report made now."""
    return ReportHeader(
        clip=clip,
        made_utc=datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC"),
        mass_kg=climber.mass_kg,
        height_m=climber.height_m,
        climber_defaulted=climber_defaulted(climber),
        wall=describe_wall(wall_json, wall_config),
        wall_approximate=bool(wall_json.get("approximate")),
        wall_type=str(wall_json.get("type", "fronto_parallel")),
    )
