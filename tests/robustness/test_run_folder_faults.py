"""Faults in the run folder (issue 18): nothing wrong is trusted, status only reads, partial
artefacts belong to their writer, and concurrent runs of one clip into one folder are safe."""

from __future__ import annotations

import hashlib
import os
import random
import re
import resource
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from pipeline.cache import ArtefactStore
from pipeline.cache._manifest import Manifest

ROOT = Path(__file__).resolve().parents[2]
DEMO = ROOT / "fixtures" / "demo"


def _publish(store: ArtefactStore, stage: str = "s", key: str = "k1", text: str = "data") -> Path:
    with store.writing(stage, key) as tmp:
        (tmp / "out.csv").write_text(text)
        manifest = Manifest(stage=stage, key=key, version="1", inputs={}, config={}, libraries={}, wall_time_s=0.0,
                            created_utc="", files={})  # fmt: skip
        return store.commit(tmp, manifest).path


def test_a_file_the_manifest_does_not_list_is_not_trusted(tmp_path):
    store = ArtefactStore(tmp_path)
    folder = _publish(store)
    assert store.verify("s", "k1")
    (folder / "extra.npz").write_bytes(b"planted")
    result = store.verify("s", "k1")
    assert not result and "extra.npz is not in the manifest" in result.reason
    assert store.get("s", "k1") is None and not folder.exists()  # removed, so it is recomputed


def test_symbolic_links_in_an_artefact_are_refused_and_never_followed(tmp_path):
    store = ArtefactStore(tmp_path / "run")
    folder = _publish(store)
    outside = tmp_path / "precious.csv"
    outside.write_text("keep me")
    (folder / "out.csv").unlink()
    (folder / "out.csv").symlink_to(outside)
    assert "symbolic link" in store.verify("s", "k1").reason
    # the whole artefact folder replaced by a link to a folder outside the run
    target = tmp_path / "elsewhere"
    target.mkdir()
    (target / "keep.txt").write_text("keep")
    store.get("s", "k1")
    folder.symlink_to(target, target_is_directory=True)
    assert "symbolic link" in store.verify("s", "k1").reason
    assert store.get("s", "k1") is None  # the link is removed, not what it points to
    assert not folder.is_symlink() and (target / "keep.txt").read_text() == "keep" and outside.read_text() == "keep me"
    assert store.verify("s", "k1").reason == "missing"
    _publish(store)  # and the stage can publish again
    assert store.verify("s", "k1")


def test_a_second_writer_of_the_same_artefact_keeps_the_first(tmp_path):
    store = ArtefactStore(tmp_path)
    first = _publish(store)
    inode = first.stat().st_ino
    second = _publish(store)  # same key, same content: another process computed it too
    assert second == first and first.stat().st_ino == inode and store.verify("s", "k1")
    assert not list((tmp_path / ".cache" / "s").glob(".partial-*"))


def test_a_forced_recompute_replaces_the_artefact(tmp_path):
    store = ArtefactStore(tmp_path)
    first = _publish(store, text="old")
    with store.writing("s", "k1") as tmp:
        (tmp / "out.csv").write_text("new")
        manifest = Manifest(stage="s", key="k1", version="1", inputs={}, config={}, libraries={}, wall_time_s=0.0,
                            created_utc="", files={})  # fmt: skip
        store.commit(tmp, manifest, replace=True)
    assert (first / "out.csv").read_text() == "new" and store.verify("s", "k1")


def test_partials_are_removed_only_once_their_writer_is_gone(tmp_path):
    store = ArtefactStore(tmp_path)
    parent = tmp_path / ".cache" / "s"
    parent.mkdir(parents=True)
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    gone = parent / f".partial-k1-{int(dead.stdout)}-abcd1234"
    alive = parent / f".partial-k2-{os.getppid()}-abcd1234"  # our parent process: alive
    legacy = parent / ".partial-k3-abcd1234"  # an older version's name, no pid: a leftover
    for p in (gone, alive, legacy):
        p.mkdir()
    assert store.clean_partials() == 2
    assert alive.exists() and not gone.exists() and not legacy.exists()


def _climbtime(*args: str, **kw) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "pipeline", *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, **kw)  # fmt: skip


def _data_files(run: Path) -> dict[str, str]:
    """SHA-256 of every data file (arrays and tables) of the run's linked artefacts."""
    out = {}
    for link in sorted(p for p in run.iterdir() if p.is_symlink()):
        for f in sorted(link.resolve().rglob("*")):
            if f.suffix in (".npz", ".csv", ".ply") and f.is_file():
                out[f"{link.name}/{f.relative_to(link.resolve())}"] = hashlib.sha256(f.read_bytes()).hexdigest()
    return out


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> tuple[dict[str, str], dict[str, float]]:
    """An uninterrupted demo run: its data files' hashes and each stage's time (s)."""
    run = tmp_path_factory.mktemp("single") / "run"
    done = _climbtime("demo", "--out", str(run))
    _, err = done.communicate(timeout=600)
    assert done.returncode == 0, err
    times = {m[1]: float(m[2]) for m in re.finditer(r"computed\s+(\w+)\s+\w+\s+\(([\d.]+) s\)", err)}
    return _data_files(run), times


