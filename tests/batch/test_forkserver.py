"""The local cluster's workers are forked from one fork server that imported the clips' code while
the cluster started (``pipeline.batch._forkserver``), and the server ends with the cluster."""

from __future__ import annotations

import os
import signal
import sys
import time

import psutil

from pipeline.batch import WORKER_PRELOAD, machine_cores, open_client
from pipeline.stages import STAGES


def _worker_state() -> dict:
    kernels = [f"pipeline.{spec.name}" for spec in STAGES]
    return {"parent": os.getppid(), "kernels_imported": all(name in sys.modules for name in kernels),
            "OMP_NUM_THREADS": os.environ.get("OMP_NUM_THREADS"), "pipeline": sys.modules["pipeline"].__file__,
            "path_variables": [os.environ.get(name) or None for name in ("PYTHONPATH", "PYTHONSAFEPATH")]}  # fmt: skip


def test_workers_are_forks_of_one_server_that_imported_every_stage_and_it_ends_with_the_cluster():
    with open_client(workers=2, preload=WORKER_PRELOAD) as client:
        states = list(client.run(_worker_state).values())
    assert len(states) == 2
    server = states[0]["parent"]
    assert server != os.getpid() and all(s["parent"] == server for s in states)  # one server, not this process
    assert all(s["kernels_imported"] for s in states)  # before any task ran
    assert all(s["OMP_NUM_THREADS"] == str(max(1, machine_cores() // 2)) for s in states)
    assert not psutil.pid_exists(server) or psutil.Process(server).status() == psutil.STATUS_ZOMBIE


def test_without_a_preload_the_workers_import_the_stages_in_their_first_task():
    with open_client(workers=1) as client:
        (state,) = client.run(_worker_state).values()
    assert not state["kernels_imported"]


def test_a_pipeline_folder_where_the_command_runs_is_not_what_the_workers_import(tmp_path, monkeypatch):
    """The fork server is ``python -c``: without care its sys.path would start with the working folder."""
    (tmp_path / "pipeline").mkdir()
    (tmp_path / "pipeline" / "__init__.py").write_text("raise ImportError('the wrong pipeline')\n")
    monkeypatch.chdir(tmp_path)
    with open_client(workers=1, preload=WORKER_PRELOAD) as client:
        (state,) = client.run(_worker_state).values()
    assert state["pipeline"] == sys.modules["pipeline"].__file__
    assert state["kernels_imported"]
    assert state["path_variables"] == [os.environ.get(name) or None for name in ("PYTHONPATH", "PYTHONSAFEPATH")]


def test_a_worker_that_dies_is_replaced_by_another_fork_of_the_server():
    with open_client(workers=1, preload=WORKER_PRELOAD) as client:
        ((address, first),) = client.run(lambda: (os.getpid(), _worker_state())).items()
        os.kill(first[0], signal.SIGKILL)
        deadline = time.monotonic() + 60
        while set(client.scheduler_info()["workers"]) in (set(), {address}):  # the nanny starts another
            assert time.monotonic() < deadline, "no worker replaced the killed one in 60 s"
            time.sleep(0.1)
        (replacement,) = client.run(lambda: (os.getpid(), _worker_state())).values()
    assert replacement[0] != first[0]
    assert replacement[1]["parent"] == first[1]["parent"]  # the same fork server
    assert replacement[1]["kernels_imported"]
