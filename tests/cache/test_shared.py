"""The shared cache: one copy per key, published atomically, verified on every read, computed once
by processes that need it at the same time."""

from __future__ import annotations

import errno
import fcntl
import json
import os
import shutil
import socket
import subprocess
import sys
import threading
import time
from collections import Counter
from pathlib import Path

import pytest
from shared_cache_stages import CALLS_ENV, CHAIN, DIAMOND

from pipeline.cache import ArtefactStore, Manifest, SharedCache
from pipeline.errors import ArtefactError

HELPER = Path(__file__).with_name("shared_cache_stages.py")


def _manifest(stage: str, key: str) -> Manifest:
    return Manifest(stage=stage, key=key, version="1", inputs={}, config={}, libraries={}, wall_time_s=0.0,
                    created_utc="", files={})  # fmt: skip


def _compute(store: ArtefactStore, stage: str = "s", key: str = "k1", text: str = "data") -> Path:
    """What the runner does on a miss: get (None: compute, holding the claim), write, commit."""
    assert store.get(stage, key) is None
    with store.writing(stage, key) as tmp:
        (tmp / "out.csv").write_text(text)
        (tmp / "sub").mkdir()
        (tmp / "sub" / "arr.bin").write_bytes(text.encode() * 100)
        return store.commit(tmp, _manifest(stage, key)).path


def test_an_artefact_computed_in_one_run_folder_is_linked_into_another(tmp_path):
    with SharedCache(tmp_path / "cache") as cache:
        first = ArtefactStore(tmp_path / "run1", cache)
        made = _compute(first)
        assert not cache.holds("s", "k1")  # the commit released the claim
        entry = cache.folder("s", "k1")
        assert (entry / "out.csv").stat().st_ino == (made / "out.csv").stat().st_ino
        assert not (entry / "out.csv").stat().st_mode & 0o222  # entries are read-only
        second = ArtefactStore(tmp_path / "run2", cache).get("s", "k1")
    assert second is not None and second.path == tmp_path / "run2" / ".cache" / "s" / "k1"
    assert (second.path / "sub" / "arr.bin").stat().st_ino == (entry / "sub" / "arr.bin").stat().st_ino
    assert ArtefactStore(tmp_path / "run2").verify("s", "k1")  # the run folder is whole without the cache


def test_copies_where_hard_links_cannot_be_made(tmp_path, monkeypatch):
    def no_links(*args, **kwargs):
        raise OSError(errno.EXDEV, "Invalid cross-device link")

    monkeypatch.setattr(os, "link", no_links)
    with SharedCache(tmp_path / "cache") as cache:
        made = _compute(ArtefactStore(tmp_path / "run1", cache))
        copy = ArtefactStore(tmp_path / "run2", cache).get("s", "k1")
        entry = cache.folder("s", "k1")
    assert copy is not None
    for name in ("out.csv", "sub/arr.bin", "manifest.json"):
        assert (copy.path / name).read_bytes() == (entry / name).read_bytes() == (made / name).read_bytes()
        assert (copy.path / name).stat().st_ino != (entry / name).stat().st_ino


def _change_a_byte(entry: Path) -> None:
    path = entry / "sub" / "arr.bin"
    data = bytearray(path.read_bytes())
    data[7] ^= 1
    path.unlink()  # hard links: a changed file of the entry is a changed file of every run folder linked to it
    path.write_bytes(bytes(data))


CORRUPTIONS = {
    "a changed byte": _change_a_byte,
    "a truncated file": lambda e: ((e / "out.csv").chmod(0o644), os.truncate(e / "out.csv", 2)),
    "a missing file (half written)": lambda e: (e / "out.csv").unlink(),
    "no manifest (half copied)": lambda e: (e / "manifest.json").unlink(),
    "a file the manifest does not list": lambda e: (e / "planted.npz").write_bytes(b"x"),
    "a symbolic link": lambda e: ((e / "out.csv").unlink(), (e / "out.csv").symlink_to("/etc/hostname")),
}


@pytest.mark.parametrize("corrupt", CORRUPTIONS.values(), ids=CORRUPTIONS.keys())
def test_a_corrupted_or_half_written_entry_is_never_trusted_and_is_recomputed(tmp_path, corrupt):
    with SharedCache(tmp_path / "cache") as cache:
        _compute(ArtefactStore(tmp_path / "run1", cache))
        corrupt(cache.folder("s", "k1"))
        other = ArtefactStore(tmp_path / "run2", cache)
        assert other.get("s", "k1") is None  # recompute it
        assert cache.holds("s", "k1") and not cache.folder("s", "k1").exists()  # claimed, the bad entry gone
        assert not (tmp_path / "run2" / ".cache" / "s" / "k1").exists()
        _compute(other, text="data")
        third = ArtefactStore(tmp_path / "run3", cache).get("s", "k1")
    assert third is not None and (third.path / "out.csv").read_text() == "data"
    assert not [p.name for p in (tmp_path / "cache" / "s").iterdir() if p.name != "k1"]  # nothing left aside


