"""The JSON shapes of jobs in the API: the REST bodies and the payloads of the ``job_progress``
and ``job_finished`` events (exported to ``shared-schema/``)."""

from __future__ import annotations

from datetime import datetime

from pydantic import BaseModel, ConfigDict, Field

from vizmo.planning.request import PlanRequest
from vizmo.store.tables import JobState


class JobFileRef(BaseModel):
    """A workspace file at a revision."""

    path: str
    revision: int


class JobFiles(BaseModel):
    """The files a job read (at the revisions it read) and the names of its outputs."""

    env: JobFileRef
    query: JobFileRef | None = None
    map: JobFileRef | None = Field(default=None, description="the roadmap it continued from")
    meshes: list[JobFileRef] = Field(default_factory=list, description="the environment's")
    out_map: str
    out_path: str


class JobProgressValues(BaseModel):
    """How far a running job got: seconds since its process started, and the planner's
    counts at its last report."""

    model_config = ConfigDict(title="JobProgress")

    elapsed: float
    nodes: int
    edges: int
    components: int
    collision_checks: int


class JobResult(BaseModel):
    """A succeeded job's statistics and the file revisions it saved."""

    solved: bool
    exact: bool
    time: float = Field(description="seconds of planning")
    nodes: int
    edges: int
    connected_components: int
    path_length: float
    simplified_length: float
    collision_checks: int
    files: list[JobFileRef] = Field(description="the roadmap and path saved")


class JobCreate(BaseModel):
    """Start a planner job on workspace files."""

    env: str = Field(description="the environment (or OMPL.app .cfg problem) file")
    query: str | None = Field(default=None, description="None: the problem file's own query")
    map: str | None = Field(default=None, description="a roadmap to continue from")
    request: PlanRequest = Field(default_factory=PlanRequest)
    out_map: str | None = Field(
        default=None, description="default: <env stem>-<planner>-<seed>.map beside the env"
    )
    out_path: str | None = Field(
        default=None, description="default: <env stem>-<planner>-<seed>.path beside the env"
    )


class JobOut(BaseModel):
    model_config = ConfigDict(title="Job")

    id: str
    workspace_id: str
    owner: str | None = Field(description="who started it")
    state: JobState
    request: PlanRequest = Field(description="as run: the planner's name and a seed filled in")
    files: JobFiles
    progress: JobProgressValues | None
    result: JobResult | None
    error: str | None
    command: str = Field(description="the equivalent `vizmo plan` command line")
    created_at: datetime
    started_at: datetime | None
    finished_at: datetime | None


class JobProgressed(BaseModel):
    """Payload of a ``job_progress`` event: sent when a job starts and at least every 0.5 s
    while it runs."""

    job_id: str
    state: JobState
    progress: JobProgressValues


class JobFinished(BaseModel):
    """Payload of a ``job_finished`` event: how a job ended, its result and saved files."""

    job_id: str
    state: JobState
    result: JobResult | None
    error: str | None
    files: list[JobFileRef]
