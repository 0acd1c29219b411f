"""The API's side of the jobs: :class:`JobManager` checks a job request (a planner run or a
benchmark) against the workspace and the catalog, gathers the files it reads (at their
revisions) into a :class:`~vizmo.jobs.spec.JobSpec` or :class:`~vizmo.jobs.spec.BenchmarkSpec`,
records the job, hands it to the runner, and turns what the runner reports into job records,
WebSocket events (``job_progress`` at least every 0.5 s, ``job_finished`` once) and, for a
job that succeeded, new file revisions authored by the job's owner. The newest roadmap
snapshot of each job is kept on disk (the data folder's ``jobs/``), where every API process
of the same data folder finds it."""

from __future__ import annotations

import logging
import os
import posixpath
import secrets
import shlex
import threading
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from pydantic import ValidationError
from sqlalchemy.orm import Session

from vizmo.api import workspace_files as loaded
from vizmo.api.messages import ChangedFile, FilesChanged
from vizmo.api.problems import ApiError, not_found
from vizmo.formats.registry import extension
from vizmo.jobs.process import Limits
from vizmo.jobs.records import (
    MAX_BENCHMARK_RUNS,
    BenchmarkCreate,
    BenchmarkOutcome,
    JobCreate,
    JobFileRef,
    JobFiles,
    JobFinished,
    JobKind,
    JobProgressed,
    JobProgressValues,
    JobResult,
)
from vizmo.jobs.runners import JobCallbacks, LocalRunner, Runner, RunnerUnavailableError
from vizmo.jobs.spec import BenchmarkSpec, Ending, JobProgress, JobSpec, JobStats, Outcome, Spec
from vizmo.planning.benchmark import BenchmarkRequest
from vizmo.planning.catalog import CatalogError, planner_spec, validate_params
from vizmo.planning.request import PlanRequest
from vizmo.planning.results import command_line
from vizmo.planning.samplers import sampler_spec, validate_sampler_params
from vizmo.store import events, files
from vizmo.store import jobs as stored
from vizmo.store.files import RevisionInfo
from vizmo.store.names import workspace_path
from vizmo.store.tables import JobState, User

if TYPE_CHECKING:
    from vizmo.api.services import Services
    from vizmo.api.settings import Settings

logger = logging.getLogger("vizmo.jobs")
CANCEL_WAIT = 1.5
"""Seconds a cancel request waits for the job to stop before it answers 202."""
RESTARTED = "the server restarted, and the job's process ended with the old one"
STOPPED = "the server stopped"
RETRY_LATER = {"Retry-After": "5"}
"""The header of a 503 for a job queue that cannot be reached."""
MIB = 1024 * 1024
_ENDINGS = {
    Ending.SUCCEEDED: JobState.SUCCEEDED,
    Ending.FAILED: JobState.FAILED,
    Ending.CANCELLED: JobState.CANCELLED,
}


def make_runner(settings: Settings) -> Runner:
    """The runner the settings ask for (``local`` or ``celery``)."""
    limits = Limits(
        grace=settings.job_grace, stall=settings.job_stall, memory=settings.job_memory_mib * MIB
    )
    if settings.jobs == "celery":
        if not settings.redis_url:
            raise ValueError("VIZMO_JOBS=celery needs VIZMO_REDIS_URL")
        from vizmo.jobs.celery_app import CeleryRunner

        return CeleryRunner(settings.redis_url, limits)
    if settings.jobs != "local":
        raise ValueError(f"VIZMO_JOBS must be local or celery, not {settings.jobs!r}")
    return LocalRunner(settings.job_workers, limits)


def invalid(message: str, **detail: Any) -> ApiError:
    return ApiError(422, "invalid", message, detail=detail or None)


