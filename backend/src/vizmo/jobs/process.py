"""One job in a process of its own, watched from the calling thread: the isolation that both
runners use (the local pool in the API process, and each Celery task in a worker).

:func:`run_isolated` starts the job's process with the ``spawn`` start method (no state of
the caller's threads or connections is inherited; OMPL and fcl hold the GIL, so a job in a
thread would stall the server) and reads its pipe (:mod:`vizmo.jobs.child`) until it ends:

- progress goes to ``on_progress`` as it comes, and at least every ``publish_every`` seconds
  (the counts last reported, the elapsed time now);
- a cancel (``cancelled()`` turns true; it is asked every :data:`POLL` s) sets the job's
  cancel flag, which the job obeys at its next heartbeat; after ``cancel_grace`` seconds it
  is terminated, then killed;
- a job that stops beating for ``stall`` seconds has hung (stopped, or stuck with the GIL
  held) and is killed, as is one still running ``grace`` seconds past its time limit;
- a job whose process dies (a segfault, the OOM killer, a kill) fails with the signal named.

Nothing a job does can take the caller down with it; every outcome is an :class:`Outcome`.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import queue
import signal
import tempfile
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from multiprocessing.process import BaseProcess

from vizmo.jobs import child
from vizmo.jobs.spec import Ending, JobOutput, JobProgress, Outcome, Spec

POLL = 0.05
"""Seconds between looks at the pipe, the clock and the cancel flag."""
LOG_LIMIT = 64 * 1024
"""Bytes of a job's output kept (its end)."""
_CONTEXT = multiprocessing.get_context("spawn")
OUT_OF_MEMORY = ("MemoryError", "Memory allocation still failed", "std::bad_alloc")
"""What a process that ran out of memory prints before it exits."""


@dataclass(frozen=True)
class Limits:
    """How long a job may take and what counts as hung."""

    grace: float = 30.0
    """Seconds a job may run past its request's time limit (loading, writing the results)
    before it is killed."""
    stall: float = 10.0
    """Seconds without a heartbeat after which a job counts as hung."""
    startup: float = 60.0
    """Seconds a new process may take to say hello."""
    cancel_grace: float = 0.3
    """Seconds a cancelled job has to leave before it is terminated."""
    memory: int = 0
    """Bytes of address space a job may add once its code has loaded; 0: no limit."""
    publish_every: float = 0.3
    """Seconds between progress callbacks at the latest."""


def signal_name(number: int) -> str:
    try:
        return signal.Signals(number).name
    except ValueError:
        return f"signal {number}"


def death_message(exitcode: int, log: str = "") -> str:
    """Why a job's process that sent no outcome ended, from its exit code (and its log: a
    library that cannot allocate may end the process itself, as OpenBLAS does)."""
    if exitcode > 0 and any(marker in log for marker in OUT_OF_MEMORY):
        return "out of memory"
    if exitcode < 0:
        number = -exitcode
        text = f"the planner process died with signal {number} ({signal_name(number)})"
        if number == signal.SIGKILL:
            text += ": it was killed (the system kills a process that runs out of memory)"
        return text
    if exitcode == 0:
        return "the planner process ended without a result"
    return f"the planner process exited with code {exitcode}"


class _Watch:
    """The calling thread's view of one running job process."""

    def __init__(self, spec: Spec, limits: Limits) -> None:
        self.limits = limits
        self.time_limit = spec.time_budget
        descriptor, self.log_path = tempfile.mkstemp(prefix="vizmo-job-", suffix=".log")
        os.close(descriptor)
        self.reader, writer = _CONTEXT.Pipe(duplex=False)
        self.cancel = child.CancelFlag(_CONTEXT)
        self.process: BaseProcess = _CONTEXT.Process(
            target=child.main,
            args=(
                spec.model_dump_json(),
                writer,
                self.cancel,
                child.Setting(log=self.log_path, memory=limits.memory, parent=os.getpid()),
            ),
            name="vizmo-job",
            daemon=True,
        )
        self.started = time.monotonic()
        self.process.start()
        writer.close()  # ours: without it a dead child's pipe would never read as closed
        # Messages are read in a thread of their own: a process stopped halfway through
        # writing one would block the read, and the watch must go on (to kill it).
        self.inbox: queue.Queue[tuple[object, ...]] = queue.Queue()
        self.receiving = threading.Thread(target=self._receive, name="vizmo-job-pipe", daemon=True)
        self.receiving.start()
        self.last_beat = self.started
        self.hello = False
        self.progress = JobProgress()
        self.fresh = False
        self.published = self.started

    def _receive(self) -> None:
        try:
            while True:
                message = self.reader.recv()
                assert isinstance(message, tuple)
                self.inbox.put(message)
        except (EOFError, OSError):
            self.inbox.put(("closed",))

    def next_message(self) -> tuple[object, ...] | None:
        """The next message if one comes within :data:`POLL` s."""
        try:
            return self.inbox.get(timeout=POLL)
        except queue.Empty:
            return None

    @property
    def pid(self) -> int:
        assert self.process.pid is not None
        return self.process.pid

    def elapsed(self) -> float:
        return time.monotonic() - self.started

    def log(self) -> str:
        try:
            with open(self.log_path, "rb") as log:
                log.seek(0, os.SEEK_END)
                log.seek(max(0, log.tell() - LOG_LIMIT))
                return log.read().decode(errors="replace")
        except OSError:
            return ""

    def remove_log(self) -> None:
        with contextlib.suppress(OSError):
            os.unlink(self.log_path)

    def stop(self, *, gently: bool) -> None:
        """End the process: gently lets it leave on its own for ``cancel_grace`` first,
        then SIGTERM; and SIGKILL in the end (a stopped process obeys only that)."""
        self.cancel.set()
        if gently:
            self.process.join(self.limits.cancel_grace)
            if self.process.is_alive():
                self.process.terminate()
                self.process.join(0.2)
        if self.process.is_alive():
            self.process.kill()
        self.process.join()

    def close(self) -> None:
        self.receiving.join(2.0)  # the process is gone: its pipe reads as closed
        self.reader.close()
        self.process.close()
        self.remove_log()


