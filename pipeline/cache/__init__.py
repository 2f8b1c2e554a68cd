"""Content-addressed, atomically written, verified artefacts of pipeline stages."""

from pipeline.cache._artefact import Artefact
from pipeline.cache._hashing import hash_file, hash_json, stage_key
from pipeline.cache._manifest import MANIFEST_NAME, Manifest, read_manifest
from pipeline.cache._stage import StageRun, StageSpec
from pipeline.cache._store import ArtefactStore, VerifyResult

__all__ = [
    "MANIFEST_NAME",
    "Artefact",
    "ArtefactStore",
    "Manifest",
    "StageRun",
    "StageSpec",
    "VerifyResult",
    "hash_file",
    "hash_json",
    "read_manifest",
    "stage_key",
]
