"""What the user sees when a command fails: one message naming the problem and a fix, and the
exit code of its kind (``pipeline.errors``); never a Python traceback (``CLIMBTIME_DEBUG=1``
prints it, for bug reports)."""

from __future__ import annotations

import errno
import os
import traceback

from pipeline.errors import EXIT_FILE_SYSTEM, EXIT_INTERNAL, EXIT_INTERRUPTED, ClimbTimeError

__all__ = ["describe_failure"]

#: What to do about a file-system error, by errno.
_OS_FIXES = {
    errno.EACCES: "the path is not writable by you: choose another --out or fix its permissions",
    errno.EPERM: "the path is not writable by you: choose another --out or fix its permissions",
    errno.EROFS: "the file system is read-only: choose another --out on a writable disk",
    errno.ENOSPC: "the disk is full: free some space or choose another --out",
    errno.EDQUOT: "your disk quota is used up: free some space or choose another --out",
    errno.EFBIG: "a file grew past the file-size limit (ulimit -f): raise the limit or shorten the clip",
    errno.ENOTDIR: "a part of the path is a file, not a folder: choose another --out",
    errno.EISDIR: "the path is a folder where a file was expected: check the path",
    errno.EEXIST: "the path exists and is in the way: remove it or choose another --out",
    errno.ENOENT: "a file or folder vanished while the command ran (another process?): run the command again",
    errno.ELOOP: "the path has a symbolic-link loop: check the path",
    errno.ENAMETOOLONG: "the path is too long: choose a shorter --out",
}


def describe_failure(exc: BaseException) -> tuple[str, int]:
    """The message and exit code for ``exc``, an exception that ended a command."""
    if isinstance(exc, ClimbTimeError):
        return str(exc), exc.exit_code
    if isinstance(exc, KeyboardInterrupt):
        return "interrupted; nothing half-written is kept (run the command again to go on)", EXIT_INTERRUPTED
    if isinstance(exc, OSError) and exc.errno in _OS_FIXES:
        where = f"{exc.filename}: " if exc.filename else ""
        return f"{where}{os.strerror(exc.errno)}; {_OS_FIXES[exc.errno]}", EXIT_FILE_SYSTEM
    if isinstance(exc, MemoryError):
        return "out of memory: close other programs, or lower the video's resolution or length", EXIT_FILE_SYSTEM
    detail = "".join(traceback.format_exception_only(type(exc), exc)).strip()
    return (f"internal error ({detail}); this is a bug in ClimbTime: please report it with the command you ran "
            "(CLIMBTIME_DEBUG=1 prints the traceback)"), EXIT_INTERNAL  # fmt: skip