def run_isolated(
    spec: Spec,
    *,
    limits: Limits | None = None,
    cancelled: Callable[[], bool] = lambda: False,
    on_start: Callable[[int], None] | None = None,
    on_progress: Callable[[JobProgress], None] | None = None,
) -> Outcome:
    """Run :func:`vizmo.jobs.run.run_spec` on ``spec`` in a new process and watch it to the
    end (see the module's docstring). ``on_start`` gets the process id once it runs."""
    watch = _Watch(spec, limits or Limits())
    try:
        outcome = _supervise(watch, cancelled, on_start, on_progress)
        outcome.log = watch.log()
        outcome.progress = watch.progress.model_copy(
            update={"roadmap": None, "elapsed": watch.elapsed()}
        )
        return outcome
    finally:
        if watch.process.is_alive():  # an exception in a callback: leave nothing behind
            watch.stop(gently=False)
        watch.close()


def _supervise(
    watch: _Watch,
    cancelled: Callable[[], bool],
    on_start: Callable[[int], None] | None,
    on_progress: Callable[[JobProgress], None] | None,
) -> Outcome:
    limits = watch.limits
    deadline = watch.time_limit + limits.grace
    while True:
        message = watch.next_message()
        now = time.monotonic()
        if message is not None:
            watch.last_beat = now
            outcome = _take(watch, message, on_start)
            if outcome is not None:
                watch.process.join(5.0)
                if watch.process.is_alive():
                    watch.stop(gently=False)
                return outcome
        if cancelled():
            watch.stop(gently=True)
            return Outcome(ending=Ending.CANCELLED, error="cancelled")
        if not watch.hello and now - watch.started > limits.startup:
            watch.stop(gently=False)
            return _failed(f"the planner process did not start within {limits.startup:g} s")
        if watch.hello and now - watch.last_beat > limits.stall:
            watch.stop(gently=False)
            return _failed(f"no progress for {limits.stall:g} s: the planner process hung")
        if now - watch.started > deadline:
            watch.stop(gently=False)
            return _failed(
                f"the job ran past its time limit ({watch.time_limit:g} s and "
                f"{limits.grace:g} s to load and save) and was killed"
            )
        if on_progress is not None and watch.hello:
            due = now - watch.published >= limits.publish_every
            if watch.fresh or due:
                report = watch.progress.model_copy(update={"elapsed": watch.elapsed()})
                on_progress(report if watch.fresh else report.model_copy(update={"roadmap": None}))
                watch.fresh = False
                watch.published = now


def _failed(error: str) -> Outcome:
    return Outcome(ending=Ending.FAILED, error=error)


def _take(
    watch: _Watch, message: tuple[object, ...], on_start: Callable[[int], None] | None
) -> Outcome | None:
    """Note one message; the outcome when it is the last."""
    kind = message[0]
    if kind == "hello":
        watch.hello = True
        if on_start is not None:
            on_start(watch.pid)
    elif kind == "progress":
        report = message[1]
        assert isinstance(report, JobProgress)
        watch.progress, watch.fresh = report, True
    elif kind == "done":
        output = message[1]
        assert isinstance(output, JobOutput)
        return Outcome(ending=Ending.SUCCEEDED, output=output)
    elif kind == "error":
        return _failed(str(message[1]))
    elif kind == "closed":
        watch.process.join(2.0)
        if watch.process.is_alive():  # closed its pipe yet lives on: not ours to wait for
            watch.stop(gently=False)
        code = watch.process.exitcode
        assert code is not None
        if watch.cancel.is_set() or code == child.EXIT_CANCELLED:
            return Outcome(ending=Ending.CANCELLED, error="cancelled")
        return _failed(death_message(code, watch.log()))
    return None
