"""``climbtime batch`` and ``climbtime sweep`` on a real Dask cluster (issue 21): a scheduler and two
workers started here, a worker killed mid-batch, a failing clip among good ones, per-clip inputs
from a CSV list, and a sweep on a small grid. Every report equals a single-process run's."""

from __future__ import annotations

import csv
import json
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
import yaml
from dask_cluster import dask_cluster

from pipeline.api import run_clip
from pipeline.batch import ClipJob, machine_cores, run_batch, run_data, run_sweep
from pipeline.stages import STAGES

ROOT = Path(__file__).resolve().parents[2]
DEMO = ROOT / "pipeline" / "demo"
DEADPOINT = ROOT / "fixtures" / "routes" / "boulder_deadpoint.yaml"
INPUTS = {"wall": DEMO / "wall.yaml", "climber": DEMO / "climber.yaml", "config": DEMO / "run.yaml"}


def _climbtime(*args: str, cwd: Path = ROOT) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "pipeline", *args], capture_output=True, text=True, cwd=cwd,
                          timeout=600)  # fmt: skip


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> dict:
    """The demo clip run in this process, the way ``climbtime run`` does it: the data to match."""
    run = run_clip(DEMO / "clip.mp4", tmp_path_factory.mktemp("single") / "run", **INPUTS)
    return run_data(run.path)


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    with dask_cluster(2, tmp_path_factory.mktemp("cluster")) as running:
        yield running


def _rows(path: Path) -> dict[str, dict[str, str]]:
    with open(path, newline="") as handle:
        return {row["name"]: row for row in csv.DictReader(handle)}


