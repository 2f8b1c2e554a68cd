"""A content-addressed cache shared by run folders, processes and machines (one folder on shared storage).

Layout::

    CACHE/<stage>/<key>/             a complete artefact: its files + manifest.json (files read-only)
    CACHE/<stage>/.partial-<key>-<host>-<pid>-<id>
                                     one being published (or left by a killed writer): never read
    CACHE/.locks/<stage>/<key>.lock  the key's claim (``flock``): who holds it computes the artefact

A run folder keeps its own copy of every artefact it uses (``RUN/.cache``, hard links to the cache's
files where both lie on one file system, else copies), so it stays whole without the cache.

Publication is atomic: the files are linked or copied (and fsynced) into a ``.partial-*`` folder,
which the final ``rename`` makes visible, so a reader sees a complete entry or none. A reader trusts
nothing it has not verified: it links the entry's files into its run folder and checks every hash
against the manifest; an entry that fails (a file changed, missing or extra, a symbolic link, no
manifest) is discarded, only by the holder of the key's claim, and recomputed.

Claims make two processes that need the same missing artefact compute it once: the first takes the
key's lock and computes; the second waits for the lock, then finds the entry published. A process
that already holds claims waits only for keys that sort after all of them (one global order: no
two processes can wait for each other); for any other it takes the claim only if it is free, and if
it is not, computes the artefact too. Both then publish one copy: the second rename fails on the
complete entry in place, and its copy is dropped. So runs whose stages go in turn (a Dask worker's,
``CLIMBTIME_STAGE_WORKERS=1``) compute every artefact once; runs with stages side by side hold
several claims at once and can, when they interleave so, compute one artefact twice (the same
bytes, one copy kept).
"""

from __future__ import annotations

import fcntl
import logging
import os
import shutil
import socket
import stat
import uuid
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from pipeline.cache._verify import VerifyResult, verify_folder
from pipeline.errors import ArtefactError

__all__ = ["CACHE_ENV", "SharedCache", "shared_cache"]

_log = logging.getLogger(__name__)

#: Environment variable naming the shared cache folder (``--cache`` of ``climbtime run`` and ``batch``).
CACHE_ENV = "CLIMBTIME_CACHE"

_PARTIAL = ".partial-"
_DISCARDED = ".discarded-"
_LOCKS = ".locks"
_READ_ONLY = stat.S_IRUSR | stat.S_IRGRP | stat.S_IROTH


