"""The ``climbtime`` command: a thin typer app wiring commands to the stages' functions."""

from __future__ import annotations

import gc
import logging
import os
import sys
import traceback

import typer
import yaml
from rich.markup import escape

from pipeline.cli import _batch, _beta, _dynamics, _optimize, _pipeline_cmds, _render, _wall
from pipeline.cli._console import console
from pipeline.cli._errors import describe_failure

__all__ = ["app", "main"]

app = typer.Typer(
    name="climbtime",
    help="Climbing movement from video to physics.",
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    add_completion=False,
)
config_app = typer.Typer(help="Inspect configs.", no_args_is_help=True)


def _print_version(value: bool) -> None:
    if value:
        from importlib.metadata import PackageNotFoundError, version

        try:
            typer.echo(f"climbtime {version('climbtime')}")
        except PackageNotFoundError:
            typer.echo("climbtime (not installed as a package)")
        raise typer.Exit()


@app.callback()
def _options(
    show_version: bool = typer.Option(
        False, "--version", callback=_print_version, is_eager=True, help="Print the version and exit."
    ),
    verbose: int = typer.Option(0, "--verbose", "-v", count=True, help="More detail (-v info, -vv debug)."),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="Errors only: no progress, no per-stage lines."),
) -> None:
    """Climbing movement from video to physics."""
    level = logging.ERROR if quiet else (logging.WARNING, logging.INFO, logging.DEBUG)[min(verbose, 2)]
    logging.basicConfig(level=level, format="%(levelname)s: %(message)s (%(name)s)", stream=sys.stderr, force=True)
    console.quiet = quiet
    if quiet:
        os.environ["CLIMBTIME_QUIET"] = "1"


app.add_typer(config_app, name="config")

for _command in (_pipeline_cmds.run, _pipeline_cmds.stage, _pipeline_cmds.status, _pipeline_cmds.demo):
    app.command()(_command)
app.command()(_dynamics.dynamics)
app.command()(_optimize.optimize)
app.command()(_beta.beta)
app.command()(_batch.batch)
app.command()(_batch.sweep)
app.command("render")(_render.render)
app.add_typer(_wall.wall_app, name="wall")


@config_app.command("show")
def config_show(
    config: str | None = typer.Option(None, help="Run config YAML to resolve (defaults if omitted)."),
) -> None:
    """Print the effective config (every default resolved) as YAML."""
    from pathlib import Path

    from pipeline.config import load_pipeline_config

    resolved = load_pipeline_config(Path(config) if config else None)
    typer.echo(yaml.safe_dump(resolved.model_dump(mode="json"), sort_keys=False))


def main() -> None:
    """Console entry point: a failure becomes one message and the exit code of its kind
    (``pipeline.errors``: 2 usage, 3 bad input, 4 cannot estimate, 5 file system, 1 a bug)."""
    try:
        app()
    except (Exception, KeyboardInterrupt) as exc:  # the user gets a message, never a traceback
        if os.environ.get("CLIMBTIME_DEBUG"):
            traceback.print_exc()
        message, code = describe_failure(exc)
        console.quiet = False  # an error is always said
        console.print(f"[bold red]error:[/] {escape(message)}")
        sys.exit(code)
    finally:
        # The interpreter's collections at exit then skip the run's objects (every module of every stage):
        # the demo's process ended 0.17 s after its last line, 0.05 s with this. Exit handlers still run.
        gc.freeze()
