"""Content-addressed, atomically written, verified artefacts of pipeline stages."""

from pipeline.cache._artefact import Artefact
from pipeline.cache._hashing import hash_file, hash_json, stage_key
from pipeline.cache._manifest import MANIFEST_NAME, Manifest, read_manifest
from pipeline.cache._shared import CACHE_ENV, SharedCache, shared_cache
from pipeline.cache._stage import StageRun, StageSpec
from pipeline.cache._store import ArtefactStore
from pipeline.cache._verify import VerifyResult, verify_folder

__all__ = [
    "CACHE_ENV",
    "MANIFEST_NAME",
    "Artefact",
    "ArtefactStore",
    "Manifest",
    "SharedCache",
    "StageRun",
    "StageSpec",
    "VerifyResult",
    "hash_file",
    "hash_json",
    "read_manifest",
    "shared_cache",
    "stage_key",
    "verify_folder",
]
