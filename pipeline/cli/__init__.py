"""The command-line interface (``climbtime``); commands only parse arguments and delegate."""

from pipeline.cli._app import app, main

__all__ = ["app", "main"]