def checked_request(request: PlanRequest) -> PlanRequest:
    """The request with the planner's and sampler's names as the catalog spells them, the
    parameters coerced and checked, and a seed (one is drawn when none is given, so that
    the job's command line repeats it)."""
    try:
        planner = planner_spec(request.planner)
        params = validate_params(planner, request.params)
        sampler = sampler_spec(request.sampler)
        sampler_params = validate_sampler_params(sampler, request.sampler_params)
    except CatalogError as error:
        raise invalid(str(error)) from None
    seed = request.seed if request.seed is not None else secrets.randbelow(2**31 - 1) + 1
    return request.model_copy(
        update={
            "planner": planner.name,
            "params": params,
            "sampler": None if request.sampler is None else sampler.name,
            "sampler_params": sampler_params,
            "seed": seed,
        }
    )


def default_output(env: str, request: PlanRequest, suffix: str) -> str:
    """``<env stem>-<planner>-<seed><suffix>`` beside the environment."""
    folder, name = posixpath.split(env)
    stem = posixpath.splitext(name)[0]
    return posixpath.join(folder, f"{stem}-{request.planner}-{request.seed}{suffix}")


@dataclass(frozen=True)
class Prepared:
    """A checked job request: what to record and what to run."""

    kind: JobKind
    request: PlanRequest | BenchmarkRequest
    files: JobFiles
    spec: Spec
    command: str


@dataclass(frozen=True)
class _Inputs:
    """The workspace files a job reads, at their current revisions."""

    env: RevisionInfo
    query: RevisionInfo | None
    start_map: RevisionInfo | None
    meshes: list[RevisionInfo]

    def read(self) -> list[RevisionInfo]:
        given = (self.query, self.start_map)
        return [self.env, *self.meshes, *(r for r in given if r is not None)]

    def job_files(self, **outputs: str) -> JobFiles:
        return JobFiles(
            env=_ref(self.env),
            query=None if self.query is None else _ref(self.query),
            map=None if self.start_map is None else _ref(self.start_map),
            meshes=[_ref(m) for m in self.meshes],
            **outputs,
        )


