"""The local cluster's workers are forked from one fork server that has imported their code.

By default Dask spawns each worker as a fresh interpreter, which imports ``distributed`` (0.25 CPU s)
and then, in its first task, the pipeline's stages (0.65-0.75 CPU s), once per worker: time the first
clips wait for, and on a machine whose every core runs a worker, time the other workers lose. A fork
server (``multiprocessing``'s ``forkserver`` method) imports them once, beside the scheduler's start
in this process, and every worker (and a worker that replaces a dead one) is a fork of it.
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from multiprocessing import forkserver

__all__ = ["FORKSERVER_CONFIG", "worker_environ", "worker_fork_server"]

#: The Dask setting that makes a nanny start its worker from the fork server.
FORKSERVER_CONFIG = {"distributed.worker.multiprocessing-method": "forkserver"}

# The server is ``python -c``: its sys.path would start with its working folder, where another
# ``pipeline`` package may lie, and Python 3.11's server ignores the sys.path it is given. So it gets
# this process's sys.path as PYTHONPATH and no working folder (PYTHONSAFEPATH); a worker gets the two
# back as they are here (Dask's nanny sets them in the forked worker: an empty value is no value).
_PATH_VARIABLES = ("PYTHONPATH", "PYTHONSAFEPATH")


def worker_environ() -> dict[str, str]:
    """The Dask nanny's ``environ`` for a forked worker: the path variables as in this process."""
    return {f"distributed.nanny.environ.{name}": os.environ.get(name, "") for name in _PATH_VARIABLES}


@contextmanager
def worker_fork_server(preload: Sequence[str], environ: Mapping[str, str]) -> Iterator[None]:
    """A fork server that has imported ``distributed`` and ``preload`` (module names) from this
    process's sys.path, started now with ``environ`` added to this process's environment (its
    workers inherit the environment the server had at its start: thread pool sizes must be set
    before numpy is imported), stopped on exit. If this process already runs a fork server, it is
    used as it is (its workers import what it lacks in their first task)."""
    # multiprocessing has no public way to tell whether its fork server runs or to stop it
    server = forkserver._forkserver
    if getattr(server, "_forkserver_pid", None) is not None:
        yield
        return
    # '__main__' as multiprocessing's own default: a worker then need not import the main script again
    forkserver.set_forkserver_preload(["__main__", "distributed", *preload])
    path = os.pathsep.join(entry or os.getcwd() for entry in sys.path)  # '': the working folder, here
    environ = {**environ, "PYTHONPATH": path, "PYTHONSAFEPATH": "1"}
    before = {name: os.environ.get(name) for name in environ}
    os.environ.update(environ)
    try:
        forkserver.ensure_running()  # returns at once: the server imports while this process goes on
    finally:
        for name, value in before.items():
            if value is None:
                os.environ.pop(name, None)
            else:
                os.environ[name] = value
    try:
        yield
    finally:
        _stop(server)


def _stop(server) -> None:
    """End the fork server (after its workers: it holds no data). Told to end, it would tear its
    Python down, unloading every module it imported, 1-2 s that this process would wait for: a
    SIGTERM ends it at once."""
    pid = getattr(server, "_forkserver_pid", None)
    if pid is not None:
        with contextlib.suppress(ProcessLookupError):
            os.kill(pid, signal.SIGTERM)
    stop = getattr(server, "_stop", None)
    if stop is not None:  # else it ends with this process
        stop()  # closes its pipe and socket, and reaps it