def test_a_partial_entry_is_never_read(tmp_path):
    with SharedCache(tmp_path / "cache") as cache:
        _compute(ArtefactStore(tmp_path / "run1", cache))
        entry = cache.folder("s", "k1")
        entry.rename(entry.with_name(f".partial-k1-{socket.gethostname()}-{os.getpid()}-abcd1234"))
        assert ArtefactStore(tmp_path / "run2", cache).get("s", "k1") is None


def test_leftovers_of_killed_writers_on_this_host_are_removed(tmp_path):
    stage = tmp_path / "cache" / "s"
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    names = {
        "dead": f".partial-k1-{socket.gethostname()}-{dead.stdout.strip()}-aaaa0000",
        "alive": f".partial-k1-{socket.gethostname()}-{os.getpid()}-bbbb0000",
        "other host": f".partial-k1-elsewhere-{dead.stdout.strip()}-cccc0000",
    }
    for name in names.values():
        (stage / name).mkdir(parents=True)
    SharedCache(tmp_path / "cache").close()
    assert sorted(p.name for p in stage.iterdir()) == sorted([names["alive"], names["other host"]])


def test_a_failed_stage_releases_its_claim(tmp_path):
    with SharedCache(tmp_path / "cache") as mine:
        store = ArtefactStore(tmp_path / "run", mine)
        assert store.get("s", "k1") is None and mine.holds("s", "k1")
        with pytest.raises(RuntimeError, match="boom"), store.writing("s", "k1"):
            raise RuntimeError("boom")
        assert not mine.holds("s", "k1")
        with open(tmp_path / "cache" / ".locks" / "s" / "k1.lock") as lock:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)  # free: raises BlockingIOError if still held


def test_a_claim_is_waited_for_only_in_one_order(tmp_path):
    """Waiting for a key held elsewhere only while every claim held sorts before it: two processes
    can never wait for each other; else the claim is refused (the caller computes the artefact too)."""
    with SharedCache(tmp_path / "cache") as holder, SharedCache(tmp_path / "cache") as waiter:
        assert holder.claim("s", "k2")
        assert waiter.claim("s", "k3")
        start = time.monotonic()
        assert not waiter.claim("s", "k2")  # k2 sorts before k3, held by waiter: refused at once
        assert time.monotonic() - start < 0.2
        waiter.release("s", "k3")
        threading.Timer(0.4, holder.release, ("s", "k2")).start()
        assert waiter.claim("s", "k2")  # holding nothing now: it waits for the holder
        assert time.monotonic() - start >= 0.35


def test_a_cache_folder_that_cannot_be_made_is_an_artefact_error(tmp_path):
    (tmp_path / "file").write_text("")
    with pytest.raises(ArtefactError, match="cannot create the shared cache folder"):
        SharedCache(tmp_path / "file" / "cache")


@pytest.mark.parametrize(("graph", "workers"), [("chain", 1), ("diamond", 2)])
def test_two_processes_needing_the_same_artefacts_compute_each_once(tmp_path, graph, workers):
    """Two processes, started together, run the same clip into two run folders with one shared
    cache (the diamond side by side: two stages at once in each): every stage is computed once,
    and both run folders hold the same bytes."""
    clip, calls, go = tmp_path / "clip.bin", tmp_path / "calls.txt", tmp_path / "go"
    clip.write_bytes(b"the same clip for both")
    env = {**os.environ, CALLS_ENV: str(calls)}
    args = [str(clip), str(tmp_path / "cache"), graph, str(workers), str(go)]
    command = [[sys.executable, str(HELPER), str(tmp_path / f"run{k}"), *args] for k in (1, 2)]
    children = [subprocess.Popen(c, env=env, stdout=subprocess.PIPE) for c in command]
    time.sleep(1.0)  # both children imported and waiting
    go.write_text("")
    actions = [json.loads(child.communicate(timeout=120)[0]) for child in children]
    assert all(child.returncode == 0 for child in children)
    stages = [s.name for s in (CHAIN if graph == "chain" else DIAMOND)]
    assert Counter(line.split()[0] for line in calls.read_text().splitlines()) == dict.fromkeys(stages, 1)
    assert Counter(a for run in actions for a in run.values()) == {"computed": len(stages), "cached": len(stages)}
    for stage in stages:
        one, two = tmp_path / "run1" / stage, tmp_path / "run2" / stage
        assert sorted(p.name for p in one.iterdir()) == sorted(p.name for p in two.iterdir())
        for path in one.rglob("*"):
            if path.is_file():
                assert path.read_bytes() == (two / path.relative_to(one)).read_bytes()


def test_a_run_folder_that_cannot_take_the_files_leaves_the_entry_alone(tmp_path, monkeypatch):
    with SharedCache(tmp_path / "cache") as cache:
        _compute(ArtefactStore(tmp_path / "run1", cache))

        def disk_full(*args, **kwargs):
            raise OSError(errno.ENOSPC, "No space left on device")

        monkeypatch.setattr(os, "link", disk_full)
        monkeypatch.setattr(shutil, "copyfile", disk_full)
        with pytest.raises(OSError, match="No space left"):
            ArtefactStore(tmp_path / "run2", cache).get("s", "k1")
        monkeypatch.undo()
        assert not cache.holds("s", "k1") and ArtefactStore(tmp_path / "run3", cache).get("s", "k1") is not None
        assert not list((tmp_path / "run2" / ".cache" / "s").glob(".partial-*"))
