"""Sharing artefacts: thread counts (resource settings) are not in cache keys, while every setting
that changes a stage's output is; with a shared cache (``--cache``) two processes or two Dask
workers running the same clip into two run folders compute each artefact once, and a corrupted
cache entry is recomputed."""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
from collections import Counter
from pathlib import Path

from dask_cluster import dask_cluster

from pipeline.batch import ClipJob, run_batch
from pipeline.config import load_pipeline_config
from pipeline.runner import run_clip_into
from pipeline.runner._plan import keyed_settings, plan_stages
from pipeline.stages import STAGES

DEMO = Path(__file__).resolve().parents[2] / "pipeline" / "demo"


def _config(**pose2d):
    cfg = load_pipeline_config(DEMO / "run.yaml", wall=DEMO / "wall.yaml", climber=DEMO / "climber.yaml")
    return cfg.model_copy(update={"pose2d": cfg.pose2d.model_copy(update=pose2d)})


def _keys(cfg) -> dict[str, str]:
    sections = {name: getattr(cfg, name) for name in type(cfg).model_fields}
    return {p.spec.name: p.key for p in plan_stages(STAGES, sections, {"clip": "0" * 16})}


def test_threads_stay_out_of_the_keys_and_the_other_settings_stay_in():
    assert "threads" not in keyed_settings(_config().pose2d) and "detect_min_score" in keyed_settings(_config().pose2d)
    assert _keys(_config(threads=1)) == _keys(_config(threads=8))
    other = _keys(_config(detect_min_score=0.6))
    assert other["pose2d"] != _keys(_config())["pose2d"] and other["video"] == _keys(_config())["video"]


def test_two_runs_differing_only_in_threads_reuse_every_artefact(tmp_path):
    run = tmp_path / "run"
    first, _ = run_clip_into(run, _config(threads=1), DEMO / "clip.mp4")
    second, _ = run_clip_into(run, _config(threads=4), DEMO / "clip.mp4")
    assert {o.action for o in first} == {"computed"} and {o.action for o in second} == {"cached"}
    assert [o.key for o in first] == [o.key for o in second] and len(second) == len(STAGES)


# A shared cache (``--cache``): one computation of each artefact for every run folder that needs it.

_LINE = re.compile(r"^\s*(computed|cached)\s+(\w+)\s+[0-9a-f]{16}", re.MULTILINE)
INPUTS = [f"--{name}={DEMO / file}" for name, file in (("wall", "wall.yaml"), ("climber", "climber.yaml"),
                                                       ("config", "run.yaml"))]  # fmt: skip


def _same_bytes(one: Path, two: Path) -> None:
    """Every stage's files (manifests included) in ``one`` and ``two`` are byte for byte the same."""
    for stage in STAGES:
        files = sorted(p.relative_to(one / stage.name) for p in (one / stage.name).rglob("*") if p.is_file())
        assert files and files == sorted(p.relative_to(two / stage.name) for p in (two / stage.name).rglob("*")
                                         if p.is_file())  # fmt: skip
        for name in files:
            assert (one / stage.name / name).read_bytes() == (two / stage.name / name).read_bytes(), name