@pytest.fixture(scope="module")
def single_run(reference) -> dict[str, str]:
    return reference[0]


@pytest.mark.parametrize("n", [2, 4])
def test_concurrent_runs_into_one_folder_wait_and_equal_a_single_run(n, tmp_path, single_run):
    run = tmp_path / "run"
    procs = [_climbtime("demo", "--out", str(run)) for _ in range(n)]
    results = [p.communicate(timeout=900) for p in procs]
    for p, (_, err) in zip(procs, results, strict=True):
        assert p.returncode == 0 and "Traceback" not in err, err
    assert any("waiting for another climbtime command" in err for _, err in results)
    assert _data_files(run) == single_run and single_run
    assert not list((run / ".cache").glob("*/.partial-*"))


def test_status_only_reads_and_names_a_corrupted_artefact(tmp_path, single_run):
    run = tmp_path / "run"
    done = _climbtime("demo", "--out", str(run))
    assert done.communicate(timeout=600) and done.returncode == 0
    before = {p: (p.stat().st_mtime_ns, p.stat().st_size) for p in run.rglob("*") if p.is_file()}
    npz = next((run / "contacts").resolve().glob("*.npz"))
    npz.write_bytes(npz.read_bytes() + b"x")  # a corrupted artefact
    status = _climbtime("status", str(run))
    out, err = status.communicate(timeout=120)
    assert status.returncode == 0, err
    assert "corrupted" in out + err
    after = {p: (p.stat().st_mtime_ns, p.stat().st_size) for p in run.rglob("*") if p.is_file()}
    assert {p for p in after if after[p] != before.get(p)} == {npz}  # status wrote nothing


def test_sigkill_inside_every_stage_then_a_rerun_equals_an_uninterrupted_run(tmp_path, reference):
    """For each stage in turn: start the demo, wait until the stage before it is done, kill the
    process (SIGKILL) at a random moment of the stage's usual time, then run again."""
    files, times = reference
    stages = list(times)
    assert len(stages) >= 8, times
    rng = random.Random(18)
    for k, stage in enumerate(stages):
        run = tmp_path / stage
        proc = _climbtime("demo", "--out", str(run))
        if k > 0:  # the stage before it reports "computed" when it is done
            for line in proc.stderr:
                if re.search(rf"computed\s+{stages[k - 1]}\b", line):
                    break
        time.sleep(rng.uniform(0.0, max(times[stage], 0.05)))
        proc.send_signal(signal.SIGKILL)
        proc.communicate(timeout=60)
        rerun = _climbtime("demo", "--out", str(run))
        _, err = rerun.communicate(timeout=600)
        assert rerun.returncode == 0 and "Traceback" not in err, (stage, err)
        assert _data_files(run) == files, stage


def test_a_file_size_limit_is_a_clear_error_and_nothing_half_written_stays(tmp_path, single_run):
    """Writing past ``ulimit -f`` (the disk full, as far as the process can tell) fails with exit 5
    and a message; a re-run without the limit completes and equals a single run."""
    run = tmp_path / "run"
    limit = lambda: resource.setrlimit(resource.RLIMIT_FSIZE, (150_000, 150_000))  # noqa: E731
    limited = _climbtime("demo", "--out", str(run), preexec_fn=limit)
    _, err = limited.communicate(timeout=600)
    assert limited.returncode == 5 and "file-size limit" in err and "Traceback" not in err, err
    again = _climbtime("demo", "--out", str(run))
    _, err = again.communicate(timeout=600)
    assert again.returncode == 0, err
    assert _data_files(run) == single_run


def test_a_failed_optimize_leaves_the_earlier_results_whole(tmp_path):
    out = tmp_path / "opt"
    route = ROOT / "fixtures" / "routes" / "boulder_deadpoint.yaml"
    first = _climbtime("optimize", str(route), "--out", str(out))
    assert first.communicate(timeout=600) and first.returncode == 0
    before = {p: p.read_bytes() for p in out.rglob("*") if p.is_file()}
    far = yaml.safe_load(route.read_text())
    far["holds"][3]["position"] = [0.25, 9.0, 0.04]  # a hand hold 9 m up: unreachable
    bad = tmp_path / "far.yaml"
    bad.write_text(yaml.safe_dump(far))
    failed = _climbtime("optimize", str(bad), "--out", str(out))
    _, err = failed.communicate(timeout=600)
    assert failed.returncode == 4 and "unreachable" in err, err
    assert {p: p.read_bytes() for p in out.rglob("*") if p.is_file()} == before
