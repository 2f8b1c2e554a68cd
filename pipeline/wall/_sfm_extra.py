"""The SfM extra (``climbtime[sfm]``: pycolmap, open3d), imported only where a non-planar wall is used.

open3d alone is ~0.9 GB with its web stack and pycolmap ~0.1 GB; a planar or fronto-parallel wall
needs neither, so they are an optional extra and the SfM modules import them on first use through
:func:`sfm_module`: importing :mod:`pipeline.wall` (or a planar run) loads neither.
"""

from __future__ import annotations

import importlib
from types import ModuleType

from pipeline.errors import ExtraNotInstalledError

__all__ = ["SFM_INSTALL", "SFM_MODULES", "require_sfm", "sfm_module"]

#: The import names of the extra's packages (distributions ``pycolmap`` and ``open3d``).
SFM_MODULES = ("pycolmap", "open3d")
#: What to run to get them (quoted: ``[...]`` is a glob to zsh).
SFM_INSTALL = "pip install 'climbtime[sfm]'"


def sfm_module(name: str) -> ModuleType:
    """Import one of :data:`SFM_MODULES` (``"pycolmap"`` or ``"open3d"``).

    Raises
    ------
    ExtraNotInstalledError
        (exit code 6) If it cannot be imported: the message names the package and :data:`SFM_INSTALL`.
    """
    if name not in SFM_MODULES:
        raise ValueError(f"{name!r} is not a package of the SfM extra {SFM_MODULES}")
    try:
        return importlib.import_module(name)
    except ImportError as error:
        raise ExtraNotInstalledError(
            f"a non-planar (SfM) wall needs {name}, which cannot be imported ({error}); install the SfM "
            f"extra: {SFM_INSTALL} (a checkout's ./scripts/setup.sh installs it; ./scripts/setup.sh --runtime "
            "--without-sfm does not), or use a planar wall (wall type planar or fronto_parallel)"
        ) from error


def require_sfm() -> None:
    """Fail early, before any SfM work, when a package of the extra is missing (see :func:`sfm_module`)."""
    for name in SFM_MODULES:
        sfm_module(name)
