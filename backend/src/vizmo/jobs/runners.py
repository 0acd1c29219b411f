"""Where jobs run. A runner takes a job (its id, spec and the callbacks to tell what
happens) and runs it somewhere, each job in a process of its own
(:func:`vizmo.jobs.process.run_isolated`):

- :class:`LocalRunner` (the default): processes started by this one, at most ``workers`` at
  a time, the rest waiting in order;
- :class:`vizmo.jobs.celery_app.CeleryRunner` (``VIZMO_JOBS=celery``): Celery workers reached
  through Redis.

The callbacks are called from the runner's threads, in order: ``started`` once, then
``progress`` repeatedly, then ``finished`` exactly once (also for a job cancelled before it
started, which gets no ``started``).
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass
from typing import Protocol

from vizmo.jobs.process import Limits, run_isolated
from vizmo.jobs.spec import Ending, JobProgress, Outcome, Spec


class RunnerUnavailableError(RuntimeError):
    """The runner cannot be reached now (Celery's Redis is down): try again later."""


@dataclass(frozen=True)
class JobCallbacks:
    started: Callable[[], None]
    progress: Callable[[JobProgress], None]
    finished: Callable[[Outcome], None]


class Runner(Protocol):
    def submit(self, job_id: str, spec: Spec, callbacks: JobCallbacks) -> None:
        """Queue the job; returns at once (RunnerUnavailableError: it could not be queued)."""

    def cancel(self, job_id: str) -> None:
        """Stop the job (or keep it from starting); its ``finished`` says how it ended.
        RunnerUnavailableError when the stop cannot be passed on now."""

    def resume(self, job_id: str, callbacks: JobCallbacks, *, running: bool) -> bool:
        """Follow a job a previous server started (``running``: it had reported its start),
        as if submitted here; False when the job cannot still be running anywhere."""

    def close(self) -> None:
        """Cancel every job and wait for their ends."""


class _LocalJob:
    def __init__(self, spec: Spec, callbacks: JobCallbacks) -> None:
        self.spec, self.callbacks = spec, callbacks
        self.cancel = threading.Event()
        self.pid: int | None = None
        self.future: Future[None] | None = None


class LocalRunner:
    """Jobs in processes started by this process: ``workers`` run at once, in threads that
    each watch one job's process; the others wait in submission order."""

    def __init__(self, workers: int = 2, limits: Limits | None = None) -> None:
        if workers < 1:
            raise ValueError(f"a job runner needs at least 1 worker, not {workers}")
        self.workers = workers
        self.limits = limits or Limits()
        self._pool = ThreadPoolExecutor(max_workers=workers, thread_name_prefix="vizmo-job")
        self._jobs: dict[str, _LocalJob] = {}
        self._lock = threading.Lock()

    def submit(self, job_id: str, spec: Spec, callbacks: JobCallbacks) -> None:
        job = _LocalJob(spec, callbacks)
        with self._lock:
            if job_id in self._jobs:
                raise ValueError(f"job {job_id} was submitted already")
            self._jobs[job_id] = job
            job.future = self._pool.submit(self._run, job_id, job)

    def pid(self, job_id: str) -> int | None:
        """The process id of a running job (for tests and diagnostics)."""
        with self._lock:
            job = self._jobs.get(job_id)
        return None if job is None else job.pid

    def running(self) -> list[str]:
        with self._lock:
            return list(self._jobs)

    def _run(self, job_id: str, job: _LocalJob) -> None:
        try:
            if not job.cancel.is_set():
                job.callbacks.started()  # which may cancel it (a job that ended meanwhile)
            if job.cancel.is_set():
                outcome = Outcome(ending=Ending.CANCELLED, error="cancelled before it started")
            else:

                def started(pid: int) -> None:
                    job.pid = pid

                outcome = run_isolated(
                    job.spec,
                    limits=self.limits,
                    cancelled=job.cancel.is_set,
                    on_start=started,
                    on_progress=job.callbacks.progress,
                )
        except Exception as error:  # a callback failed: the job still ends, once
            outcome = Outcome(ending=Ending.FAILED, error=f"{type(error).__name__}: {error}")
        finally:
            with self._lock:
                self._jobs.pop(job_id, None)
        job.callbacks.finished(outcome)

    def cancel(self, job_id: str) -> None:
        with self._lock:
            job = self._jobs.get(job_id)
        if job is not None:
            job.cancel.set()

    def resume(self, job_id: str, callbacks: JobCallbacks, *, running: bool) -> bool:
        """A previous server's jobs died with it (their processes die with their parent)."""
        return False

    def close(self) -> None:
        with self._lock:
            jobs = list(self._jobs.values())
        for job in jobs:
            job.cancel.set()
        self._pool.shutdown(wait=True)
