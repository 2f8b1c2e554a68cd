"""The side-by-side schedule of :func:`pipeline.runner.execute` (``workers`` > 1)."""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator, Sequence
from contextlib import ExitStack, contextmanager
from multiprocessing.connection import Connection, wait
from pathlib import Path

from pipeline.cache import Artefact, ArtefactStore
from pipeline.runner._child import QUIET_ENV, StageChild, start_child
from pipeline.runner._cores import FreeCores
from pipeline.runner._execute import StageOutcome, run_one, stage_manifest
from pipeline.runner._late import LateInputs, UpstreamFailed, late_inputs
from pipeline.runner._plan import SOURCE_PREFIX, StagePlan

__all__ = ["ParallelRun"]


@contextmanager
def _quiet(on: bool) -> Iterator[None]:
    """No progress bars from this process while the block runs (``on``): a child shows its own."""
    before = os.environ.get(QUIET_ENV)
    if on:
        os.environ[QUIET_ENV] = "1"
    try:
        yield
    finally:
        if on and before is None:
            os.environ.pop(QUIET_ENV, None)


class ParallelRun:
    """The side-by-side schedule: cached stages are linked at once, a stage alone runs here, two
    or more ready ones each in a child (``adaptive``: only while other processes leave the cores
    free, :class:`FreeCores`; else in turn, here). A stage with late inputs (:mod:`._late`: the
    wall reads the pose last, the report the timing) starts here as soon as its other inputs are
    published, while those late ones are computed in children, if that holds no other stage back;
    for that, the input it waits for goes to a child even when it is the only stage ready (and
    shows its progress, the stage here none). Whenever this process would wait, it imports the
    later stages' code. A failure starts nothing new; the stages already running finish and are
    published, then the first failure is raised. Anything that interrupts this process (Ctrl-C)
    kills the children before their partial folders are removed."""

    def __init__(self, store: ArtefactStore, sections, done: dict[str, Artefact], force: frozenset[str],
                 on_stage: Callable[[StageOutcome], None] | None, workers: int, *,
                 adaptive: bool = False) -> None:  # fmt: skip
        self.store, self.sections, self.done, self.force = store, sections, done, force
        self.on_stage, self.workers = on_stage, workers
        self.cores = FreeCores() if adaptive else None  # None: side by side whatever the load
        self.outcomes: dict[str, StageOutcome] = {}
        self.running: dict[object, tuple[StagePlan, StageChild, ExitStack, Path]] = {}
        self.imported: set[str] = set()
        self.solo: str | None = None  # a child started alone for an early start: it shows its progress
        self.pending: list[StagePlan] = []  # the stages not started yet (``run``'s list)
        self.held: list[StageOutcome] = []  # told once the child showing its progress is done

    def run(self, plans: Sequence[StagePlan]) -> list[StageOutcome]:
        pending, failure = list(plans), None
        self.pending = pending
        try:
            while pending or self.running:
                ready = self._start_ready(pending) if failure is None else []
                if ready and not self.running and not self._fork_now(ready, pending):  # here, in turn
                    pending.remove(ready[0])
                    self._record(*run_one(self.store, ready[0], self.sections, self.done, self._forced(ready[0])))
                    continue
                starting = ready[: self.workers - len(self.running)]
                # before the fork, the children share the import; a child alone imports its own (pose2d's
                # onnxruntime, which nothing else needs), while this process goes on beside it
                self._import_kernels([p for p in starting if p.spec.name != self.solo])
                for plan in starting:
                    pending.remove(plan)
                    self._start_child(plan, quiet=plan.spec.name != self.solo)
                if failure is None and (early := self._early_start(pending)) is not None:
                    pending.remove(early)
                    failure = self._run_early(early)
                    continue
                if 0 < len(self.running) < self.workers:  # a core is idle: the later stages' code, meanwhile
                    self._import_kernels(pending, until=list(self.running))
                if not self.running:
                    if pending and failure is None:  # a bug in the plans, never a user's mistake
                        raise RuntimeError(f"stages {[p.spec.name for p in pending]} need inputs that are not planned")
                    break  # failed: nothing more starts
                for conn in wait(list(self.running)):
                    error = self._finish(conn)
                    failure = failure or error
        except BaseException:
            for _, child, stack, _ in self.running.values():
                child.kill()
                stack.close()
            raise
        if failure is not None:
            raise failure
        return [self.outcomes[p.spec.name] for p in plans if p.spec.name in self.outcomes]

    def _start_ready(self, pending: list[StagePlan]) -> list[StagePlan]:
        """Link every ready stage whose artefact is cached (until none is); the ready ones left."""
        while True:
            ready = [p for p in pending if all(i in self.done for i in p.spec.inputs)]
            cached = [p for p in ready if p.spec.available and not self._forced(p)]
            hits = [(p, a) for p in cached if (a := self.store.get(p.spec.name, p.key)) is not None]
            if not hits:
                return ready
            for plan, artefact in hits:
                pending.remove(plan)
                self.store.link(artefact)
                self._record(StageOutcome(plan.spec.name, plan.key, "cached", 0.0), artefact)

    def _fork_now(self, ready: list[StagePlan], pending: list[StagePlan]) -> bool:
        """Whether the ready stages go to children although nothing else runs: two or more on free
        cores, or the only one if a stage with late inputs can then start here beside it (that
        child, alone, shows its progress: ``solo``)."""
        self.solo = None
        if len(ready) > 1:
            return self._cores_free()
        others = [p for p in pending if p is not ready[0]]
        if not any(self._can_start_early(p, others, {ready[0].spec.name}) for p in others) or not self._cores_free():
            return False
        self.solo = ready[0].spec.name
        return True

    def _early_start(self, pending: list[StagePlan]) -> StagePlan | None:
        """A pending stage that can start here now, before its late inputs (running) are done."""
        running = {plan.spec.name for plan, *_ in self.running.values()}
        return next((p for p in pending if self._can_start_early(p, pending, running)), None)

    def _can_start_early(self, plan: StagePlan, pending: list[StagePlan], running: set[str]) -> bool:
        """Whether ``plan`` waits only for late inputs that are ``running``, and every other
        pending stage for a stage not yet started (``plan`` or another): running ``plan`` here then
        holds none of them back."""
        waiting = {name for name in plan.spec.inputs if name not in self.done}
        if not waiting or not waiting <= set(late_inputs(plan.spec.run)) & running:
            return False
        started = set(self.done) | running
        return all(any(i not in started for i in q.spec.inputs) for q in pending if q is not plan)

    def _run_early(self, plan: StagePlan) -> BaseException | None:
        """Run ``plan`` here now, its late inputs read when they are published. None: success; else
        its failure, or that of a late input's stage, which the caller raises once the stages still
        running are done and published (a wall that fails must not cost the pose computed beside it)."""
        ready = {n.removeprefix(SOURCE_PREFIX): self.done[n] for n in plan.spec.inputs if n in self.done}
        late = tuple(n for n in plan.spec.inputs if n not in self.done)
        self._import_kernels([plan])
        try:
            with _quiet(self.solo in {p.spec.name for p, *_ in self.running.values()}):  # one progress bar
                self._record(*run_one(self.store, plan, self.sections, self.done, self._forced(plan),
                                      inputs=LateInputs(ready, late, self._await)))  # fmt: skip
        except UpstreamFailed as exc:  # the stage's partial folder is gone; the late input's failure decides
            return exc.error
        except Exception as exc:  # raised by the caller, once the children are published
            return exc
        return None

    def _await(self, stage: str) -> Artefact:
        """Wait for the running ``stage``, publish it and return its artefact (for :class:`LateInputs`);
        meanwhile, the later stages' code is imported (until the stage has answered)."""
        conn = next(c for c, (plan, *_) in self.running.items() if plan.spec.name == stage)
        self._import_kernels(self.pending, until=[conn])
        error = self._finish(conn)
        if error is not None:
            raise UpstreamFailed(stage, error)
        return self.done[stage]

    def _start_child(self, plan: StagePlan, *, quiet: bool = True) -> None:
        spec = plan.spec
        if not spec.available:
            run_one(self.store, plan, self.sections, self.done, False)  # raises, as in a sequential run
        inputs = {name.removeprefix(SOURCE_PREFIX): self.done[name] for name in spec.inputs}
        stack = ExitStack()
        try:
            tmp = stack.enter_context(self.store.writing(spec.name, plan.key))
            child = start_child(spec, self.sections, inputs, tmp, quiet=quiet)
        except BaseException:
            stack.close()
            raise
        self.running[child.conn] = (plan, child, stack, tmp)

    def _finish(self, conn) -> BaseException | None:
        """Seal and publish a child's artefact, or return its failure."""
        plan, child, stack, tmp = self.running.pop(conn)
        with stack:  # the partial folder goes, whatever happens
            wall, error = child.result()
            if plan.spec.name == self.solo:  # its progress bar is gone: the lines held back meanwhile
                self._say_held()
            if error is not None:
                return error
            artefact = self.store.commit(tmp, stage_manifest(plan, wall), replace=self._forced(plan))
        self.store.link(artefact)
        self._record(StageOutcome(plan.spec.name, plan.key, "computed", wall), artefact)
        return None

    def _import_kernels(self, plans: Sequence[StagePlan], *, until: Sequence[Connection] = ()) -> None:
        """Import these stages' code here, once: children forked later inherit it instead of each
        importing it again (about 0.3 s a stage), and so does a stage that runs here. ``until``:
        stop, between two stages, once one of these children has answered (the next stage may be
        waiting for it; the rest is imported when it is needed)."""
        for plan in plans:
            if any(conn.poll() for conn in until):
                return
            load = getattr(plan.spec.run, "import_kernel", None)
            if load is not None and plan.spec.name not in self.imported:
                load()
            self.imported.add(plan.spec.name)

    def _cores_free(self) -> bool:
        return self.cores is None or self.cores.enough(self.workers)

    def _forced(self, plan: StagePlan) -> bool:
        return plan.spec.name in self.force

    def _record(self, outcome: StageOutcome, artefact: Artefact) -> None:
        self.done[outcome.name] = artefact
        self.outcomes[outcome.name] = outcome
        if self.solo in {p.spec.name for p, *_ in self.running.values()}:  # the child's bar would erase it
            self.held.append(outcome)
        elif self.on_stage is not None:
            self.on_stage(outcome)

    def _say_held(self) -> None:
        for outcome in self.held:
            if self.on_stage is not None:
                self.on_stage(outcome)
        self.held.clear()
