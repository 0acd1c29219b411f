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
- where the job is: the runner sets ``vizmo:job:<id>:queued`` when it sends the job; the
  task, as it begins, swaps it for ``vizmo:job:<id>:alive``, which it renews every
  :data:`HEARTBEAT` s and which lapses :data:`ALIVE_TTL` s after its last renewal. A job
  that has neither for :data:`LOST_AFTER` s was lost: its worker died (SIGKILL, OOM), or
  Redis restarted without its data and the job had not started yet. It fails, saying which.

Faults: a task goes on through a Redis outage (its publishes and looks are dropped meanwhile,
its outcome is stored with retries once Redis is back), so a job survives a Redis restart
when it is running; the runner keeps listening and reconnects; a worker takes only the jobs
it can start at once (``worker_disable_prefetch``), so no job waits inside a worker that
could die with it; and a new API server :meth:`~CeleryRunner.resume` s the jobs the workers
still run.
"""

from __future__ import annotations

import contextlib
import json
import logging
import socket
import threading
import time
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import asdict, dataclass
from typing import Any

import kombu.exceptions
import redis
from celery import Celery
from celery.result import AsyncResult

from vizmo.jobs.process import Limits, run_isolated
from vizmo.jobs.runners import JobCallbacks, RunnerUnavailableError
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
HEARTBEAT = 1.0
"""Seconds between a task's renewals of its job's alive key."""
ALIVE_TTL = 5.0
"""Seconds an alive key outlives its last renewal."""
LOST_AFTER = 5.0
"""Seconds a job may be neither queued nor alive before it counts as lost (a task whose
Redis came back empty renews its key within a heartbeat or two)."""
RETRY_REDIS = 1.0
"""Seconds a task waits before it tries an unreachable Redis again."""
REDIS_TIMEOUT = 5.0
"""Seconds a Redis command (or connecting) may take before it counts as failed."""
FINAL_STATES = ("SUCCESS", "FAILURE", "REVOKED")
OUTCOME_WAIT = 5.0
"""Seconds the runner waits for an outcome once the task said it finished."""
BROKER_ERRORS = (redis.RedisError, kombu.exceptions.OperationalError)
"""What Redis being away raises, directly or through Celery (kombu)."""
WORKER_LOST = "the worker running the job stopped before the job ended (killed, or cut off)"
QUEUE_LOST = "the job queue lost the job before a worker took it (Redis restarted empty?)"
logger = logging.getLogger("vizmo.jobs")


def channel(job_id: str) -> str:
    return f"vizmo:job:{job_id}"


def cancel_key(job_id: str) -> str:
    return f"vizmo:job:{job_id}:cancel"


def queued_key(job_id: str) -> str:
    return f"vizmo:job:{job_id}:queued"


def alive_key(job_id: str) -> str:
    return f"vizmo:job:{job_id}:alive"


def redis_client(redis_url: str) -> redis.Redis:
    """A client that gives up on an unreachable Redis within :data:`REDIS_TIMEOUT`."""
    return redis.Redis.from_url(
        redis_url, socket_timeout=REDIS_TIMEOUT, socket_connect_timeout=REDIS_TIMEOUT
    )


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
        worker_disable_prefetch=True,
        result_expires=CANCEL_TTL,
        result_backend_always_retry=True,
        result_backend_max_retries=600,
        result_backend_max_sleep_between_retries_ms=1000,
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
    link = _TaskLink(redis_client(redis_url), job_id)
    try:
        link.beat()
        if link.cancelled():
            outcome = Outcome(ending=Ending.CANCELLED, error="cancelled before it started")
            return outcome.model_dump_json()
        spec = SPECS.validate_json(spec_json)

        def started(pid: int) -> None:
            link.publish("started", {"pid": pid, "host": hostname or socket.gethostname()})

        def progress(report: JobProgress) -> None:
            link.publish("progress", report.counts(), report.roadmap or b"")

        outcome = run_isolated(
            spec, limits=limits, cancelled=link.cancelled, on_start=started, on_progress=progress
        )
        link.beat()  # the key outlives the outcome's storing (retried while Redis is away)
        link.publish("finished", {"ending": outcome.ending.value})
        return outcome.model_dump_json()
    finally:
        link.client.close()


class _TaskLink:
    """A task's side of Redis: its alive key, its cancel flag and its messages. None of these
    may end the job when Redis is away: a failed command is dropped (and tried again after
    :data:`RETRY_REDIS` s), and the job goes on."""

    def __init__(self, client: redis.Redis, job_id: str) -> None:
        self.client, self.job_id = client, job_id
        self.beaten = self.looked = self.retry_at = 0.0
        self.cancel = False
        self.away = False

    def _call(self, command: Callable[[], object]) -> bool:
        """Run ``command``; whether it went through."""
        now = time.monotonic()
        if self.away and now < self.retry_at:
            return False
        try:
            command()
        except redis.RedisError as error:
            if not self.away:
                logger.warning(
                    "job %s: cannot reach Redis (%s); the job goes on", self.job_id, error
                )
            self.away, self.retry_at = True, now + RETRY_REDIS
            return False
        if self.away:
            logger.info("job %s: reached Redis again", self.job_id)
            self.away = False
        return True

    def beat(self) -> None:
        """Renew the job's alive key, and drop its queued mark: every time, as the first
        try may not have reached Redis (a mark left over would hide the job's loss)."""

        def swap() -> None:
            pipeline = self.client.pipeline(transaction=True)
            pipeline.delete(queued_key(self.job_id))
            pipeline.set(alive_key(self.job_id), b"1", px=int(ALIVE_TTL * 1000))
            pipeline.execute()

        self.beaten = time.monotonic()
        self._call(swap)

    def cancelled(self) -> bool:
        """Whether the job is cancelled (looked at every :data:`CANCEL_POLL` s; the alive
        key is renewed on the way, this being called every few hundredths of a second)."""
        now = time.monotonic()
        if now - self.beaten >= HEARTBEAT:
            self.beat()
        if now - self.looked >= CANCEL_POLL:
            self.looked = now

            def look() -> None:
                self.cancel = bool(self.client.exists(cancel_key(self.job_id)))

            self._call(look)
        return self.cancel

    def publish(self, kind: str, fields: dict[str, Any], data: bytes = b"") -> None:
        self._call(lambda: self.client.publish(channel(self.job_id), encode(kind, fields, data)))


@dataclass
class _Watched:
    callbacks: JobCallbacks
    started: bool = False
    missing: float | None = None
    """Since when the job has been neither queued nor alive (None: it is one or the other)."""
    finishing: bool = False


class CeleryRunner:
    """Jobs sent to Celery workers; their progress and outcomes heard through Redis. A job
    that is neither queued nor alive for :data:`LOST_AFTER` s fails (see the module's
    docstring); while Redis is away, the runner keeps trying it."""

    def __init__(self, redis_url: str, limits: Limits | None = None) -> None:
        self.redis_url = redis_url
        self.limits = limits or Limits()
        self.app = create_celery(redis_url)
        # The listener asks again itself: a read must fail at once, not wait for Redis.
        self.app.conf.result_backend_always_retry = False
        self.redis = redis_client(redis_url)
        self._jobs: dict[str, _Watched] = {}
        self._lock = threading.Lock()
        self._stopping = threading.Event()
        self._away = False
        self._finisher = ThreadPoolExecutor(max_workers=2, thread_name_prefix="vizmo-celery")
        self._pubsub = self.redis.pubsub(ignore_subscribe_messages=True)
        self._reconnect()
        self._listener = threading.Thread(target=self._listen, name="vizmo-jobs", daemon=True)
        self._listener.start()

    def submit(self, job_id: str, spec: Spec, callbacks: JobCallbacks) -> None:
        with self._lock:
            self._jobs[job_id] = _Watched(callbacks)
        try:
            self.redis.set(queued_key(job_id), b"1", ex=CANCEL_TTL)
            self.app.send_task(
                TASK, args=[job_id, spec.model_dump_json(), asdict(self.limits)], task_id=job_id
            )
        except BROKER_ERRORS as error:
            with self._lock:
                self._jobs.pop(job_id, None)
            raise RunnerUnavailableError(f"cannot reach the job queue ({error})") from None

    def cancel(self, job_id: str) -> None:
        try:
            self.redis.set(cancel_key(job_id), b"1", ex=CANCEL_TTL)
            self.app.control.revoke(job_id)
        except BROKER_ERRORS as error:
            raise RunnerUnavailableError(f"cannot reach the job queue ({error})") from None

    def resume(self, job_id: str, callbacks: JobCallbacks, *, running: bool) -> bool:
        """The workers go on without the server: follow the job again (its outcome waits in
        the result backend, should it have ended meanwhile)."""
        with self._lock:
            self._jobs[job_id] = _Watched(callbacks, started=running)
        return True

    def close(self) -> None:
        """Stop listening; the workers go on with their jobs (a new server resumes them)."""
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
                if self._away:
                    logger.warning("reached Redis at %s again", redacted(self.redis_url))
                    self._away = False
            except BROKER_ERRORS as error:  # Redis away: keep trying, say so once
                if not self._away:
                    logger.warning("lost Redis at %s: %s", redacted(self.redis_url), error)
                    self._away = True
                self._stopping.wait(1.0)
                self._reconnect()
            except Exception:
                logger.exception("following the jobs")
                self._stopping.wait(1.0)

    def _reconnect(self) -> None:
        try:
            self._pubsub.close()
            self._pubsub = self.redis.pubsub(ignore_subscribe_messages=True)
            self._pubsub.psubscribe(CHANNELS)
        except redis.RedisError:
            self._away = True  # the listener tries again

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
        kind = fields.pop("type")
        if kind == "started":
            self._start(watched)
        elif kind == "progress":
            self._start(watched)
            watched.callbacks.progress(JobProgress(**fields, roadmap=data or None))
        elif kind == "finished":
            self._collect(job_id, watched)

    def _start(self, watched: _Watched) -> None:
        if not watched.started:
            watched.started = True
            watched.callbacks.started()

    def _poll_states(self) -> None:
        with self._lock:
            jobs = [(i, w) for i, w in self._jobs.items() if not w.finishing]
        now = time.monotonic()
        for job_id, watched in jobs:
            state = AsyncResult(job_id, app=self.app).state
            if state in FINAL_STATES:
                self._collect(job_id, watched)
                continue
            if state == "STARTED":
                self._start(watched)
            if self.redis.exists(queued_key(job_id), alive_key(job_id)):
                watched.missing = None
            elif watched.missing is None:
                watched.missing = now
            elif now - watched.missing >= LOST_AFTER:
                self._lose(job_id, watched)

    def _lose(self, job_id: str, watched: _Watched) -> None:
        """Fail a lost job, and flag it cancelled, should a worker still hold it."""
        with contextlib.suppress(*BROKER_ERRORS):
            self.redis.set(cancel_key(job_id), b"1", ex=CANCEL_TTL)
        error = WORKER_LOST if watched.started else QUEUE_LOST
        watched.finishing = True
        outcome = Outcome(ending=Ending.FAILED, error=error)
        self._finisher.submit(self._finish, job_id, watched, outcome)

    def _collect(self, job_id: str, watched: _Watched) -> None:
        """Fetch the task's outcome in another thread (the listener goes on). One not stored
        within :data:`OUTCOME_WAIT` s (Redis away) is left to the next polls."""
        watched.finishing = True
        self._finisher.submit(self._fetch, job_id, watched)

    def _fetch(self, job_id: str, watched: _Watched) -> None:
        result = AsyncResult(job_id, app=self.app)
        deadline = time.monotonic() + OUTCOME_WAIT
        while True:
            with contextlib.suppress(*BROKER_ERRORS):
                if result.state in FINAL_STATES:  # kept by the result once final
                    break
            if time.monotonic() > deadline:
                watched.finishing = False
                return
            time.sleep(0.05)
        self._finish(job_id, watched, _outcome_of(result))
        with contextlib.suppress(*BROKER_ERRORS):  # recorded: a new server need not find it
            result.forget()

    def _finish(self, job_id: str, watched: _Watched, outcome: Outcome) -> None:
        with self._lock:
            self._jobs.pop(job_id, None)
        watched.callbacks.finished(outcome)


def _outcome_of(result: AsyncResult) -> Outcome:
    """The outcome of a task in a final state (its return value, for one that succeeded)."""
    if result.state == "REVOKED":
        return Outcome(ending=Ending.CANCELLED, error="cancelled")
    if result.state == "FAILURE":
        return Outcome(ending=Ending.FAILED, error=f"the worker failed: {result.result}")
    try:
        return Outcome.model_validate_json(result.result)
    except ValueError as error:
        return Outcome(ending=Ending.FAILED, error=f"the worker's outcome: {error}")
