"""The CLI's shared rich console (stderr for messages, so stdout stays parseable)."""

from rich.console import Console

__all__ = ["console"]

console = Console(stderr=True, highlight=False, soft_wrap=True)
