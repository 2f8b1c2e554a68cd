"""The batch commands' own error: a usage error (exit 2) found after parsing, naming the fix."""

from pipeline.errors import EXIT_USAGE, ClimbTimeError

__all__ = ["UsageError"]


class UsageError(ClimbTimeError):
    """A command given what it cannot use: no clips, an unknown ``--grid`` key (exit 2)."""

    exit_code = EXIT_USAGE
