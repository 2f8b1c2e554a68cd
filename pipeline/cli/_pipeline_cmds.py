"""CLI commands that drive the pipeline: run, stage, status, demo. They only parse and delegate."""

from __future__ import annotations

import json
import shutil
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Optional

import typer

from pipeline.cli._console import console
from pipeline.errors import ConfigError, InputError

if TYPE_CHECKING:
    from pipeline.config._pipeline import PipelineConfig
    from pipeline.runner import StageOutcome

__all__ = ["CACHE_HELP", "DEMO_DIR", "demo", "run", "stage", "status"]

CACHE_HELP = (
    "Shared cache folder (env CLIMBTIME_CACHE): artefacts are taken from it and published to it, so runs of "
    "the same clip and settings, in any run folder or on any machine, compute them once."
)

DEMO_DIR = Path(__file__).resolve().parents[1] / "demo"  # package data: the wheel ships it


DEFAULT_CLIMBER_NOTE = (
    "  [yellow]note:[/] no --climber: the climber is taken to be {mass:g} kg and {height:g} m tall; forces and "
    "torques scale with the mass and the body's size with the height: give --climber climber.yaml (mass_kg, height_m)"
)
APPROXIMATE_WALL_WARNING = (
    "  [yellow]warning:[/] no wall references: the wall is APPROXIMATE (a fronto-parallel plane scaled by the "
    "climber's height), so positions, speeds and forces carry its scale error; give --wall wall.yaml with "
    "reference points or markers (configs/wall.example.yaml)"
)


def _reporter(run_dir: Path):
    """The per-stage console line, and a warning when the wall fell back to the approximate model."""

    def report(outcome: StageOutcome) -> None:
        if outcome.action == "cached":
            console.print(f"  [green]cached[/]    {outcome.name:<11} {outcome.key}")
        else:
            console.print(f"  [yellow]computed[/]  {outcome.name:<11} {outcome.key}  ({outcome.wall_time_s:.2f} s)")
        if outcome.name == "wall" and _wall_is_approximate(run_dir / "wall" / "wall.json"):
            console.print(APPROXIMATE_WALL_WARNING)

    return report


def _wall_is_approximate(wall_json: Path) -> bool:
    try:
        return bool(json.loads(wall_json.read_text()).get("approximate", False))
    except (OSError, ValueError, AttributeError):
        return False


def run(
    video: Annotated[Path, typer.Argument(help="The climbing clip.")],
    out: Annotated[Path, typer.Option("--out", help="Run folder (created if needed).")],
    wall: Annotated[Optional[Path], typer.Option(help="wall.yaml: the wall and its references.")] = None,
    climber: Annotated[Optional[Path], typer.Option(help="climber.yaml: mass, height.")] = None,
    config: Annotated[Optional[Path], typer.Option(help="Run config YAML (any stage sections).")] = None,
    force: Annotated[Optional[list[str]], typer.Option(help="Recompute this stage (repeatable).")] = None,
    climber_box: Annotated[
        Optional[str], typer.Option(help="X0,Y0,X1,Y1 pixels around the climber at the start (several people).")
    ] = None,
    cache: Annotated[Optional[Path], typer.Option(help=CACHE_HELP, envvar="CLIMBTIME_CACHE")] = None,
) -> None:
    """Run every stage on VIDEO into the run folder OUT, reusing what is cached."""
    from pipeline.config import load_pipeline_config
    from pipeline.runner import run_clip_into

    cfg = with_climber_box(load_pipeline_config(config, wall=wall, climber=climber), climber_box)
    _check_force(force)
    if not video.is_file():  # before the run folder is made: a failed start leaves nothing behind
        raise InputError(f"{video}: clip file not found; check the path")
    console.print(f"run folder {out}")
    if climber is None and cfg.climber == type(cfg.climber)():
        console.print(DEFAULT_CLIMBER_NOTE.format(mass=cfg.climber.mass_kg, height=cfg.climber.height_m))
    with _removed_if_nothing_made(out):
        run_clip_into(out, cfg, video, force=frozenset(force or ()), on_stage=_reporter(out), on_wait=_wait,
                      cache=cache)  # fmt: skip


