"""What crosses the process boundary of a job, as plain data: the spec that goes in (every
file the run reads, by workspace path, so the job needs no database), the progress reports
that come out while it runs, and the output at the end. All of it is JSON (bytes as base64),
so it travels through a pipe, a Celery broker or a result backend alike."""

from __future__ import annotations

from enum import StrEnum
from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, TypeAdapter

from vizmo.planning.benchmark import BenchmarkRequest, PlannerSummary
from vizmo.planning.request import PlanRequest

BYTES_AS_BASE64 = ConfigDict(ser_json_bytes="base64", val_json_bytes="base64")


class JobSpec(BaseModel):
    """One planner run: ``files`` holds the content of every file it reads (environment,
    its meshes, the query, the roadmap to continue from) under its workspace path; the
    outputs are written under the workspace paths ``out_map`` and ``out_path``."""

    model_config = BYTES_AS_BASE64

    kind: Literal["plan"] = "plan"
    files: dict[str, bytes] = Field(description="workspace path -> content")
    env: str
    query: str | None = Field(default=None, description="None: the problem file's own query")
    map: str | None = Field(default=None, description="a roadmap to continue from")
    request: PlanRequest
    out_map: str
    out_path: str

    @property
    def time_budget(self) -> float:
        """Seconds of planning the job may take (loading and saving aside)."""
        return self.request.time_limit


class BenchmarkSpec(BaseModel):
    """A benchmark: every configuration of ``benchmark`` once per seed on the files' problem;
    the rows go to ``out_csv``, OMPL's benchmark log to ``out_log``."""

    model_config = BYTES_AS_BASE64

    kind: Literal["benchmark"] = "benchmark"
    files: dict[str, bytes] = Field(description="workspace path -> content")
    env: str
    query: str | None = Field(default=None, description="None: the problem file's own query")
    benchmark: BenchmarkRequest
    out_csv: str
    out_log: str

    @property
    def time_budget(self) -> float:
        """Every run's time limit and grace (each builds its problem and simplifies)."""
        runs = self.benchmark.runs
        seeds = len(self.benchmark.seeds)
        return sum(r.time_limit + self.benchmark.grace for r in runs) * seeds


Spec = JobSpec | BenchmarkSpec
"""A job's spec, of either kind."""
SPECS: TypeAdapter[Spec] = TypeAdapter(Annotated[Spec, Field(discriminator="kind")])
"""Reads either kind of spec from its JSON."""


class JobProgress(BaseModel):
    """A report of a running job. ``elapsed`` counts from the start of its process."""

    model_config = BYTES_AS_BASE64

    elapsed: float = 0.0
    nodes: int = 0
    edges: int = 0
    components: int = 0
    collision_checks: int = 0
    runs_done: int = Field(default=0, description="a benchmark's runs finished")
    runs_total: int = Field(default=0, description="a benchmark's runs in all (0: no benchmark)")
    roadmap: bytes | None = Field(
        default=None, description="the roadmap so far as a VZRM buffer, when the run took one"
    )

    def counts(self) -> dict[str, float | int]:
        """The numbers, without the roadmap (what the API stores and sends)."""
        return self.model_dump(exclude={"roadmap"})


class JobStats(BaseModel):
    solved: bool
    exact: bool
    time: float = Field(description="seconds of planning")
    nodes: int
    edges: int
    connected_components: int
    path_length: float
    simplified_length: float
    collision_checks: int


class BenchmarkStats(BaseModel):
    """A benchmark's figures: its runs, those that failed, and the summary per
    configuration."""

    runs: int
    errors: int = Field(description="runs that gave no result (an error, a crash, a timeout)")
    duration: float = Field(description="seconds the benchmark took")
    summary: list[PlannerSummary]


class JobOutput(BaseModel):
    """What a job made: its statistics (a planner run's, or a benchmark's), the files
    written (workspace path -> content: the roadmap, and the path when one was found; a
    benchmark's CSV and log), and a planner run's final roadmap as a VZRM buffer and
    equivalent ``vizmo plan`` command line (a benchmark's record holds one per run)."""

    model_config = BYTES_AS_BASE64

    stats: JobStats | BenchmarkStats
    files: dict[str, bytes]
    roadmap: bytes | None = None
    command: list[str] = Field(default_factory=list)


class Ending(StrEnum):
    SUCCEEDED = "succeeded"
    FAILED = "failed"
    CANCELLED = "cancelled"


class Outcome(BaseModel):
    """How a job's process ended: its output, or why there is none; ``log`` is the end of
    what the process printed (OMPL's warnings, a traceback, a fatal signal's stack)."""

    model_config = BYTES_AS_BASE64

    ending: Ending
    output: JobOutput | None = None
    error: str | None = None
    log: str = ""
    progress: JobProgress | None = Field(
        default=None, description="the last progress report (without its roadmap)"
    )
