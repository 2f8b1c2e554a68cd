"""Verifying an artefact folder: its manifest names it, and every file is listed and hashes right."""

from __future__ import annotations

from pathlib import Path

from pipeline.cache._hashing import hash_file
from pipeline.cache._manifest import MANIFEST_NAME, read_manifest
from pipeline.errors import ArtefactError

__all__ = ["VerifyResult", "verify_folder"]


class VerifyResult:
    """Outcome of checking one cached artefact: ``ok`` or a reason why it cannot be trusted."""

    def __init__(self, ok: bool, reason: str = "") -> None:
        self.ok = ok
        self.reason = reason

    def __bool__(self) -> bool:
        return self.ok


def verify_folder(folder: Path, stage: str, key: str) -> VerifyResult:
    """Check that ``folder`` holds the artefact ``stage``/``key``: a manifest naming it, no file it
    does not list, no symbolic link, and every file's SHA-256 as listed."""
    if folder.is_symlink():
        return VerifyResult(False, "the artefact folder is a symbolic link")
    if not folder.is_dir():
        return VerifyResult(False, "missing")
    try:
        manifest = read_manifest(folder)
    except ArtefactError as exc:
        return VerifyResult(False, str(exc))
    if manifest.key != key or manifest.stage != stage:
        return VerifyResult(False, "manifest names another artefact")
    for path in folder.rglob("*"):
        name = str(path.relative_to(folder))
        if path.is_symlink():
            return VerifyResult(False, f"{name} is a symbolic link")
        if path.is_file() and name != MANIFEST_NAME and name not in manifest.files:
            return VerifyResult(False, f"file {name} is not in the manifest")
    for name, digest in manifest.files.items():
        path = folder / name
        if not path.is_file() or hash_file(path) != digest:
            return VerifyResult(False, f"file {name} is missing or its hash does not match")
    return VerifyResult(True)