def test_two_climbtime_runs_of_one_clip_into_two_folders_compute_each_stage_once(tmp_path):
    """Two ``climbtime run`` at once with one cache (``--cache DIR``, and ``CLIMBTIME_CACHE=DIR``;
    stages in turn, as on a Dask worker): every stage computed by one of them, taken from the cache
    by the other. (Side by side, one process can compute a stage the other has claimed, rather than
    wait: see ``pipeline.cache._shared``.)"""
    command = [sys.executable, "-m", "pipeline", "run", str(DEMO / "clip.mp4"), *INPUTS]
    env = {**os.environ, "COLUMNS": "200", "CLIMBTIME_STAGE_WORKERS": "1"}
    env.pop("CLIMBTIME_CACHE", None)
    options = {1: (["--cache", str(tmp_path / "c")], env), 2: ([], {**env, "CLIMBTIME_CACHE": str(tmp_path / "c")})}
    runs = [subprocess.Popen([*command, "--out", str(tmp_path / f"run{k}"), *extra], stdout=subprocess.PIPE, text=True,
                             stderr=subprocess.STDOUT, env=e) for k, (extra, e) in options.items()]  # fmt: skip
    outputs = [run.communicate(timeout=600)[0] for run in runs]
    assert [run.returncode for run in runs] == [0, 0], outputs
    lines = [match for out in outputs for match in _LINE.findall(out)]
    assert Counter(stage for action, stage in lines if action == "computed") == {s.name: 1 for s in STAGES}, outputs
    assert Counter(action for action, _ in lines) == {"computed": len(STAGES), "cached": len(STAGES)}
    _same_bytes(tmp_path / "run1", tmp_path / "run2")


def test_two_dask_workers_on_two_copies_of_a_clip_compute_each_stage_once(tmp_path):
    """A batch of two identical clips (two names, one content) on two workers with one shared
    cache: the stages are computed once between them, and both reports hold the same data."""
    clips = []
    for name in ("monday", "tuesday"):
        clips.append(tmp_path / f"{name}.mp4")
        shutil.copy(DEMO / "clip.mp4", clips[-1])
    jobs = [ClipJob(c.stem, c, wall=DEMO / "wall.yaml", climber=DEMO / "climber.yaml", config=DEMO / "run.yaml")
            for c in clips]  # fmt: skip
    with dask_cluster(2, tmp_path / "cluster") as cluster:
        done = run_batch(jobs, tmp_path / "runs", scheduler=cluster.address, cache=tmp_path / "cache")
    assert [r.status for r in done.results] == ["ok", "ok"], [r.error for r in done.results]
    assert sum(r.computed for r in done.results) == len(STAGES) and sum(r.cached for r in done.results) == len(STAGES)
    assert len({r.worker for r in done.results}) == 2  # both workers ran a clip
    _same_bytes(tmp_path / "runs" / "monday", tmp_path / "runs" / "tuesday")


def test_a_corrupted_cache_entry_is_recomputed_and_every_run_folder_repaired(tmp_path):
    config = _config()
    run_clip_into(tmp_path / "run1", config, DEMO / "clip.mp4", cache=tmp_path / "cache")
    (entry,) = (tmp_path / "cache" / "pose2d").glob("[0-9a-f]*")
    (npz,) = entry.glob("*.npz")
    original, bad_inode = npz.read_bytes(), npz.stat().st_ino
    with open(npz, "r+b") as handle:  # in place: run1 holds a hard link to the same file
        handle.seek(len(original) // 2)
        handle.write(bytes([original[len(original) // 2] ^ 0xFF]))
    outcomes, _ = run_clip_into(tmp_path / "run2", config, DEMO / "clip.mp4", cache=tmp_path / "cache")
    assert {o.name: o.action for o in outcomes if o.action == "computed"} == {"pose2d": "computed"}
    assert npz.read_bytes() == original and npz.stat().st_ino != bad_inode  # a new, whole entry
    assert "corrupted" in _climbtime_status(tmp_path / "run1")["pose2d"]
    again, _ = run_clip_into(tmp_path / "run1", config, DEMO / "clip.mp4", cache=tmp_path / "cache")
    assert {o.action for o in again} == {"cached"}  # the run folder's bad copy replaced from the cache
    _same_bytes(tmp_path / "run1", tmp_path / "run2")


def _climbtime_status(run: Path) -> dict[str, str]:
    result = subprocess.run([sys.executable, "-m", "pipeline", "status", str(run), "--json"], capture_output=True,
                            text=True, timeout=300)  # fmt: skip
    return {row["stage"]: row["state"] for row in json.loads(result.stdout)}
