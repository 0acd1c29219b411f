"""Planner jobs of a workspace: start one, or a benchmark (editors), list them and follow
one (viewers), cancel one (editors), and fetch the roadmap of a running job as it grows.
Progress and the end of a job also arrive on the workspace WebSocket (``job_progress``,
``job_finished``)."""

from __future__ import annotations

from typing import Annotated, Any

from fastapi import APIRouter, Depends, Query, Response
from starlette.concurrency import run_in_threadpool

from vizmo.api.auth import EditorDep, ViewerDep
from vizmo.api.problems import ApiError, not_found
from vizmo.api.services import Services, get_services
from vizmo.jobs.manager import JobManager
from vizmo.jobs.records import (
    BenchmarkCreate,
    BenchmarkOutcome,
    JobCreate,
    JobFiles,
    JobKind,
    JobOut,
    JobProgressValues,
    JobResult,
)
from vizmo.planning.benchmark import BenchmarkRequest
from vizmo.planning.request import PlanRequest
from vizmo.store import jobs as stored

router = APIRouter(prefix="/workspaces/{workspace_id}", tags=["jobs"])
ServicesDep = Annotated[Services, Depends(get_services)]
BINARY: dict[int | str, dict[str, Any]] = {200: {"content": {"application/octet-stream": {}}}}


def manager_of(services: Services) -> JobManager:
    if services.jobs is None:
        raise ApiError(503, "unavailable", "this server runs no jobs")
    return services.jobs


def job_out(job: stored.JobRow) -> JobOut:
    kind = JobKind(job.kind)
    plan = kind is JobKind.PLAN
    outcome = JobResult if plan else BenchmarkOutcome
    return JobOut(
        id=job.id,
        workspace_id=job.workspace_id,
        owner=job.owner,
        kind=kind,
        state=job.state,
        request=PlanRequest.model_validate(job.request) if plan else None,
        benchmark=None if plan else BenchmarkRequest.model_validate(job.request),
        files=JobFiles.model_validate(job.files),
        progress=None if job.progress is None else JobProgressValues(**job.progress),
        result=None if job.result is None else outcome.model_validate(job.result),
        error=job.error,
        command=job.command,
        created_at=job.created_at,
        started_at=job.started_at,
        finished_at=job.finished_at,
    )


@router.post("/jobs", status_code=201, summary="Start a planner job")
def start_job(body: JobCreate, access: EditorDep, services: ServicesDep) -> JobOut:
    job = manager_of(services).submit(access.workspace.id, access.user, body)
    return job_out(job)


@router.post("/benchmarks", status_code=201, summary="Start a benchmark job")
def start_benchmark(body: BenchmarkCreate, access: EditorDep, services: ServicesDep) -> JobOut:
    job = manager_of(services).submit_benchmark(access.workspace.id, access.user, body)
    return job_out(job)


@router.get("/jobs", summary="The workspace's jobs, newest first")
def list_jobs(
    access: ViewerDep,
    services: ServicesDep,
    limit: Annotated[int, Query(ge=1, le=1000)] = 100,
) -> list[JobOut]:
    with services.db.read() as session:
        return [job_out(job) for job in stored.list_jobs(session, access.workspace.id, limit)]


def _job(services: Services, workspace_id: str, job_id: str) -> stored.JobRow:
    with services.db.read() as session:
        job = stored.get(session, job_id, workspace_id)
    if job is None:
        raise not_found(f"no job {job_id!r} in this workspace")
    return job


@router.get("/jobs/{job_id}", summary="One job: its state, progress and result")
def get_job(job_id: str, access: ViewerDep, services: ServicesDep) -> JobOut:
    return job_out(_job(services, access.workspace.id, job_id))


@router.post(
    "/jobs/{job_id}/cancel",
    summary="Cancel a job: 200 once it stopped, 202 while it is stopping",
    responses={202: {"model": JobOut, "description": "still stopping"}},
)
async def cancel_job(
    job_id: str, access: EditorDep, services: ServicesDep, response: Response
) -> JobOut:
    manager = manager_of(services)
    job, stopped = await run_in_threadpool(manager.cancel, access.workspace.id, job_id)
    response.status_code = 200 if stopped else 202
    return job_out(job)


@router.get(
    "/jobs/{job_id}/roadmap",
    summary="The job's newest roadmap (a VZRM buffer): as it grows, then the final one",
    response_class=Response,
    responses=BINARY,
)
def job_roadmap(job_id: str, access: ViewerDep, services: ServicesDep) -> Response:
    job = _job(services, access.workspace.id, job_id)
    buffer = manager_of(services).snapshot(job.id)
    if buffer is None:
        raise not_found(f"job {job_id} has no roadmap yet")
    return Response(
        buffer,
        media_type="application/octet-stream",
        headers={"Cache-Control": "no-store", "X-Vizmo-Job-State": job.state.value},
    )
