"""Jobs on Celery workers (``VIZMO_JOBS=celery``), Redis as broker and result backend.

A worker (``vizmo worker``) runs the task :data:`TASK` in a pool of threads; the task runs
the job in a process of its own (:func:`vizmo.jobs.process.run_isolated`, as the local
runner does), so a job that crashes takes down only that process, and the task reports it.
The pool is of threads, not processes, because each task only watches its job's process
(the work, and the isolation, are in that process), and because a prefork pool's processes
are daemonic, which ``multiprocessing`` forbids to have children.

The API process and the task talk through Redis:

- progress: the task publishes every report on the channel ``vizmo:job:<id>`` (a JSON
  line, then the roadmap snapshot's bytes when there is one), and ``started`` and
  ``finished`` notices; the API's :class:`CeleryRunner` listens on ``vizmo:job:*``;
- the outcome: the task's return value (an :class:`~vizmo.jobs.spec.Outcome` as JSON) in
  the result backend; the runner also polls the task states, so a missed notice only
  delays it;
- cancel: the key ``vizmo:job:<id>:cancel``, which the task watches every
  :data:`CANCEL_POLL` s (and checks before it starts: a cancel can come before any worker
  has seen the job), and ``revoke()``, which drops a job still in a worker's queue. (A
  thread pool cannot ``revoke(terminate=True)``; the flag stops a running job instead, by
  its cancel event, then SIGTERM and SIGKILL, like a local one.)
"""

from __future__ import annotations

import json
import logging
import socket
import threading
import time
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import asdict, dataclass, field
from typing import Any

import redis
from celery import Celery
from celery.result import AsyncResult

from vizmo.jobs.process import Limits, run_isolated
from vizmo.jobs.runners import JobCallbacks
from vizmo.jobs.spec import SPECS, Ending, JobProgress, Outcome, Spec
from vizmo.redact import redacted

TASK = "vizmo.jobs.plan"
CHANNELS = "vizmo:job:*"
CANCEL_TTL = 24 * 3600
"""Seconds a cancel flag is kept."""
CANCEL_POLL = 0.1
"""Seconds between the task's looks at its cancel flag."""
STATE_POLL = 0.5
"""Seconds between the runner's looks at the states of its tasks."""
logger = logging.getLogger("vizmo.jobs")


def channel(job_id: str) -> str:
    return f"vizmo:job:{job_id}"


def cancel_key(job_id: str) -> str:
    return f"vizmo:job:{job_id}:cancel"


def encode(kind: str, fields: dict[str, Any] | None = None, data: bytes = b"") -> bytes:
    """A message on a job's channel: a JSON line (``type`` and fields), then raw bytes."""
    return json.dumps({"type": kind, **(fields or {})}).encode() + b"\n" + data


def decode(message: bytes) -> tuple[dict[str, Any], bytes]:
    head, _, data = message.partition(b"\n")
    fields = json.loads(head)
    assert isinstance(fields, dict)
    return fields, data


def create_celery(redis_url: str) -> Celery:
    """The Celery app of the API and the workers, with the planner task registered."""
    app = Celery("vizmo", broker=redis_url, backend=redis_url, set_as_current=False)
    app.conf.update(
        task_serializer="json",
        result_serializer="json",
        accept_content=["json"],
        task_track_started=True,
        task_acks_late=False,
        worker_prefetch_multiplier=1,
        result_expires=CANCEL_TTL,
        broker_connection_retry_on_startup=True,
        worker_hijack_root_logger=False,
        worker_redirect_stdouts=False,
        broker_transport_options={"visibility_timeout": CANCEL_TTL},
    )

    @app.task(name=TASK, bind=True)  # type: ignore[untyped-decorator]
    def plan(task: Any, job_id: str, spec_json: str, limits: dict[str, Any]) -> str:
        return run_task(redis_url, job_id, spec_json, Limits(**limits), task.request.hostname)

    return app


def run_task(
    redis_url: str, job_id: str, spec_json: str, limits: Limits, hostname: str | None
) -> str:
    """The task's body: the job in a process of its own, its progress published; the
    outcome as JSON."""
    client = redis.Redis.from_url(redis_url)
    try:
        if client.exists(cancel_key(job_id)):
            outcome = Outcome(ending=Ending.CANCELLED, error="cancelled before it started")
            return outcome.model_dump_json()
        spec = SPECS.validate_json(spec_json)
        looked = [0.0, False]

        def cancelled() -> bool:
            now = time.monotonic()
            if now - float(looked[0]) >= CANCEL_POLL:
                looked[:] = [now, bool(client.exists(cancel_key(job_id)))]
            return bool(looked[1])

        def started(pid: int) -> None:
            where = {"pid": pid, "host": hostname or socket.gethostname()}
            client.publish(channel(job_id), encode("started", where))

        def progress(report: JobProgress) -> None:
            fields = report.counts()
            client.publish(channel(job_id), encode("progress", fields, report.roadmap or b""))

        outcome = run_isolated(
            spec, limits=limits, cancelled=cancelled, on_start=started, on_progress=progress
        )
        text = outcome.model_dump_json()
        client.publish(channel(job_id), encode("finished", {"ending": outcome.ending.value}))
        return text
    finally:
        client.close()


@dataclass
class _Watched:
    callbacks: JobCallbacks
    started: bool = False
    seen: float = field(default_factory=time.monotonic)
    """When the job was last heard of (a message, or a state that says it runs)."""
    finishing: bool = False


