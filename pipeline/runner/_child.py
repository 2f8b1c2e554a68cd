"""One stage kernel in a forked child process, writing into a partial folder the parent made.

The parent keeps the cache protocol: it makes the ``.partial-*`` folder (named with its own pid),
and only the parent seals and publishes it once the child has reported success. The child dies
with the parent (``PR_SET_PDEATHSIG``), so a SIGKILL of the command leaves no stage running and
only a partial folder the next run removes; it ignores SIGINT, so Ctrl-C is handled once, by the
parent, which kills its children before it removes their partial folders. The child's answer is
one JSON message (status, wall time, and a failure's kind, message and errno): nothing crosses
the pipe as a pickle.
"""

from __future__ import annotations

import ctypes
import gc
import json
import multiprocessing
import os
import signal
import sys
import time
import traceback
from collections.abc import Mapping
from dataclasses import dataclass, field
from multiprocessing.connection import Connection
from pathlib import Path

from pipeline import errors
from pipeline.cache import Artefact, StageSpec

__all__ = ["QUIET_ENV", "StageChild", "start_child"]

_PR_SET_PDEATHSIG = 1
#: No progress bars (``pipeline.progress``).
QUIET_ENV = "CLIMBTIME_QUIET"
_INHERITED: list[object] = []  # what a child must never free (see _fresh_thread_state)


@dataclass
class StageChild:
    """A stage running in a child process: its result arrives on ``conn``."""

    name: str
    process: multiprocessing.Process
    conn: Connection
    started: float = field(default_factory=time.perf_counter)

    def result(self) -> tuple[float, BaseException | None]:
        """Block for the child's answer: its wall time (s) and its exception (None: success)."""
        try:
            answer = json.loads(self.conn.recv_bytes())
        except (EOFError, OSError):  # it died without a word: killed, out of memory, a crash
            self.process.join()
            return time.perf_counter() - self.started, RuntimeError(
                f"stage {self.name!r} ended without a result (its process exited with {self.process.exitcode}; "
                "a negative code is the signal that killed it, SIGKILL often meaning out of memory)"
            )
        finally:
            self.conn.close()
        self.process.join()
        return answer["wall_s"], (_rebuilt(answer["error"]) if answer["status"] == "error" else None)

    def kill(self) -> None:
        """Stop the child now (SIGKILL) and wait for it, so nothing writes its folder any more."""
        if self.process.is_alive():
            self.process.kill()
        self.process.join()
        self.conn.close()


def start_child(spec: StageSpec, sections: Mapping[str, object], inputs: Mapping[str, Artefact],
                out: Path, *, quiet: bool = True) -> StageChild:  # fmt: skip
    """Fork a child that runs ``spec``'s kernel into ``out`` (fork: the kernel is a closure, and
    the child inherits the parent's imports and thread limits: the same numbers, no start-up).
    ``quiet``: no progress bar (two from two processes would garble the terminal)."""
    context = multiprocessing.get_context("fork")
    receive, send = context.Pipe(duplex=False)
    process = context.Process(target=_child_main, args=(spec, sections, inputs, out, send, os.getpid(), quiet),
                              name=f"climbtime-{spec.name}", daemon=True)  # fmt: skip
    gc.freeze()  # the child's collector then leaves the parent's objects (and their pages) alone
    try:
        process.start()
    finally:
        gc.unfreeze()
    send.close()
    return StageChild(spec.name, process, receive)


def _child_main(spec: StageSpec, sections, inputs, out: Path, conn: Connection, parent: int, quiet: bool) -> None:
    _die_with(parent)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if quiet:
        os.environ[QUIET_ENV] = "1"
    _fresh_thread_state()
    start = time.perf_counter()
    try:
        spec.call(sections, inputs, out)
    except BaseException as exc:  # every failure goes back to the parent, which raises it
        if os.environ.get("CLIMBTIME_DEBUG"):
            traceback.print_exc()
        _answer(conn, "error", start, _described(exc))
    else:
        _answer(conn, "ok", start, None)
    finally:
        conn.close()


def _fresh_thread_state() -> None:
    """Drop what this thread inherited that needs the parent's other threads. PyAV keeps one frame
    reformatter per thread; once the parent has converted a frame, its FFmpeg scaler runs slice
    threads, which a fork does not copy: the child's first frame conversion (``pose2d`` decodes in
    a child) would wait for them forever, and so would freeing it. So the child makes a new one and
    keeps the inherited one, never freed, until it exits."""
    frame = sys.modules.get("av.video.frame")
    local = getattr(frame, "_thread_local", None)
    if getattr(local, "reformatter", None) is not None:
        _INHERITED.append(local.reformatter)
        local.reformatter = None


def _die_with(parent: int) -> None:
    """SIGKILL this process when its parent dies (Linux); elsewhere the parent's cleanup must do."""
    try:
        ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGKILL)
    except (OSError, AttributeError):
        return
    if os.getppid() != parent:  # the parent died before the call above took effect
        os._exit(1)


def _answer(conn: Connection, status: str, start: float, error: dict | None) -> None:
    message = {"status": status, "wall_s": time.perf_counter() - start, "error": error}
    conn.send_bytes(json.dumps(message).encode())


def _described(exc: BaseException) -> dict:
    """What the parent needs to raise ``exc`` again: its class name, message and errno."""
    return {"kind": type(exc).__name__, "message": str(exc), "errno": getattr(exc, "errno", None),
            "filename": getattr(exc, "filename", None),
            "detail": "".join(traceback.format_exception_only(type(exc), exc)).strip()}  # fmt: skip


def _rebuilt(error: dict) -> BaseException:
    """The child's failure as the parent raises it: a ClimbTime error of the same class (so the same
    message and exit code), an OSError with its errno (the CLI's file-system advice), a
    MemoryError, or a RuntimeError naming any other exception."""
    cls = getattr(errors, error["kind"], None)
    if isinstance(cls, type) and issubclass(cls, errors.ClimbTimeError):
        return cls(error["message"])
    if error.get("errno") is not None:
        where = [error["filename"]] if error.get("filename") else []
        return OSError(error["errno"], os.strerror(error["errno"]), *where)
    if error["kind"] == "MemoryError":
        return MemoryError(error["message"])
    return RuntimeError(error["detail"])
