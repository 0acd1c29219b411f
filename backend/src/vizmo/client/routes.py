"""The routes the client calls: method, path under ``/api/v1``, and the pydantic types of the
bodies, which are the very models the server's routes declare (so the OpenAPI document is
generated from them too, and a test checks each route against it)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cached_property
from typing import TYPE_CHECKING, Any, Generic, Literal, TypeVar
from urllib.parse import quote

from pydantic import BaseModel, TypeAdapter

from vizmo.api.schemas import (
    FileOut,
    Health,
    LoginRequest,
    Me,
    TokenCreate,
    TokenCreated,
    WorkspaceCreate,
    WorkspaceOut,
)
from vizmo.jobs.records import BenchmarkCreate, JobCreate, JobOut
from vizmo.scene import PathValidity, RoadmapEdgeInfo, RoadmapNodeInfo

if TYPE_CHECKING:
    from vizmo.api.routes.planners import Catalog

T = TypeVar("T")
Method = Literal["GET", "POST", "PUT", "PATCH", "DELETE"]
Body = Literal["none", "json", "multipart", "bytes"]


@dataclass(frozen=True)
class Route(Generic[T]):
    """One operation of the API: its method, path, the type of its JSON response (None: the
    response is a file's bytes, ``media``, or empty), its status, and what it is sent."""

    method: Method
    path: str
    """Under ``/api/v1``, with ``{name}`` parameters; ``{path}`` holds slashes."""
    response: TypeAdapter[T] | Callable[[], TypeAdapter[T]] | None
    """The response's type, or a function that makes it on first use (for a type whose
    module is slow to import)."""
    status: int = 200
    body: Body = "none"
    model: type[BaseModel] | None = None
    """The model of a JSON request body."""
    media: str = "application/json"
    query: tuple[str, ...] = field(default=())
    """The query parameters the client sends."""

    @cached_property
    def returns(self) -> TypeAdapter[T] | None:
        """What parses the JSON response (None: the response is not JSON)."""
        if self.response is None or isinstance(self.response, TypeAdapter):
            return self.response
        return self.response()

    def url(self, **values: str | int) -> str:
        """The path with its parameters filled in, each quoted (a file path keeps its
        slashes)."""
        filled = self.path
        for name, value in values.items():
            marker = "{" + name + "}"
            if marker not in filled:
                raise KeyError(f"{self.path} has no parameter {name!r}")
            filled = filled.replace(marker, quote(str(value), safe="/" if name == "path" else ""))
        if "{" in filled:
            raise KeyError(f"{self.path}: a parameter is missing in {filled}")
        return filled


HEALTH: Route[Health] = Route("GET", "/health", TypeAdapter(Health))
LOGIN: Route[Me] = Route("POST", "/auth/login", TypeAdapter(Me), body="json", model=LoginRequest)
LOGOUT: Route[None] = Route("POST", "/auth/logout", None, status=204)
ME: Route[Me] = Route("GET", "/auth/me", TypeAdapter(Me))
CREATE_TOKEN: Route[TokenCreated] = Route(
    "POST", "/auth/tokens", TypeAdapter(TokenCreated), status=201, body="json", model=TokenCreate
)
REVOKE_TOKEN: Route[None] = Route("DELETE", "/auth/tokens/{token_id}", None, status=204)
WORKSPACES: Route[list[WorkspaceOut]] = Route("GET", "/workspaces", TypeAdapter(list[WorkspaceOut]))
CREATE_WORKSPACE: Route[WorkspaceOut] = Route(
    "POST",
    "/workspaces",
    TypeAdapter(WorkspaceOut),
    status=201,
    body="json",
    model=WorkspaceCreate,
)
FILES: Route[list[FileOut]] = Route(
    "GET", "/workspaces/{workspace_id}/files", TypeAdapter(list[FileOut])
)
UPLOAD: Route[list[FileOut]] = Route(
    "POST",
    "/workspaces/{workspace_id}/files",
    TypeAdapter(list[FileOut]),
    status=201,
    body="multipart",
)
DOWNLOAD: Route[None] = Route(
    "GET",
    "/workspaces/{workspace_id}/files/{path}",
    None,
    media="application/octet-stream",
    query=("revision",),
)
SAVE: Route[FileOut] = Route(
    "PUT",
    "/workspaces/{workspace_id}/files/{path}",
    TypeAdapter(FileOut),
    body="bytes",
    query=("message",),
)
HISTORY: Route[list[FileOut]] = Route(
    "GET", "/workspaces/{workspace_id}/history/{path}", TypeAdapter(list[FileOut])
)

SCENE = "/workspaces/{workspace_id}/scene"
BUFFERS = "/workspaces/{workspace_id}/buffers"
BINARY = "application/octet-stream"
PATH_VALIDITY: Route[PathValidity] = Route(
    "GET",
    f"{SCENE}/path-validity",
    TypeAdapter(PathValidity),
    query=("env", "path", "map", "query"),
)
ROADMAP_NODE: Route[RoadmapNodeInfo] = Route(
    "GET", f"{SCENE}/roadmap-node", TypeAdapter(RoadmapNodeInfo), query=("env", "map", "row")
)
ROADMAP_EDGE: Route[RoadmapEdgeInfo] = Route(
    "GET", f"{SCENE}/roadmap-edge", TypeAdapter(RoadmapEdgeInfo), query=("env", "map", "row")
)
ROADMAP_VALIDITY: Route[None] = Route(
    "GET", f"{BUFFERS}/roadmap-validity", None, media=BINARY, query=("env", "map")
)
ROADMAP_INTERMEDIATES: Route[None] = Route(
    "GET", f"{BUFFERS}/roadmap-intermediates", None, media=BINARY, query=("env", "map")
)
EDGE_FRAMES: Route[None] = Route(
    "GET",
    f"{BUFFERS}/edge-frames",
    None,
    media=BINARY,
    query=("env", "map", "row", "path", "query"),
)


def _catalog() -> TypeAdapter[Catalog]:
    """The catalog's type, from the planners route (whose import loads OMPL)."""
    from vizmo.api.routes.planners import Catalog

    return TypeAdapter(Catalog)


PLANNERS: Route[Catalog] = Route("GET", "/planners", _catalog)
START_JOB: Route[JobOut] = Route(
    "POST",
    "/workspaces/{workspace_id}/jobs",
    TypeAdapter(JobOut),
    status=201,
    body="json",
    model=JobCreate,
)
START_BENCHMARK: Route[JobOut] = Route(
    "POST",
    "/workspaces/{workspace_id}/benchmarks",
    TypeAdapter(JobOut),
    status=201,
    body="json",
    model=BenchmarkCreate,
)
JOBS: Route[list[JobOut]] = Route(
    "GET", "/workspaces/{workspace_id}/jobs", TypeAdapter(list[JobOut]), query=("limit",)
)
JOB: Route[JobOut] = Route("GET", "/workspaces/{workspace_id}/jobs/{job_id}", TypeAdapter(JobOut))
CANCEL_JOB: Route[JobOut] = Route(
    "POST", "/workspaces/{workspace_id}/jobs/{job_id}/cancel", TypeAdapter(JobOut)
)

ALL: tuple[Route[Any], ...] = tuple(
    value for value in tuple(globals().values()) if isinstance(value, Route)
)
"""Every route the client calls."""