class JobManager:
    """Jobs of one API process (see the module's docstring). :meth:`start` (on server start)
    creates the runner and takes up the jobs a previous server left unfinished."""

    def __init__(self, services: Services, runner: Runner | None = None) -> None:
        self.services = services
        self._runner = runner
        self.snapshots = services.settings.data / "jobs"
        self._done: dict[str, threading.Event] = {}
        self._lock = threading.Lock()
        self._closing = False

    @property
    def runner(self) -> Runner:
        if self._runner is None:
            raise RuntimeError("the job manager has not been started")
        return self._runner

    # --- lifecycle ---------------------------------------------------------------------

    def start(self) -> list[str]:
        """Make the runner; hand it the jobs a previous server left queued or running, to
        follow to their ends (Celery's workers go on with them); fail those it cannot follow
        (a local runner's died with the server that ran them); the ids of the failed."""
        if self._runner is None:
            self._runner = make_runner(self.services.settings)
        self.snapshots.mkdir(parents=True, exist_ok=True)
        with self.services.db.read() as session:
            left = stored.unfinished(session)
        lost = []
        for job in left:
            with self._lock:
                self._done[job.id] = threading.Event()
            callbacks = self._callbacks(job.id, job.workspace_id)
            if not self.runner.resume(job.id, callbacks, running=job.state is JobState.RUNNING):
                with self._lock:
                    del self._done[job.id]
                lost.append(job)
        with self.services.db.write() as session:
            for job in lost:
                if not stored.finish(session, job.id, JobState.FAILED, error=RESTARTED):
                    continue
                owner = stored.owner_of(session, job)
                payload = JobFinished(
                    job_id=job.id, state=JobState.FAILED, result=None, error=RESTARTED, files=[]
                )
                events.append(session, job.workspace_id, "job_finished", owner, _dump(payload))
        for job in lost:
            self.services.hub.notify(job.workspace_id)
        return [job.id for job in lost]

    def close(self) -> None:
        """Cancel the jobs of this process and wait for their ends."""
        self._closing = True
        if self._runner is not None:
            self._runner.close()

    # --- starting ----------------------------------------------------------------------

    def _inputs(
        self,
        workspace_id: str,
        env_name: str,
        query_name: str | None,
        map_name: str | None,
        query_index: int | None,
    ) -> _Inputs:
        """The workspace files a job reads, checked: 404 for a file that is not there, 422
        for files that do not read or a query index the query file lacks."""
        with self.services.db.read() as session:
            heads = {info.path: info for info in files.list_files(session, workspace_id)}

        def need(name: str, what: str) -> RevisionInfo:
            path = workspace_path(name)
            if path not in heads:
                raise not_found(f"no file {path!r} in this workspace (the {what})")
            return heads[path]

        env = need(env_name, "environment")
        query = None if query_name is None else need(query_name, "query")
        start_map = None if map_name is None else need(map_name, "roadmap to continue from")
        if query is None and extension(env.path) != ".cfg":
            raise invalid(f"{env.path} holds no query: name a query file")
        found = loaded.checkout(self.services, workspace_id)
        environment = loaded.environment(self.services, found, env.path)
        if query is not None:
            queries = loaded.queries(self.services, found, environment, query.path)
            if query_index is not None and query_index >= len(queries.queries):
                raise invalid(
                    f"no query {query_index} in {query.path}: it has {len(queries.queries)}"
                )
        # The other files read for it: its meshes, the robot and environment files it names.
        meshes = [heads[p] for p in environment.sources if p != environment.path and p in heads]
        return _Inputs(env, query, start_map, meshes)

    def _spec_files(self, inputs: _Inputs, outputs: list[str]) -> dict[str, bytes]:
        """The content of every file the job reads; 422 when an output would replace one of
        them (but the roadmap it continues: a job may save its continuation over it), or two
        outputs are one file."""
        read = inputs.read()
        names = {r.path for r in read} - {r.path for r in [inputs.start_map] if r is not None}
        for out in outputs:
            if out in names:
                raise invalid(f"the output {out} would replace a file the job reads")
        if len(set(outputs)) < len(outputs):
            raise invalid(f"the outputs cannot share a file: {', '.join(outputs)}")
        return {r.path: self._content(r) for r in read}

    def prepare(self, workspace_id: str, body: JobCreate) -> Prepared:
        """Check a planner job request against the catalog and the workspace (see
        :meth:`_inputs`)."""
        request = checked_request(body.request)
        inputs = self._inputs(workspace_id, body.env, body.query, body.map, request.query)
        env, query, start_map = inputs.env, inputs.query, inputs.start_map
        out_map = workspace_path(body.out_map or default_output(env.path, request, ".map"))
        out_path = workspace_path(body.out_path or default_output(env.path, request, ".path"))
        job_files = inputs.job_files(out_map=out_map, out_path=out_path)
        spec = JobSpec(
            files=self._spec_files(inputs, [out_map, out_path]),
            env=env.path,
            query=None if query is None else query.path,
            map=None if start_map is None else start_map.path,
            request=request,
            out_map=out_map,
            out_path=out_path,
        )
        command = command_line(
            request,
            env=env.path,
            query=spec.query,
            map_in=spec.map,
            out_map=out_map,
            out_path=out_path,
        )
        return Prepared(JobKind.PLAN, request, job_files, spec, shlex.join(command))

    def prepare_benchmark(self, workspace_id: str, body: BenchmarkCreate, job_id: str) -> Prepared:
        """Check a benchmark request: every configuration against the catalog, at most
        :data:`MAX_BENCHMARK_RUNS` runs, the seeds in OMPL's range, and the files as for a
        planner job."""
        runs = [checked_request(run) for run in body.runs]
        count = len(runs) * len(body.seeds)
        if count > MAX_BENCHMARK_RUNS:
            raise invalid(f"{count} runs: a benchmark may hold {MAX_BENCHMARK_RUNS} at most")
        try:
            benchmark = BenchmarkRequest(runs=runs, seeds=body.seeds, query=body.query_index)
        except ValidationError as error:
            raise invalid(error.errors()[0]["msg"]) from None
        inputs = self._inputs(workspace_id, body.env, body.query, None, body.query_index)
        env, query = inputs.env, inputs.query
        stem = posixpath.splitext(env.path)[0]
        out_csv = workspace_path(body.out_csv or f"{stem}-benchmark-{job_id}.csv")
        out_log = workspace_path(body.out_log or f"{stem}-benchmark-{job_id}.log")
        spec = BenchmarkSpec(
            files=self._spec_files(inputs, [out_csv, out_log]),
            env=env.path,
            query=None if query is None else query.path,
            benchmark=benchmark,
            out_csv=out_csv,
            out_log=out_log,
        )
        lines = [
            shlex.join(
                command_line(
                    run,
                    env=env.path,
                    query=spec.query,
                    map_in=None,
                    out_map=default_output(env.path, run, ".map"),
                    out_path=default_output(env.path, run, ".path"),
                )
            )
            for _, run in benchmark.jobs()
        ]
        job_files = inputs.job_files(out_csv=out_csv, out_log=out_log)
        return Prepared(JobKind.BENCHMARK, benchmark, job_files, spec, "\n".join(lines))

    def _content(self, info: RevisionInfo) -> bytes:
        assert info.blob is not None
        return self.services.blobs.get(info.blob)

    def submit(self, workspace_id: str, owner: User, body: JobCreate) -> stored.JobRow:
        """Record a planner job and hand it to the runner."""
        return self._submit(workspace_id, owner, stored.new_id(), self.prepare(workspace_id, body))

    def submit_benchmark(
        self, workspace_id: str, owner: User, body: BenchmarkCreate
    ) -> stored.JobRow:
        """Record a benchmark job and hand it to the runner."""
        job_id = stored.new_id()
        prepared = self.prepare_benchmark(workspace_id, body, job_id)
        return self._submit(workspace_id, owner, job_id, prepared)

    def _submit(
        self, workspace_id: str, owner: User, job_id: str, prepared: Prepared
    ) -> stored.JobRow:
        with self.services.db.write() as session:
            row = stored.create(
                session,
                job_id=job_id,
                workspace_id=workspace_id,
                owner=owner,
                request=prepared.request.model_dump(mode="json"),
                files=prepared.files.model_dump(mode="json"),
                command=prepared.command,
                kind=prepared.kind.value,
            )
        with self._lock:
            self._done[job_id] = threading.Event()
        try:
            self.runner.submit(job_id, prepared.spec, self._callbacks(job_id, workspace_id))
        except RunnerUnavailableError as error:
            message = f"the job could not be queued: {error}"
            self._finished(job_id, _failure(message))
            raise ApiError(
                503, "unavailable", message, detail={"job_id": job_id}, headers=RETRY_LATER
            ) from None
        except Exception as error:
            self._finished(job_id, _failure(f"the job could not be queued: {error}"))
            raise
        return row

    def _callbacks(self, job_id: str, workspace_id: str) -> JobCallbacks:
        return JobCallbacks(
            started=lambda: self._started(job_id, workspace_id),
            progress=lambda report: self._progress(job_id, workspace_id, report),
            finished=lambda outcome: self._finished(job_id, outcome),
        )

    # --- what the runner reports -----------------------------------------------------------

    def _publish(self, session: Session, workspace_id: str, kind: str, payload: Any) -> None:
        events.append(session, workspace_id, kind, None, _dump(payload))

    def _started(self, job_id: str, workspace_id: str) -> None:
        with self.services.db.write() as session:
            moved = stored.mark_running(session, job_id)
            if moved:
                progress = JobProgressValues(
                    elapsed=0.0, nodes=0, edges=0, components=0, collision_checks=0
                )
                payload = JobProgressed(job_id=job_id, state=JobState.RUNNING, progress=progress)
                self._publish(session, workspace_id, "job_progress", payload)
                ended = False
            else:  # running already (a job resumed after a restart), or ended, or gone
                job = stored.get(session, job_id)
                ended = job is None or job.state.finished
        if moved:
            self.services.hub.notify(workspace_id)
        elif ended:  # cancelled meanwhile, or its workspace is gone
            self.runner.cancel(job_id)

    def _progress(self, job_id: str, workspace_id: str, report: JobProgress) -> None:
        """Record and announce a report. A report that cannot be recorded (the database
        busy for a moment) is dropped, not the job: the next one comes within a second."""
        try:
            if report.roadmap is not None:
                self._keep_snapshot(job_id, report.roadmap)
            values = JobProgressValues(**report.counts())
            with self.services.db.write() as session:
                running = stored.set_progress(session, job_id, values.model_dump())
                if running:
                    payload = JobProgressed(job_id=job_id, state=JobState.RUNNING, progress=values)
                    self._publish(session, workspace_id, "job_progress", payload)
        except Exception:
            logger.exception("recording the progress of job %s", job_id)
            return
        if running:
            self.services.hub.notify(workspace_id)
        else:  # ended meanwhile (cancelled), or its workspace was deleted: stop it
            self.runner.cancel(job_id)

    def _finished(self, job_id: str, outcome: Outcome) -> None:
        try:
            if outcome.output is not None and outcome.output.roadmap is not None:
                self._keep_snapshot(job_id, outcome.output.roadmap)
            try:
                workspace_id = self._record_end(job_id, outcome)
            except _EndedMeanwhileError:  # rolled back: nothing saved twice
                workspace_id = None
            except Exception as error:  # saving failed (the workspace went?): say so
                workspace_id = self._record_end(
                    job_id, _failure(f"the results could not be saved: {error}", outcome.log)
                )
            if workspace_id is not None:
                self.services.hub.notify(workspace_id)
        finally:
            with self._lock:
                done = self._done.pop(job_id, None)
            if done is not None:
                done.set()

    def _record_end(self, job_id: str, outcome: Outcome) -> str | None:
        """Save the outputs, end the record, write the events (one transaction); the
        workspace, or None when the job had ended already or is gone."""
        with self.services.db.write() as session:
            job = stored.get(session, job_id)
            if job is None or job.state.finished:
                return None
            owner = stored.owner_of(session, job)
            state = _ENDINGS[outcome.ending]
            error = outcome.error
            if state is JobState.CANCELLED and self._closing:
                error = STOPPED
            saved: list[RevisionInfo] = []
            result = None
            if outcome.output is not None and state is JobState.SUCCEEDED:
                message = _save_message(job)
                for path, data in sorted(outcome.output.files.items()):
                    info = files.save(
                        session,
                        self.services.blobs,
                        job.workspace_id,
                        path,
                        data,
                        base=None,
                        author=owner,
                        message=message,
                    )
                    saved.append(info)
                refs = [JobFileRef(path=i.path, revision=i.number) for i in saved]
                stats = outcome.output.stats
                figures = stats.model_dump()
                result = (
                    JobResult(**figures, files=refs)
                    if isinstance(stats, JobStats)
                    else BenchmarkOutcome(**figures, files=refs)
                )
                error = None
            progress = None
            if outcome.progress is not None:
                progress = JobProgressValues(**outcome.progress.counts()).model_dump()
            ended = stored.finish(
                session,
                job_id,
                state,
                result=None if result is None else result.model_dump(mode="json"),
                error=error,
                log=outcome.log,
                progress=progress,
            )
            if not ended:  # another server following the job recorded it first: keep its
                raise _EndedMeanwhileError
            if saved:
                changed = FilesChanged(
                    files=[ChangedFile(path=i.path, revision=i.number) for i in saved],
                    message=saved[0].message,
                )
                events.append(session, job.workspace_id, "files_changed", owner, _dump(changed))
            payload = JobFinished(
                job_id=job_id,
                state=state,
                result=result,
                error=error,
                files=[] if result is None else result.files,
            )
            events.append(session, job.workspace_id, "job_finished", owner, _dump(payload))
            return job.workspace_id

    # --- cancel and snapshots ------------------------------------------------------------------

    def cancel(self, workspace_id: str, job_id: str) -> tuple[stored.JobRow, bool]:
        """Stop a job; the job and whether it has stopped yet (a running one is given
        :data:`CANCEL_WAIT` seconds). 404 for no such job, 409 for one that has ended."""
        job = self._job(workspace_id, job_id)
        if job.state.finished:
            raise ApiError(409, "conflict", f"job {job_id} has {job.state.value} already")
        if job.state is JobState.QUEUED:
            with self.services.db.write() as session:
                moved = stored.finish(
                    session, job_id, JobState.CANCELLED, error="cancelled before it started"
                )
                if moved:
                    payload = JobFinished(
                        job_id=job_id,
                        state=JobState.CANCELLED,
                        result=None,
                        error="cancelled before it started",
                        files=[],
                    )
                    owner = stored.owner_of(session, job)
                    events.append(session, workspace_id, "job_finished", owner, _dump(payload))
            try:
                self.runner.cancel(job_id)
            except RunnerUnavailableError:  # a worker that starts it finds it ended, and stops
                if not moved:
                    raise self._unstoppable(job_id) from None
                logger.warning("job %s: the workers could not be told of its cancel", job_id)
            if moved:
                self.services.hub.notify(workspace_id)
                return self._job(workspace_id, job_id), True
        with self._lock:
            done = self._done.get(job_id)
        try:
            self.runner.cancel(job_id)
        except RunnerUnavailableError:
            raise self._unstoppable(job_id) from None
        if done is not None:
            done.wait(CANCEL_WAIT)
        job = self._job(workspace_id, job_id)
        return job, job.state.finished

    @staticmethod
    def _unstoppable(job_id: str) -> ApiError:
        return ApiError(
            503,
            "unavailable",
            f"job {job_id} could not be stopped: the job queue is unreachable; try again",
            headers=RETRY_LATER,
        )

    def _job(self, workspace_id: str, job_id: str) -> stored.JobRow:
        with self.services.db.read() as session:
            job = stored.get(session, job_id, workspace_id)
        if job is None:
            raise not_found(f"no job {job_id!r} in this workspace")
        return job

    def _snapshot_file(self, job_id: str) -> Path:
        return self.snapshots / f"{job_id}.vzrm"

    def _keep_snapshot(self, job_id: str, buffer: bytes) -> None:
        target = self._snapshot_file(job_id)
        target.parent.mkdir(parents=True, exist_ok=True)
        fresh = target.with_name(f".{target.name}.{threading.get_ident()}")
        fresh.write_bytes(buffer)
        os.replace(fresh, target)

    def snapshot(self, job_id: str) -> bytes | None:
        """The newest roadmap of a job as a VZRM buffer (its final one once it ended)."""
        try:
            return self._snapshot_file(job_id).read_bytes()
        except FileNotFoundError:
            return None


class _EndedMeanwhileError(Exception):
    """The job's end was recorded by another transaction while this one saved its files."""


def _save_message(job: stored.JobRow) -> str:
    """The message of the revisions a job saves."""
    if job.kind == JobKind.BENCHMARK:
        benchmark = BenchmarkRequest.model_validate(job.request)
        return (
            f"benchmark job {job.id}: {len(benchmark.runs)} configurations x "
            f"{len(benchmark.seeds)} seeds"
        )
    request = PlanRequest.model_validate(job.request)
    return f"planner job {job.id}: {request.planner} seed {request.seed}"


def _ref(info: RevisionInfo) -> JobFileRef:
    return JobFileRef(path=info.path, revision=info.number)


def _failure(error: str, log: str = "") -> Outcome:
    return Outcome(ending=Ending.FAILED, error=error, log=log)


def _dump(payload: Any) -> dict[str, Any]:
    dumped: dict[str, Any] = payload.model_dump(mode="json")
    return dumped
