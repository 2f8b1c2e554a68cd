"""The content-addressed artefact store of one run folder.

Layout::

    RUN/.cache/<stage>/<key>/          a complete artefact: its files + manifest.json
    RUN/.cache/<stage>/.partial-*      a stage being written (or killed halfway): never trusted;
                                       named with its writer's pid, removed only once that process is gone
    RUN/<stage>                        symlink to the artefact of the latest run of that stage

An artefact becomes visible only by the final ``rename`` of its complete folder, after its
manifest (which lists the SHA-256 of every file) has been written, so a stage killed at any point
leaves nothing a later run would trust. Reading verifies every file hash, and refuses an artefact
with a symbolic link in it (never followed out of the run folder) or a file its manifest does not
list. Two processes that compute the same artefact publish one: the second finds the first's
complete artefact in place, verifies it and drops its own copy (keys are content addresses).

With a shared cache (:class:`~pipeline.cache.SharedCache`, ``--cache DIR``) an artefact missing
here is taken from the cache (linked or copied into ``RUN/.cache``, verified), and one computed
here is published to it; a miss in both takes the key's claim, so that another process needing
the same artefact waits for this one instead of computing it too.

A run folder's files are not fsynced before the rename (the shared cache's entries are, for
the other machines that read them): that check on read is what makes an artefact trusted,
so one whose data a power cut lost (empty or stale files under a published name) fails it and is
recomputed. An fsync per artefact cost 8-40 ms per stage and 80-100 ms for the report (5 MB, with
plotly.js) on the 2-core machine's disk, ~0.25 s of the demo's 3 s run, all of it on the critical path.
"""

from __future__ import annotations

import logging
import os
import shutil
import uuid
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from pipeline.cache._artefact import Artefact
from pipeline.cache._hashing import hash_file
from pipeline.cache._manifest import MANIFEST_NAME, Manifest, read_manifest
from pipeline.cache._shared import SharedCache
from pipeline.cache._verify import VerifyResult, verify_folder
from pipeline.errors import ArtefactError

__all__ = ["ArtefactStore", "VerifyResult"]

_log = logging.getLogger(__name__)

_PARTIAL = ".partial-"


