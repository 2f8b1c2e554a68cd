"""The content-addressed artefact store of one run folder.

Layout::

    RUN/.cache/<stage>/<key>/          a complete artefact: its files + manifest.json
    RUN/.cache/<stage>/.partial-*      a stage being written (or killed halfway): never trusted
    RUN/<stage>                        symlink to the artefact of the latest run of that stage

An artefact becomes visible only by the final ``rename`` of its complete folder, after its
manifest (which lists the SHA-256 of every file) has been written, so a stage killed at any point
leaves nothing a later run would trust. Reading verifies every file hash.
"""

from __future__ import annotations

import os
import shutil
import uuid
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from pipeline.cache._artefact import Artefact
from pipeline.cache._hashing import hash_file
from pipeline.cache._manifest import MANIFEST_NAME, Manifest, read_manifest
from pipeline.errors import ArtefactError

__all__ = ["ArtefactStore", "VerifyResult"]

_PARTIAL = ".partial-"


class VerifyResult:
    """Outcome of checking one cached artefact: ``ok`` or a reason why it cannot be trusted."""

    def __init__(self, ok: bool, reason: str = "") -> None:
        self.ok = ok
        self.reason = reason

    def __bool__(self) -> bool:
        return self.ok


class ArtefactStore:
    """Reads, verifies and atomically writes the artefacts of one run folder."""

    def __init__(self, run_dir: Path) -> None:
        self.run_dir = Path(run_dir)
        self.cache_dir = self.run_dir / ".cache"

    def folder(self, stage: str, key: str) -> Path:
        return self.cache_dir / stage / key

    def verify(self, stage: str, key: str) -> VerifyResult:
        """Check that the artefact exists, its manifest matches, and every file hash agrees."""
        folder = self.folder(stage, key)
        if not folder.is_dir():
            return VerifyResult(False, "missing")
        try:
            manifest = read_manifest(folder)
        except ArtefactError as exc:
            return VerifyResult(False, str(exc))
        if manifest.key != key or manifest.stage != stage:
            return VerifyResult(False, "manifest names another artefact")
        for name, digest in manifest.files.items():
            path = folder / name
            if not path.is_file() or hash_file(path) != digest:
                return VerifyResult(False, f"file {name} is missing or its hash does not match")
        return VerifyResult(True)

    def get(self, stage: str, key: str) -> Artefact | None:
        """The verified artefact, or None. A corrupted one is deleted so that it is recomputed."""
        result = self.verify(stage, key)
        if result:
            return Artefact(stage=stage, key=key, path=self.folder(stage, key))
        if result.reason != "missing":
            shutil.rmtree(self.folder(stage, key), ignore_errors=True)
        return None

    def manifest(self, stage: str, key: str) -> Manifest:
        return read_manifest(self.folder(stage, key))

    @contextmanager
    def writing(self, stage: str, key: str) -> Iterator[Path]:
        """Yield an empty temporary folder; on success the caller's files become the artefact.

        The caller writes its files, then :meth:`commit` seals it. On any exception the
        temporary folder is removed; on SIGKILL it stays behind as ``.partial-*`` and is ignored.
        """
        parent = self.cache_dir / stage
        parent.mkdir(parents=True, exist_ok=True)
        tmp = parent / f"{_PARTIAL}{key}-{uuid.uuid4().hex[:8]}"
        tmp.mkdir()
        try:
            yield tmp
        finally:
            if tmp.exists():
                shutil.rmtree(tmp, ignore_errors=True)

    def commit(self, tmp: Path, manifest: Manifest) -> Artefact:
        """Hash the files of ``tmp``, write the manifest last, then rename into place."""
        files = {
            str(p.relative_to(tmp)): hash_file(p)
            for p in sorted(tmp.rglob("*"))
            if p.is_file() and p.name != MANIFEST_NAME
        }
        sealed = manifest.model_copy(update={"files": files})
        sealed.write(tmp)
        _fsync_tree(tmp)
        final = self.folder(manifest.stage, manifest.key)
        if final.exists():
            shutil.rmtree(final)
        os.rename(tmp, final)
        return Artefact(stage=manifest.stage, key=manifest.key, path=final)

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
        """Remove leftovers of killed stages; returns how many were removed."""
        leftovers = list(self.cache_dir.glob(f"*/{_PARTIAL}*")) if self.cache_dir.is_dir() else []
        for path in leftovers:
            shutil.rmtree(path, ignore_errors=True)
        return len(leftovers)


def _fsync_tree(folder: Path) -> None:
    # Data must reach the disk before the rename publishes the artefact.
    for path in folder.rglob("*"):
        if path.is_file():
            with open(path, "rb") as handle:
                os.fsync(handle.fileno())
