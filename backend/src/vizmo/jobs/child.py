"""The inside of a job's process (started by :mod:`vizmo.jobs.process` with the ``spawn``
start method). It imports only the standard library up front, so it says hello and starts
its heartbeat before the planning code loads; then it runs :func:`vizmo.jobs.run.run_spec`
and sends what happens through its end of a pipe, each message a tuple:

- ``("hello", pid)`` first, ``("beat",)`` every :data:`BEAT` seconds while the interpreter
  runs (a process that stops beating has hung: stopped, or stuck holding the GIL), from a
  thread that also looks at the cancel flag;
- ``("progress", JobProgress)`` as the planner reports;
- ``("done", JobOutput)`` or ``("error", message)`` last.

It dies with its parent (``PR_SET_PDEATHSIG``), leaves on its own when the cancel flag is
set, prints into the log file it is given (fd 1 and 2, so C++ warnings and a fatal signal's
stack land there too), and with a memory budget fails with "out of memory" when the run
asks for more than that beyond what the process held once the planning code had loaded.
"""

from __future__ import annotations

import ctypes
import faulthandler
import os
import resource
import signal
import sys
import threading
import time
import traceback
from dataclasses import dataclass
from multiprocessing.connection import Connection
from multiprocessing.context import BaseContext

BEAT = 0.1
"""Seconds between heartbeats (and between looks at the cancel flag)."""
EXIT_CANCELLED = 3
_PR_SET_PDEATHSIG = 1
_ALLOCATION_FAILED = ("Resource temporarily unavailable", "Cannot allocate memory", "bad_alloc")
"""How C++ code (OMPL's threads, std::bad_alloc) says it could not allocate."""
_ONE_THREAD = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


class CancelFlag:
    """A cancel event that no process can block: one byte of shared memory, without the
    lock and condition of ``multiprocessing.Event`` (whose ``set()`` waits for every
    process waiting on it to wake, and so hangs on a stopped job, and whose lock a job
    killed while holding it keeps for ever)."""

    def __init__(self, context: BaseContext) -> None:
        self._value = context.RawValue(ctypes.c_bool, False)

    def set(self) -> None:
        self._value.value = True

    def is_set(self) -> bool:
        return bool(self._value.value)


class _Sender:
    """The pipe's sending end, shared by the main thread and the heartbeat."""

    def __init__(self, connection: Connection) -> None:
        self.connection = connection
        self.lock = threading.Lock()

    def send(self, message: tuple[object, ...]) -> None:
        with self.lock:
            self.connection.send(message)


def _die_with_parent(parent: int) -> None:
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    except (OSError, AttributeError):  # not Linux: the parent's kill() still ends us
        return
    if os.getppid() != parent:  # the parent died before the call (we were handed on)
        os._exit(1)


def _log_to(path: str) -> None:
    log = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o600)
    for fd in (1, 2):
        os.dup2(log, fd)
    os.close(log)
    faulthandler.enable(file=sys.stderr, all_threads=True)


def _heartbeat(sender: _Sender, cancel: CancelFlag) -> None:
    while True:
        time.sleep(BEAT)
        if cancel.is_set():
            os._exit(EXIT_CANCELLED)
        try:
            sender.send(("beat",))
        except OSError:  # the parent is gone
            os._exit(1)


def _limit_memory(budget: int) -> None:
    """At most ``budget`` more bytes of address space than the process holds now (once the
    BLAS library has made the buffer it makes on first use, which it cannot do without)."""
    import numpy as np

    np.ones((256, 256)) @ np.ones((256, 256))
    with open("/proc/self/statm") as statm:
        held = int(statm.read().split()[0]) * resource.getpagesize()
    resource.setrlimit(resource.RLIMIT_AS, (held + budget, resource.RLIM_INFINITY))


def _describe(error: Exception) -> tuple[str, bool]:
    try:
        from vizmo.jobs.run import failure_message
    except Exception:  # the planning code itself would not load
        return f"{type(error).__name__}: {error}", False
    return failure_message(error)


@dataclass(frozen=True)
class Setting:
    """How the job's process is to run."""

    log: str
    """The file its output goes to."""
    memory: int
    """Bytes it may allocate once its code has loaded; 0: no limit."""
    parent: int
    """The process that starts it (which it dies with)."""


def main(spec_json: str, connection: Connection, cancel: CancelFlag, setting: Setting) -> None:
    """The job process: run the spec and send the outcome."""
    _die_with_parent(setting.parent)
    _log_to(setting.log)
    memory = setting.memory
    for name in _ONE_THREAD:  # one job, one core: no pools of threads in the libraries
        os.environ.setdefault(name, "1")
    sender = _Sender(connection)
    sender.send(("hello", os.getpid()))
    threading.Thread(target=_heartbeat, args=(sender, cancel), daemon=True).start()
    try:
        from vizmo.jobs.run import run_spec
        from vizmo.jobs.spec import SPECS, JobProgress

        spec = SPECS.validate_json(spec_json)
        if memory:
            _limit_memory(memory)

        def report(progress: JobProgress) -> None:
            sender.send(("progress", progress))

        output = run_spec(spec, report)
    except MemoryError:
        sender.send(("error", "out of memory"))
    except Exception as error:
        message, expected = _describe(error)
        if not expected:
            traceback.print_exc()
        if memory and any(sign in message for sign in _ALLOCATION_FAILED):
            print(message, file=sys.stderr)
            message = "out of memory"
        sender.send(("error", message))
    else:
        sender.send(("done", output))
    sys.stdout.flush()
    sys.stderr.flush()
    connection.close()
    # Skip the interpreter's teardown: nothing is left to do, and it is where nanobind
    # reports OMPL objects still referenced (ompl-notes.md 1.8).
    os._exit(0)
