"""The error tree: every error ClimbTime raises on purpose derives from :class:`ClimbTimeError`.

Messages say what was wrong, where (file, key, frame, limb) and what to do about it. Each kind
has its exit code (``exit_code``), the same in every ``climbtime`` command:

=====  ===========================================================================================
code   meaning
=====  ===========================================================================================
0      done
1      internal error: a bug (the message names it; ``CLIMBTIME_DEBUG=1`` prints the traceback)
2      usage error: an unknown option, a missing argument (the command's ``--help`` says more)
3      bad input: a config, wall, climber, route, video or data file that is missing or invalid
4      the input cannot support an answer: no climber found, no contact set, an estimate failed
5      the run folder or the file system: a corrupted artefact, a read-only or full disk, a path
       that is a file
6      unavailable: a stage that has not been built yet, or an optional part that is not installed
       (the message names the ``pip install`` of its extra, e.g. ``climbtime[sfm]``)
130    interrupted (Ctrl-C)
=====  ===========================================================================================
"""

from __future__ import annotations

__all__ = [
    "EXIT_BAD_INPUT",
    "EXIT_CANNOT_ESTIMATE",
    "EXIT_FILE_SYSTEM",
    "EXIT_INTERNAL",
    "EXIT_INTERRUPTED",
    "EXIT_UNAVAILABLE",
    "EXIT_USAGE",
    "ArtefactError",
    "ClimbTimeError",
    "ConfigError",
    "EstimationError",
    "ExtraNotInstalledError",
    "InputError",
    "StageNotAvailableError",
]

EXIT_INTERNAL, EXIT_USAGE, EXIT_BAD_INPUT, EXIT_CANNOT_ESTIMATE, EXIT_FILE_SYSTEM, EXIT_UNAVAILABLE = 1, 2, 3, 4, 5, 6
EXIT_INTERRUPTED = 130


class ClimbTimeError(Exception):
    """Base of every deliberate ClimbTime error; the CLI prints it and exits with ``exit_code``."""

    exit_code = EXIT_BAD_INPUT


class ConfigError(ClimbTimeError):
    """A config file is missing, unreadable, or has an unknown key, a wrong type or a bad value."""


class InputError(ClimbTimeError):
    """An input file (video, trajectory, CSV, route) is missing, unreadable or inconsistent."""


class ArtefactError(ClimbTimeError):
    """A cached artefact is missing, corrupted or was written by an incompatible version."""

    exit_code = EXIT_FILE_SYSTEM


class StageNotAvailableError(ClimbTimeError):
    """A pipeline stage whose capability has not been built yet was asked to run."""

    exit_code = EXIT_UNAVAILABLE


class ExtraNotInstalledError(ClimbTimeError):
    """An optional part (a package extra such as ``climbtime[sfm]``) that the run needs is not installed."""

    exit_code = EXIT_UNAVAILABLE


class EstimationError(ClimbTimeError):
    """An estimate (homography, IK, QP, ...) failed in a way the calling stage declares fatal."""

    exit_code = EXIT_CANNOT_ESTIMATE
