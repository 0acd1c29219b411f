"""The jobs table: a job is created queued, moves to running, and ends once (succeeded,
failed or cancelled). Every move is a compare-and-set on the state, so of a cancel and a
finish that race exactly one lands, and a finished job never changes again."""

from __future__ import annotations

import secrets
from dataclasses import dataclass
from datetime import datetime
from typing import Any

from sqlalchemy import select, update
from sqlalchemy.orm import Session

from vizmo.store.tables import Job, JobState, User, utcnow

UNFINISHED = (JobState.QUEUED.value, JobState.RUNNING.value)
LOG_LIMIT = 64 * 1024
"""Characters of a job's log kept (its end: where a failure shows)."""


@dataclass(frozen=True)
class JobRow:
    """A job as stored, with its owner's name."""

    id: str
    workspace_id: str
    owner_id: int | None
    owner: str | None
    kind: str
    state: JobState
    request: dict[str, Any]
    files: dict[str, Any]
    progress: dict[str, Any] | None
    result: dict[str, Any] | None
    error: str | None
    log: str
    command: str
    created_at: datetime
    started_at: datetime | None
    finished_at: datetime | None


def _row(job: Job, owner: str | None) -> JobRow:
    return JobRow(
        id=job.id,
        workspace_id=job.workspace_id,
        owner_id=job.owner_id,
        owner=owner,
        kind=job.kind,
        state=JobState(job.state),
        request=job.request,
        files=job.files,
        progress=job.progress,
        result=job.result,
        error=job.error,
        log=job.log,
        command=job.command,
        created_at=job.created_at,
        started_at=job.started_at,
        finished_at=job.finished_at,
    )


def new_id() -> str:
    return secrets.token_hex(8)


def create(
    session: Session,
    *,
    job_id: str,
    workspace_id: str,
    owner: User | None,
    request: dict[str, Any],
    files: dict[str, Any],
    command: str,
    kind: str = "plan",
) -> JobRow:
    job = Job(
        id=job_id,
        workspace_id=workspace_id,
        owner_id=None if owner is None else owner.id,
        kind=kind,
        request=request,
        files=files,
        state=JobState.QUEUED.value,
        log="",
        command=command,
        created_at=utcnow(),
    )
    session.add(job)
    session.flush()
    return _row(job, None if owner is None else owner.username)


def _select() -> Any:
    return select(Job, User.username).outerjoin(User, User.id == Job.owner_id)


def get(session: Session, job_id: str, workspace_id: str | None = None) -> JobRow | None:
    """A job by id (and, when given, only if it belongs to the workspace)."""
    query = _select().where(Job.id == job_id)
    if workspace_id is not None:
        query = query.where(Job.workspace_id == workspace_id)
    found = session.execute(query).first()
    return None if found is None else _row(found[0], found[1])


def list_jobs(session: Session, workspace_id: str, limit: int = 100) -> list[JobRow]:
    """The workspace's jobs, newest first."""
    rows = session.execute(
        _select()
        .where(Job.workspace_id == workspace_id)
        .order_by(Job.created_at.desc(), Job.id.desc())
        .limit(limit)
    )
    return [_row(job, owner) for job, owner in rows]


def _move(session: Session, job_id: str, states: tuple[str, ...], **values: Any) -> bool:
    moved = session.execute(
        update(Job)
        .where(Job.id == job_id, Job.state.in_(states))
        .values(**values)
        .execution_options(synchronize_session=False)
    )
    return bool(moved.rowcount == 1)  # type: ignore[attr-defined]


def mark_running(session: Session, job_id: str) -> bool:
    """Queued -> running; False if the job is gone or no longer queued."""
    return _move(
        session,
        job_id,
        (JobState.QUEUED.value,),
        state=JobState.RUNNING.value,
        started_at=utcnow(),
    )


def set_progress(session: Session, job_id: str, progress: dict[str, Any]) -> bool:
    """The latest progress of a running job; False if it is not running (any more)."""
    return _move(session, job_id, (JobState.RUNNING.value,), progress=progress)


def finish(
    session: Session,
    job_id: str,
    state: JobState,
    *,
    result: dict[str, Any] | None = None,
    error: str | None = None,
    log: str = "",
    progress: dict[str, Any] | None = None,
) -> bool:
    """End an unfinished job; False if it had ended already (or is gone)."""
    if not state.finished:
        raise ValueError(f"{state.value} is not a final state")
    values: dict[str, Any] = {
        "state": state.value,
        "result": result,
        "error": error,
        "log": log[-LOG_LIMIT:],
        "finished_at": utcnow(),
    }
    if progress is not None:
        values["progress"] = progress
    return _move(session, job_id, UNFINISHED, **values)


def unfinished(session: Session) -> list[JobRow]:
    """Every queued or running job, oldest first."""
    rows = session.execute(_select().where(Job.state.in_(UNFINISHED)).order_by(Job.created_at))
    return [_row(job, owner) for job, owner in rows]


def owner_of(session: Session, job: JobRow) -> User | None:
    return None if job.owner_id is None else session.get(User, job.owner_id)