def test_a_batch_from_a_clip_list_through_an_existing_scheduler(tmp_path, cluster, reference):
    """Per-clip wall/climber/config columns, relative to the list; a clip that is not a video fails
    with its message and exit code and the others finish; summary.csv and index.html at the end."""
    clips = tmp_path / "clips"
    clips.mkdir()
    shutil.copy(DEMO / "clip.mp4", clips / "evening.mp4")
    (clips / "broken.mp4").write_text("not a video")
    (clips / "heavy.yaml").write_text("mass_kg: 80\nheight_m: 1.75\n")
    listing = clips / "clips.csv"
    listing.write_text(
        "clip,name,wall,climber,config\n"
        f"evening.mp4,first,{DEMO / 'wall.yaml'},{DEMO / 'climber.yaml'},{DEMO / 'run.yaml'}\n"
        f"evening.mp4,heavy,{DEMO / 'wall.yaml'},heavy.yaml,{DEMO / 'run.yaml'}\n"
        f"broken.mp4,broken,{DEMO / 'wall.yaml'},,\n"
    )
    out = tmp_path / "runs"
    done = _climbtime("batch", "--list", str(listing), "--out", str(out), "--scheduler", cluster.address)
    assert done.returncode == 3, done.stderr  # the broken clip's code: bad input
    assert "Traceback" not in done.stderr and "2 of 3 clip(s) done" in done.stderr, done.stderr
    rows = _rows(out / "summary.csv")
    assert [rows[n]["status"] for n in ("first", "heavy", "broken")] == ["ok", "ok", "failed"]
    assert rows["broken"]["exit_code"] == "3" and "not a readable video" in rows["broken"]["error"]
    assert not (out / "broken").exists()  # a clip that failed before any artefact leaves no run folder
    assert rows["heavy"]["climber"] == str(clips / "heavy.yaml") and rows["broken"]["climber"] == ""
    assert {rows[n]["worker"] for n in rows} <= set(cluster.workers)
    # two one-thread workers on this host share its cores: each run's thread budget is its half
    assert {rows[n]["threads"] for n in rows} == {str(max(1, machine_cores() // 2))}
    assert run_data(out / "first") == reference  # the same numbers as a single-process run
    heavy = yaml.safe_load((out / "heavy" / "config.yaml").read_text())
    assert heavy["climber"]["mass_kg"] == 80 and run_data(out / "heavy") != reference
    index = (out / "index.html").read_text()
    for name in ("first", "heavy"):
        assert f'href="{name}/report/index.html"' in index and (out / name / "report" / "index.html").is_file()
    assert "exit 3: " in index and "not a readable video" in index
    again = _climbtime("batch", "--list", str(listing), "--out", str(out), "--scheduler", cluster.address)
    rows = _rows(out / "summary.csv")  # the same batch again: every artefact of the runs is reused
    assert again.returncode == 3 and [rows[n]["stages_computed"] for n in ("first", "heavy")] == ["0", "0"]
    assert rows["first"]["stages_cached"] == str(len(STAGES)) and run_data(out / "first") == reference


def test_a_worker_killed_mid_batch_and_the_batch_still_finishes(tmp_path, reference):
    """SIGKILL one of two workers while both run a clip: the scheduler runs its clip again on the
    other worker, in the same run folder (the dead writer's partial artefact is not trusted)."""
    shutil.copy(DEMO / "clip.mp4", tmp_path / "clip.mp4")
    jobs = [ClipJob(f"clip{k}", tmp_path / "clip.mp4", **INPUTS) for k in range(3)]
    out = tmp_path / "runs"
    with dask_cluster(2, tmp_path / "cluster") as running:
        victim, process = next(iter(running.workers.items()))
        killed = threading.Event()

        def kill_when_both_run() -> None:
            deadline = time.monotonic() + 120
            while time.monotonic() < deadline:
                if len({p.parts[-3] for p in out.glob("*/.cache/*")}) >= 2:  # two clips have started
                    process.send_signal(signal.SIGKILL)
                    process.wait()  # reaped, as a shell reaps a killed worker: its pid is gone
                    killed.set()
                    return
                time.sleep(0.05)

        watcher = threading.Thread(target=kill_when_both_run)
        watcher.start()
        done = run_batch(jobs, out, scheduler=running.address, retries=2)
        watcher.join()
    assert killed.is_set() and process.poll() == -signal.SIGKILL
    assert [r.status for r in done.results] == ["ok"] * 3, [r.error for r in done.results]
    assert victim not in {r.worker for r in done.results}  # every clip finished on the survivor
    for result in done.results:
        assert run_data(result.run) == reference, result.job.name
        assert not list(result.run.glob(".cache/*/.partial-*"))


def test_a_sweep_on_a_small_grid_with_its_table_and_plot(tmp_path):
    """A 2 x 3 grid of N_x x N_id on the default local cluster: a point the config refuses is a
    failed row (N_id / N_x above 16), the others run; the default point equals climbtime optimize."""
    from pipeline.cli._optimize import optimize_route

    grid = {"timing.n_x": [12, 24], "timing.n_id": [48, 96, 400]}
    done = run_sweep(DEADPOINT, grid, tmp_path / "sweep")
    rows = {(r["timing.n_x"], r["timing.n_id"]): r for r in done.rows}
    assert [r["status"] for r in done.rows] == ["ok", "ok", "failed", "ok", "ok", "failed"]
    assert "id_frames_per_x" in rows[(12, 400)]["error"] and rows[(12, 400)]["exit_code"] == 3
    for (n_x, n_id), row in rows.items():
        if row["status"] == "ok":
            assert (row["n_x"], row["n_id"]) == (n_x, n_id) and row["T_s"] > 0 and row["cost"] > 0
            timing = json.loads((Path(row["folder"]) / "timing" / "timing.json").read_text())
            assert timing["T_s"] == row["T_s"] and timing["cost"]["total"] == row["cost"]
    single = optimize_route(DEADPOINT, tmp_path / "single")  # the route's own N_x = 24, N_id = 96
    assert rows[(24, 96)]["T_s"] == single["T_s"] and rows[(24, 96)]["cost"] == single["cost"]["total"]
    with open(done.table, newline="") as handle:
        table = list(csv.DictReader(handle))
    assert len(table) == 6 and {"timing.n_x", "timing.n_id", "T_s", "cost", "wall_s"} <= set(table[0])
    assert [p.name for p in done.plots] == ["sweep.png", "sweep.svg"]
    assert done.plots[0].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and b"<svg" in done.plots[1].read_bytes()[:500]


def test_a_bad_grid_key_is_a_usage_error_naming_the_valid_keys(tmp_path):
    done = _climbtime("sweep", str(DEADPOINT), "--grid", "timing.nx=12,24", "--out", str(tmp_path / "s"))
    assert done.returncode == 2, done.stderr
    assert "unknown key 'timing.nx'" in done.stderr and "timing.n_x" in done.stderr and "climber.mass_kg" in done.stderr
    assert not (tmp_path / "s").exists()