class ArtefactStore:
    """Reads, verifies and atomically writes the artefacts of one run folder (and, with ``shared``,
    takes them from and publishes them to a shared cache)."""

    def __init__(self, run_dir: Path, shared: SharedCache | None = None) -> None:
        self.run_dir = Path(run_dir)
        self.cache_dir = self.run_dir / ".cache"
        self.shared = shared

    def folder(self, stage: str, key: str) -> Path:
        return self.cache_dir / stage / key

    def verify(self, stage: str, key: str) -> VerifyResult:
        """Check that the artefact exists, its manifest matches, and every file hash agrees."""
        return verify_folder(self.folder(stage, key), stage, key)

    def get(self, stage: str, key: str) -> Artefact | None:
        """The verified artefact, or None. A corrupted one is deleted so that it is recomputed.

        With a shared cache, an artefact missing here comes from there; None then means the
        caller computes it, holding the key's claim if it could take it (``SharedCache.claim``):
        :meth:`commit` publishes it and releases the claim, a failed stage (:meth:`writing`) releases it.
        """
        result = self.verify(stage, key)
        if result:
            return Artefact(stage=stage, key=key, path=self.folder(stage, key))
        if result.reason != "missing":
            _remove(self.folder(stage, key))
        return None if self.shared is None else self._from_shared(stage, key)

    def _from_shared(self, stage: str, key: str) -> Artefact | None:
        shared = self.shared
        found = self._import(stage, key)
        if found is not None:  # (published by another, even while this process held the claim)
            shared.release(stage, key)
            return found
        if shared.holds(stage, key) or not shared.claim(stage, key):  # not claimed: another computes it, this one too
            return None
        found = self._import(stage, key)  # published while this process waited for the claim
        if found is not None:
            shared.release(stage, key)
            return found
        shared.discard(stage, key)  # a corrupted or half-copied entry, if any: this process recomputes it
        return None

    def _import(self, stage: str, key: str) -> Artefact | None:
        """The shared cache's entry, verified, as this run folder's artefact (None: none that verifies)."""
        if not self.shared.folder(stage, key).is_dir():
            return None
        parent = self.cache_dir / stage
        parent.mkdir(parents=True, exist_ok=True)
        tmp = parent / f"{_PARTIAL}{key}-{os.getpid()}-{uuid.uuid4().hex[:8]}"
        tmp.mkdir()
        try:
            if not self.shared.fetch_into(stage, key, tmp):
                return None
            _remove(self.folder(stage, key))  # the run folder is locked: nothing else writes here
            os.rename(tmp, self.folder(stage, key))
        finally:
            if tmp.exists():
                shutil.rmtree(tmp, ignore_errors=True)
        return Artefact(stage=stage, key=key, path=self.folder(stage, key))

    def manifest(self, stage: str, key: str) -> Manifest:
        return read_manifest(self.folder(stage, key))

    @contextmanager
    def writing(self, stage: str, key: str) -> Iterator[Path]:
        """Yield an empty temporary folder; on success the caller's files become the artefact.

        The caller writes its files, then :meth:`commit` seals it. On any exception the
        temporary folder is removed (and the shared cache's claim on the key released: another
        process may compute it); on SIGKILL it stays behind as ``.partial-*`` and is ignored.
        """
        parent = self.cache_dir / stage
        parent.mkdir(parents=True, exist_ok=True)
        tmp = parent / f"{_PARTIAL}{key}-{os.getpid()}-{uuid.uuid4().hex[:8]}"
        tmp.mkdir()
        try:
            yield tmp
        finally:
            if tmp.exists():
                shutil.rmtree(tmp, ignore_errors=True)
                if self.shared is not None:
                    self.shared.release(stage, key)

    def commit(self, tmp: Path, manifest: Manifest, *, replace: bool = False) -> Artefact:
        """Hash the files of ``tmp``, write the manifest last, then rename into place. An artefact
        already in place that verifies is kept (another process published the same one), unless
        ``replace`` (a forced recompute)."""
        files = {
            str(p.relative_to(tmp)): hash_file(p)
            for p in sorted(tmp.rglob("*"))
            if p.is_file() and p.name != MANIFEST_NAME
        }
        sealed = manifest.model_copy(update={"files": files})
        sealed.write(tmp)
        final = self.folder(manifest.stage, manifest.key)
        if replace:
            _remove(final)
        for _ in range(3):
            try:
                os.rename(tmp, final)
                break
            except OSError:  # in place already: another process published it, or a corrupted one
                if self.verify(manifest.stage, manifest.key):
                    shutil.rmtree(tmp, ignore_errors=True)
                    break
                _remove(final)
        else:
            raise ArtefactError(f"{final}: cannot publish the artefact (something keeps replacing it); "
                                "make sure one run at a time writes this run folder")  # fmt: skip
        if self.shared is not None:
            self._share(final, manifest.stage, manifest.key)
        return Artefact(stage=manifest.stage, key=manifest.key, path=final)

    def _share(self, folder: Path, stage: str, key: str) -> None:
        """Publish to the shared cache and release the claim. The run has its artefact either way:
        a cache that cannot take it (full, read-only) costs the other runs a recompute, not this one."""
        try:
            self.shared.publish(folder, stage, key)
        except OSError as exc:
            _log.warning("shared cache %s: cannot publish %s/%s (%s); other runs will compute it",
                         self.shared.root, stage, key, exc)  # fmt: skip
        finally:
            self.shared.release(stage, key)

    def link(self, artefact: Artefact) -> Path:
        """Point ``RUN/<stage>`` at the artefact (atomic symlink replacement)."""
        link = self.run_dir / artefact.stage
        tmp = self.run_dir / f".{artefact.stage}.link-{uuid.uuid4().hex[:8]}"
        os.symlink(os.path.relpath(artefact.path, self.run_dir), tmp)
        os.replace(tmp, link)
        return link

    def linked_key(self, stage: str) -> str | None:
        """Key of the artefact ``RUN/<stage>`` points at, if any."""
        link = self.run_dir / stage
        return Path(os.readlink(link)).name if link.is_symlink() else None

    def clean_partials(self) -> int:
        """Remove leftovers of killed stages (their writer is gone); returns how many were removed."""
        leftovers = list(self.cache_dir.glob(f"*/{_PARTIAL}*")) if self.cache_dir.is_dir() else []
        gone = [path for path in leftovers if not _writer_alive(path.name)]
        for path in gone:
            _remove(path)
        return len(gone)


def _writer_alive(partial_name: str) -> bool:
    """Whether the process that named a ``.partial-<key>-<pid>-<id>`` folder still runs (this
    one's own folders count as alive; a name without a pid is a leftover of an older version)."""
    parts = partial_name.removeprefix(_PARTIAL).split("-")
    if len(parts) < 3 or not parts[-2].isdigit():
        return False
    pid = int(parts[-2])
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's process: alive
        return True
    return True


def _remove(path: Path) -> None:
    """Remove a folder, or a symbolic link in its place (never what the link points to)."""
    if path.is_symlink() or path.is_file():
        path.unlink(missing_ok=True)
    else:
        shutil.rmtree(path, ignore_errors=True)
