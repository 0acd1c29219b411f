"""The JSON shapes of jobs in the API: the REST bodies and the payloads of the ``job_progress``
and ``job_finished`` events (exported to ``shared-schema/``)."""

from __future__ import annotations

from datetime import datetime
from enum import StrEnum

from pydantic import BaseModel, ConfigDict, Field

from vizmo.jobs.spec import BenchmarkStats, JobStats
from vizmo.planning.benchmark import BenchmarkRequest
from vizmo.planning.request import PlanRequest
from vizmo.store.tables import JobState

MAX_BENCHMARK_RUNS = 1000
"""Runs (configurations x seeds) one benchmark job may hold."""


class JobKind(StrEnum):
    PLAN = "plan"
    BENCHMARK = "benchmark"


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
    out_map: str | None = Field(default=None, description="a planner run's roadmap")
    out_path: str | None = Field(default=None, description="a planner run's path")
    out_csv: str | None = Field(default=None, description="a benchmark's rows")
    out_log: str | None = Field(default=None, description="a benchmark's OMPL log")


class JobProgressValues(BaseModel):
    """How far a running job got: seconds since its process started, and the planner's
    counts at its last report."""

    model_config = ConfigDict(title="JobProgress")

    elapsed: float
    nodes: int
    edges: int
    components: int
    collision_checks: int
    runs_done: int = Field(default=0, description="a benchmark's runs finished")
    runs_total: int = Field(default=0, description="a benchmark's runs in all (0: no benchmark)")


class JobResult(JobStats):
    """A succeeded job's statistics and the file revisions it saved."""

    files: list[JobFileRef] = Field(description="the roadmap and path saved")


class BenchmarkOutcome(BenchmarkStats):
    """A succeeded benchmark's figures (the summary per configuration) and the file
    revisions it saved (the CSV and the OMPL log)."""

    files: list[JobFileRef]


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


class BenchmarkCreate(BaseModel):
    """Start a benchmark job: every configuration of ``runs`` once per seed of ``seeds`` on
    one query, each run in a process of its own (a crash or a timeout is that run's row)."""

    env: str = Field(description="the environment (or OMPL.app .cfg problem) file")
    query: str | None = Field(default=None, description="None: the problem file's own query")
    query_index: int = Field(default=0, ge=0, description="which query of the query file")
    runs: list[PlanRequest] = Field(
        min_length=1, description="planner configurations (their seeds and queries are replaced)"
    )
    seeds: list[int] = Field(min_length=1, description="OMPL's random seeds, one run each")
    out_csv: str | None = Field(
        default=None, description="default: <env stem>-benchmark-<job>.csv beside the env"
    )
    out_log: str | None = Field(
        default=None, description="default: <env stem>-benchmark-<job>.log beside the env"
    )


class JobOut(BaseModel):
    model_config = ConfigDict(title="Job")

    id: str
    workspace_id: str
    owner: str | None = Field(description="who started it")
    kind: JobKind
    state: JobState
    request: PlanRequest | None = Field(
        description="a planner run's, as run: the planner's name and a seed filled in"
    )
    benchmark: BenchmarkRequest | None = Field(description="a benchmark's, as run")
    files: JobFiles
    progress: JobProgressValues | None
    result: JobResult | BenchmarkOutcome | None
    error: str | None
    command: str = Field(
        description="the equivalent `vizmo plan` command line (a benchmark: one per run)"
    )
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
    result: JobResult | BenchmarkOutcome | None
    error: str | None
    files: list[JobFileRef]
