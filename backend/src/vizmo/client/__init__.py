"""A typed Python client of the Vizmo Web service: :class:`VizmoClient`, whose methods take
and return the pydantic models the service's routes are declared with (re-exported here)."""

from vizmo.api.schemas import FileOut, Health, Me, TokenCreated, UserOut, WorkspaceOut
from vizmo.jobs.records import (
    BenchmarkOutcome,
    JobFileRef,
    JobFiles,
    JobKind,
    JobOut,
    JobProgressValues,
    JobResult,
)
from vizmo.planning.benchmark import BenchmarkRequest, PlannerSummary
from vizmo.planning.request import PlanRequest
from vizmo.scene import PathValidity, RoadmapEdgeInfo, RoadmapNodeInfo
from vizmo.store.tables import JobState

from .client import VizmoClient
from .errors import ApiError, JobTimeoutError, StaleRevision

Job = JobOut

__all__ = [
    "ApiError",
    "BenchmarkOutcome",
    "BenchmarkRequest",
    "FileOut",
    "Health",
    "Job",
    "JobFileRef",
    "JobFiles",
    "JobKind",
    "JobOut",
    "JobProgressValues",
    "JobResult",
    "JobState",
    "JobTimeoutError",
    "Me",
    "PathValidity",
    "PlanRequest",
    "PlannerSummary",
    "RoadmapEdgeInfo",
    "RoadmapNodeInfo",
    "StaleRevision",
    "TokenCreated",
    "UserOut",
    "VizmoClient",
    "WorkspaceOut",
]
