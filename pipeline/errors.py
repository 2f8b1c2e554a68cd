"""The error tree: every error ClimbTime raises on purpose derives from :class:`ClimbTimeError`.

Messages say what was wrong, where (file, key, frame, limb) and what to do about it.
"""

from __future__ import annotations

__all__ = [
    "ArtefactError",
    "ClimbTimeError",
    "ConfigError",
    "EstimationError",
    "InputError",
    "StageNotAvailableError",
]


class ClimbTimeError(Exception):
    """Base of every deliberate ClimbTime error; the CLI prints it and exits non-zero."""


class ConfigError(ClimbTimeError):
    """A config file is missing, unreadable, or has an unknown key, a wrong type or a bad value."""


class InputError(ClimbTimeError):
    """An input file (video, trajectory, CSV, route) is missing, unreadable or inconsistent."""


class ArtefactError(ClimbTimeError):
    """A cached artefact is missing, corrupted or was written by an incompatible version."""


class StageNotAvailableError(ClimbTimeError):
    """A pipeline stage whose capability has not been built yet was asked to run."""


class EstimationError(ClimbTimeError):
    """An estimate (homography, IK, QP, ...) failed in a way the calling stage declares fatal."""
