"""Where the shipped contact model lives and its digest, without the contact code's libraries: the
stage declarations (``pipeline.stages``) put the digest in the contacts stage's version, and they
are imported before any stage runs (scipy.special, which the model's chain needs, took ~0.1 s of
every command's start)."""

from __future__ import annotations

import hashlib
from pathlib import Path

__all__ = ["DEFAULT_MODEL_PATH", "model_digest"]

DEFAULT_MODEL_PATH = Path(__file__).with_name("contact_model.json")


def model_digest(path: Path | None = None) -> str:
    """First 12 hex digits of the SHA-256 of the model file (default: the shipped one)."""
    return hashlib.sha256((DEFAULT_MODEL_PATH if path is None else Path(path)).read_bytes()).hexdigest()[:12]
