"""Tasks start in order of their priority (a batch's clips longest first), and outcomes keep the
order of the items; the local cluster's workers run with Dask's monitoring slowed down."""

from __future__ import annotations

import time

from distributed import Client, LocalCluster

from pipeline.batch import QUIET_MONITORING, machine_cores, open_client, run_tasks


def _started(item: str) -> tuple[str, int]:
    time.sleep(0.05)
    return item, time.perf_counter_ns()


def test_higher_priorities_start_first_and_outcomes_keep_the_items_order():
    items, sizes = ["short", "long", "middle", "tiny"], [10, 300, 200, 1]
    with (
        LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None) as cluster,
        Client(cluster) as client,
    ):
        outcomes = run_tasks(client, _started, items, retries=0, name="order", priorities=sizes)
        unordered = run_tasks(client, _started, items, retries=0, name="fifo")
    assert [o.value[0] for o in outcomes] == items  # the outcomes in the order of the items
    assert [o.value[0] for o in sorted(outcomes, key=lambda o: o.value[1])] == ["long", "middle", "short", "tiny"]
    assert [o.value[0] for o in sorted(unordered, key=lambda o: o.value[1])] == items


def _worker_settings() -> dict:
    import os

    import dask

    return {key: dask.config.get(key) for key in QUIET_MONITORING} | {"OMP_NUM_THREADS": os.environ["OMP_NUM_THREADS"]}


def test_the_local_clusters_workers_run_with_dasks_monitoring_slowed_down():
    with open_client(workers=2) as client:
        settings = client.run(_worker_settings)
    assert len(settings) == 2
    for found in settings.values():
        assert found == {**QUIET_MONITORING, "OMP_NUM_THREADS": str(max(1, machine_cores() // 2))}