def stage(
    name: Annotated[str, typer.Argument(help="Stage to run (its missing inputs run first).")],
    run_dir: Annotated[Path, typer.Option("--run", help="An existing run folder.")],
    force: Annotated[bool, typer.Option(help="Recompute this stage even if cached.")] = False,
) -> None:
    """Run one stage (and whatever it needs) on an existing run folder."""
    from pipeline.runner import open_run_folder, run_folder_lock, run_stages, upstream_of
    from pipeline.stages import stage_named

    stage_named(name)
    open_run_folder(run_dir, read_only=True)  # a run folder at all, before anything is locked or written
    with run_folder_lock(run_dir, _wait):
        folder = open_run_folder(run_dir)
        run_stages(
            folder, only=upstream_of(name), force=frozenset([name] if force else []), on_stage=_reporter(folder.path)
        )


def status(
    run_dir: Annotated[Path, typer.Argument(help="A run folder.")],
    as_json: Annotated[bool, typer.Option("--json", help="Print the states as JSON on stdout.")] = False,
) -> None:
    """Each stage: cached / stale / corrupted / missing / unavailable, with its cache key (reads only)."""
    from rich.table import Table

    from pipeline.runner import open_run_folder, run_status

    folder = open_run_folder(run_dir, read_only=True)
    rows = [(plan.spec.name, state, plan.key, folder.store.linked_key(plan.spec.name)) for plan, state in
            run_status(folder)]  # fmt: skip
    if as_json:
        typer.echo(json.dumps([{"stage": n, "state": s, "key": k, "linked": link} for n, s, k, link in rows]))
        return
    table = Table("stage", "state", "key", "linked", title=str(run_dir))
    colours = {"cached": "green", "stale": "yellow", "corrupted": "red", "missing": "red", "unavailable": "dim"}
    for name, state, key, linked in rows:
        table.add_row(name, f"[{colours[state]}]{state}[/]", key, linked or "-")
    console.print(table)


def demo(
    out: Annotated[Path, typer.Option("--out", help="Run folder for the demo.")] = Path("runs/demo"),
) -> None:
    """Run every stage that exists on the bundled example clip."""
    from pipeline.config import load_pipeline_config
    from pipeline.runner import run_clip_into

    cfg = load_pipeline_config(DEMO_DIR / "run.yaml", wall=DEMO_DIR / "wall.yaml", climber=DEMO_DIR / "climber.yaml")
    console.print(f"demo run folder {out}")
    _, blocked = run_clip_into(out, cfg, DEMO_DIR / "clip.mp4", skip_unavailable=True, on_stage=_reporter(out),
                               on_wait=_wait)  # fmt: skip
    for plan in blocked:
        console.print(f"  [dim]not built[/] {plan.spec.name:<11} (issue {plan.spec.issue or 'upstream'})")
    console.print(f"outputs: {out}/<stage>/")


def with_climber_box(cfg: PipelineConfig, box: str | None) -> PipelineConfig:
    """``cfg`` with ``pose2d.climber_box`` set from ``"x0,y0,x1,y1"`` (None: unchanged)."""
    from pipeline.config import validate_section

    if box is None:
        return cfg
    try:
        values = tuple(float(v) for v in box.split(","))
    except ValueError:
        raise ConfigError(f"--climber-box {box!r}: expected four numbers X0,Y0,X1,Y1 (pixels)") from None
    if len(values) != 4:
        raise ConfigError(f"--climber-box {box!r}: expected four numbers X0,Y0,X1,Y1 (pixels), got {len(values)}")
    data = {**cfg.pose2d.model_dump(), "climber_box": values}
    pose2d = validate_section(type(cfg.pose2d), data, source="--climber-box")
    return cfg.model_copy(update={"pose2d": pose2d})


@contextmanager
def _removed_if_nothing_made(out: Path) -> Iterator[None]:
    """A run folder this command creates is removed again if the command fails before any stage
    has written an artefact (a clip that is not a video leaves nothing behind)."""
    new = not out.exists()
    try:
        yield
    except BaseException:
        cache = out / ".cache"
        if new and out.is_dir() and not any(cache.glob("*/*/manifest.json")):
            shutil.rmtree(out, ignore_errors=True)
        raise


def _wait(message: str) -> None:
    console.print(f"[yellow]note:[/] {message}")


def _check_force(force: list[str] | None) -> None:
    from pipeline.stages import stage_named

    for name in force or ():
        stage_named(name)