class CeleryRunner:
    """Jobs sent to Celery workers; their progress and outcomes heard through Redis. A job
    that started and then goes silent for ``lost_after`` seconds (its worker died) fails."""

    def __init__(self, redis_url: str, limits: Limits | None = None) -> None:
        self.redis_url = redis_url
        self.limits = limits or Limits()
        self.lost_after = self.limits.stall + 10.0
        self.app = create_celery(redis_url)
        self.redis = redis.Redis.from_url(redis_url)
        self._jobs: dict[str, _Watched] = {}
        self._lock = threading.Lock()
        self._stopping = threading.Event()
        self._finisher = ThreadPoolExecutor(max_workers=2, thread_name_prefix="vizmo-celery")
        self._pubsub = self.redis.pubsub(ignore_subscribe_messages=True)
        self._pubsub.psubscribe(CHANNELS)
        self._listener = threading.Thread(target=self._listen, name="vizmo-jobs", daemon=True)
        self._listener.start()

    def submit(self, job_id: str, spec: Spec, callbacks: JobCallbacks) -> None:
        with self._lock:
            self._jobs[job_id] = _Watched(callbacks)
        self.app.send_task(
            TASK, args=[job_id, spec.model_dump_json(), asdict(self.limits)], task_id=job_id
        )

    def cancel(self, job_id: str) -> None:
        self.redis.set(cancel_key(job_id), b"1", ex=CANCEL_TTL)
        self.app.control.revoke(job_id)

    def abandon(self, job_id: str) -> None:
        self.cancel(job_id)

    def close(self) -> None:
        """Stop listening; the workers go on with their jobs (a new server fails them)."""
        self._stopping.set()
        self._listener.join(5.0)
        self._finisher.shutdown(wait=True)
        self._pubsub.close()
        self.redis.close()

    def _listen(self) -> None:
        polled = 0.0
        while not self._stopping.is_set():
            try:
                message = self._pubsub.get_message(timeout=0.1)
                if message is not None:
                    self._take(message)
                if time.monotonic() - polled >= STATE_POLL:
                    polled = time.monotonic()
                    self._poll_states()
            except Exception:  # Redis away for a moment: keep listening
                logger.exception("listening for job messages")
                self._stopping.wait(1.0)
                self._reconnect()

    def _reconnect(self) -> None:
        try:
            self._pubsub.close()
            self._pubsub = self.redis.pubsub(ignore_subscribe_messages=True)
            self._pubsub.psubscribe(CHANNELS)
        except redis.RedisError:
            logger.warning("cannot reach Redis at %s", redacted(self.redis_url))

    def _watched(self, job_id: str) -> _Watched | None:
        with self._lock:
            return self._jobs.get(job_id)

    def _take(self, message: dict[str, Any]) -> None:
        name = message["channel"].decode()
        job_id = name.removeprefix("vizmo:job:")
        watched = self._watched(job_id)
        if watched is None or watched.finishing:
            return
        fields, data = decode(message["data"])
        watched.seen = time.monotonic()
        kind = fields.pop("type")
        if kind == "started":
            self._start(watched)
        elif kind == "progress":
            self._start(watched)
            watched.callbacks.progress(JobProgress(**fields, roadmap=data or None))
        elif kind == "finished":
            self._collect(job_id, watched, AsyncResult(job_id, app=self.app))

    def _start(self, watched: _Watched) -> None:
        if not watched.started:
            watched.started = True
            watched.callbacks.started()

    def _poll_states(self) -> None:
        with self._lock:
            jobs = [(i, w) for i, w in self._jobs.items() if not w.finishing]
        now = time.monotonic()
        for job_id, watched in jobs:
            result = AsyncResult(job_id, app=self.app)
            state = result.state
            if state in ("SUCCESS", "FAILURE", "REVOKED"):
                self._collect(job_id, watched, result)
            elif state == "STARTED":
                self._start(watched)
                if now - watched.seen > self.lost_after:
                    lost = f"lost contact with the worker: no word for {self.lost_after:g} s"
                    self._end(job_id, watched, Outcome(ending=Ending.FAILED, error=lost))
            else:
                watched.seen = now

    def _collect(self, job_id: str, watched: _Watched, result: AsyncResult) -> None:
        """Fetch the task's outcome (in another thread: the listener goes on)."""
        watched.finishing = True

        def fetch() -> Outcome:
            deadline = time.monotonic() + 10.0
            while result.state not in ("SUCCESS", "FAILURE", "REVOKED"):
                if time.monotonic() > deadline:
                    return Outcome(ending=Ending.FAILED, error="the worker sent no outcome")
                time.sleep(0.05)
            if result.state == "REVOKED":
                return Outcome(ending=Ending.CANCELLED, error="cancelled")
            if result.state == "FAILURE":
                return Outcome(ending=Ending.FAILED, error=f"the worker failed: {result.result}")
            outcome = Outcome.model_validate_json(result.result)
            result.forget()
            return outcome

        self._finisher.submit(self._finish, job_id, watched, fetch)

    def _end(self, job_id: str, watched: _Watched, outcome: Outcome) -> None:
        watched.finishing = True
        self._finisher.submit(self._finish, job_id, watched, lambda: outcome)

    def _finish(self, job_id: str, watched: _Watched, fetch: Callable[[], Outcome]) -> None:
        try:
            outcome = fetch()
        except Exception as error:
            outcome = Outcome(ending=Ending.FAILED, error=f"{type(error).__name__}: {error}")
        with self._lock:
            self._jobs.pop(job_id, None)
        watched.callbacks.finished(outcome)