class SharedCache:
    """One process's handle on a shared cache folder: the claims it holds, released by :meth:`close`."""

    def __init__(self, root: Path) -> None:
        self.root = Path(root).resolve()
        try:
            (self.root / _LOCKS).mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise ArtefactError(f"--cache {root}: cannot create the shared cache folder ({exc.strerror}); "
                                "choose a writable folder") from None  # fmt: skip
        self._claims: dict[tuple[str, str], int] = {}  # (stage, key) -> the open lock file
        self.clean_partials()

    def folder(self, stage: str, key: str) -> Path:
        return self.root / stage / key

    def holds(self, stage: str, key: str) -> bool:
        return (stage, key) in self._claims

    def claim(self, stage: str, key: str) -> bool:
        """Take the key's claim: waiting for it where that cannot deadlock (every claim held sorts
        before this key), else only if it is free. False: another process holds it."""
        if self.holds(stage, key):
            return True
        path = self.root / _LOCKS / stage / f"{key}.lock"
        path.parent.mkdir(parents=True, exist_ok=True)
        handle = os.open(path, os.O_RDWR | os.O_CREAT, 0o666)
        wait = all(held < (stage, key) for held in self._claims)
        try:
            fcntl.flock(handle, fcntl.LOCK_EX if wait else fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(handle)
            return False
        except BaseException:
            os.close(handle)
            raise
        self._claims[(stage, key)] = handle
        return True

    def release(self, stage: str, key: str) -> None:
        handle = self._claims.pop((stage, key), None)
        if handle is not None:
            fcntl.flock(handle, fcntl.LOCK_UN)  # explicit: forked children hold copies of the descriptor
            os.close(handle)

    def close(self) -> None:
        """Release every claim this process still holds (a stage that failed, or never started)."""
        for stage, key in list(self._claims):
            self.release(stage, key)

    def fetch_into(self, stage: str, key: str, dest: Path) -> VerifyResult:
        """Link (or copy) the entry's files into the empty folder ``dest`` and verify them there;
        for hard links that verifies the entry's own files."""
        entry = self.folder(stage, key)
        if not entry.is_dir() or entry.is_symlink():
            return VerifyResult(False, "missing" if not entry.exists() else "the entry is not a folder")
        try:
            for path in sorted(entry.rglob("*")):
                if path.is_symlink():
                    return VerifyResult(False, f"{path.relative_to(entry)} is a symbolic link")
                target = dest / path.relative_to(entry)
                if path.is_dir():
                    target.mkdir()
                else:
                    _link_or_copy(path, target)
        except OSError:
            if not entry.is_dir():  # discarded while this process read it
                return VerifyResult(False, "missing")
            raise  # this side's trouble (a full or read-only run folder), not the entry's
        return verify_folder(dest, stage, key)

    def discard(self, stage: str, key: str) -> None:
        """Remove an entry that failed verification (only under its claim: never a fresh one)."""
        assert self.holds(stage, key)
        entry = self.folder(stage, key)
        if not entry.exists() and not entry.is_symlink():
            return
        _log.warning("shared cache: %s does not verify; it is recomputed", entry)
        aside = entry.with_name(f"{_DISCARDED}{key}-{uuid.uuid4().hex[:8]}")
        os.rename(entry, aside)  # readers see no entry at once, not a half-removed one
        _remove(aside)

    def publish(self, folder: Path, stage: str, key: str) -> None:
        """Publish the verified artefact ``folder`` (of a run folder) as the entry of ``key``, unless
        a complete entry is there already (another process published the same artefact)."""
        final = self.folder(stage, key)
        if final.is_dir() and not self.holds(stage, key):
            return  # published by another; whoever reads it verifies it
        tmp = final.with_name(f"{_PARTIAL}{key}-{_writer_tag()}")
        tmp.mkdir(parents=True)
        try:
            for path in sorted(folder.rglob("*")):
                target = tmp / path.relative_to(folder)
                if path.is_dir():
                    target.mkdir()
                else:
                    _link_or_copy(path, target)
                    target.chmod(_READ_ONLY)  # an entry is never written again (hard links: in the run folder too)
            _fsync_tree(tmp)
            self._rename_into_place(tmp, final, stage, key)
        finally:
            if tmp.exists():
                _remove(tmp)

    def _rename_into_place(self, tmp: Path, final: Path, stage: str, key: str) -> None:
        try:
            os.rename(tmp, final)
        except OSError:  # an entry is in place: keep it, unless it fails and we hold the claim
            if not self.holds(stage, key) or verify_folder(final, stage, key):
                return
            self.discard(stage, key)
            os.rename(tmp, final)
        _fsync_dir(final.parent)

    def clean_partials(self) -> int:
        """Remove what killed writers of this host left (a writer on another host is not seen
        from here: its leftovers stay, and are never read)."""
        removed = 0
        for path in self.root.glob(f"*/{_DISCARDED}*"):
            _remove(path)
            removed += 1
        for path in self.root.glob(f"*/{_PARTIAL}*"):
            parts = path.name.removeprefix(_PARTIAL).split("-")  # key, host (may hold dashes), pid, id
            host, pid = "-".join(parts[1:-2]), parts[-2] if len(parts) >= 4 else ""
            if host == _host() and pid.isdigit() and not _alive(int(pid)):
                _remove(path)
                removed += 1
        return removed

    def __enter__(self) -> SharedCache:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


@contextmanager
def shared_cache(root: Path | None) -> Iterator[SharedCache | None]:
    """The shared cache at ``root`` while the block runs (None: no shared cache); its claims are
    released on exit, whatever happened."""
    if root is None:
        yield None
        return
    with SharedCache(root) as cache:
        yield cache


def _host() -> str:
    return socket.gethostname().replace("/", "_") or "host"


def _writer_tag() -> str:
    return f"{_host()}-{os.getpid()}-{uuid.uuid4().hex[:8]}"


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _link_or_copy(source: Path, target: Path) -> None:
    """A hard link (no copy, same bytes), or a copy where links cannot be made (another file
    system, links not allowed)."""
    try:
        os.link(source, target, follow_symlinks=False)
    except OSError:
        shutil.copyfile(source, target, follow_symlinks=False)


def _remove(path: Path) -> None:
    if path.is_symlink() or path.is_file():
        path.unlink(missing_ok=True)
    else:
        shutil.rmtree(path, ignore_errors=True)


def _fsync_tree(folder: Path) -> None:
    # Copied data must reach the disk before the rename publishes the entry (links: already there).
    for path in folder.rglob("*"):
        if path.is_file():
            with open(path, "rb") as handle:
                os.fsync(handle.fileno())


def _fsync_dir(folder: Path) -> None:
    handle = os.open(folder, os.O_RDONLY)
    try:
        os.fsync(handle)
    finally:
        os.close(handle)
