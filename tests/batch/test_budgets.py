"""Thread budgets: the workers of one host share its cores; ``--threads`` sets every run's."""

from __future__ import annotations

from pipeline.batch import thread_budgets


class _Client:
    """What thread_budgets asks a distributed Client: the workers, and each one's usable cores."""

    def __init__(self, workers: dict[str, tuple[str, int, int]]) -> None:
        self._workers = workers  # address -> (host, nthreads, cores)

    def scheduler_info(self, n_workers: int = -1) -> dict:
        return {"workers": {a: {"host": h, "nthreads": n} for a, (h, n, _) in self._workers.items()}}

    def run(self, function) -> dict[str, int]:
        return {a: cores for a, (_, _, cores) in self._workers.items()}


def test_workers_of_one_host_share_its_cores():
    client = _Client({"tcp://a:1": ("a", 2, 8), "tcp://a:2": ("a", 2, 8), "tcp://b:1": ("b", 1, 4),
                      "tcp://c:1": ("c", 3, 2)})  # fmt: skip
    assert thread_budgets(client) == {"tcp://a:1": 2, "tcp://a:2": 2, "tcp://b:1": 4, "tcp://c:1": 1}
    assert thread_budgets(client, threads=3) == dict.fromkeys(["tcp://a:1", "tcp://a:2", "tcp://b:1", "tcp://c:1"], 3)
