"""The artefact store: atomic publication, verification, partial outputs never trusted."""

from __future__ import annotations

from pathlib import Path

import pytest

from pipeline.cache import ArtefactStore, Manifest, hash_json, stage_key


def _manifest(stage: str, key: str) -> Manifest:
    return Manifest(
        stage=stage, key=key, version="1", inputs={}, config={}, libraries={}, wall_time_s=0.0, created_utc="", files={}
    )


def test_commit_publishes_and_verifies(tmp_path: Path):
    store = ArtefactStore(tmp_path)
    with store.writing("s", "k1") as tmp:
        (tmp / "x.json").write_text("{}")
        (tmp / "sub").mkdir()
        (tmp / "sub" / "y.csv").write_text("a,b\n")
        artefact = store.commit(tmp, _manifest("s", "k1"))
    assert store.verify("s", "k1")
    assert set(store.manifest("s", "k1").files) == {"x.json", "sub/y.csv"}
    assert store.link(artefact).resolve() == artefact.path.resolve()
    assert store.linked_key("s") == "k1"


def test_failed_stage_leaves_nothing(tmp_path: Path):
    store = ArtefactStore(tmp_path)
    with pytest.raises(RuntimeError, match="boom"), store.writing("s", "k1") as tmp:
        (tmp / "x.json").write_text("{")
        raise RuntimeError("boom")
    assert not store.verify("s", "k1") and not list((tmp_path / ".cache" / "s").iterdir())


def test_partial_and_corrupted_artefacts_are_not_trusted(tmp_path: Path):
    store = ArtefactStore(tmp_path)
    partial = tmp_path / ".cache" / "s" / ".partial-k1-dead"
    partial.mkdir(parents=True)
    (partial / "x.json").write_text("{}")
    assert store.get("s", "k1") is None and store.clean_partials() == 1
    with store.writing("s", "k2") as tmp:
        (tmp / "x.json").write_text("{}")
        store.commit(tmp, _manifest("s", "k2"))
    (tmp_path / ".cache" / "s" / "k2" / "x.json").write_text("{ }")
    result = store.verify("s", "k2")
    assert not result and "hash does not match" in result.reason
    assert store.get("s", "k2") is None and not (tmp_path / ".cache" / "s" / "k2").exists()


def test_keys_depend_on_every_ingredient():
    base = stage_key("s", "1", {"a": "x"}, {"s": {"p": 1}})
    assert base == stage_key("s", "1", {"a": "x"}, {"s": {"p": 1}})
    assert (
        len(
            {
                base,
                stage_key("s", "2", {"a": "x"}, {"s": {"p": 1}}),
                stage_key("s", "1", {"a": "y"}, {"s": {"p": 1}}),
                stage_key("s", "1", {"a": "x"}, {"s": {"p": 2}}),
            }
        )
        == 4
    )
    assert hash_json({"b": 1, "a": 2}) == hash_json({"a": 2, "b": 1})
