"""``VizmoClient``: the service's REST API as typed Python calls, for scripts.

Every method is one route of :mod:`vizmo.client.routes` (``login`` three) and returns the
pydantic model the server answers with; a refusal raises :class:`ApiError`.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from types import TracebackType
from typing import TYPE_CHECKING, Any, Self, TypeVar

import httpx2
import numpy as np
import numpy.typing as npt
from pydantic import BaseModel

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
from vizmo.planning.request import PlanRequest
from vizmo.scene import (
    PathValidity,
    RoadmapEdgeInfo,
    RoadmapNodeInfo,
    decode_path_frames,
    decode_roadmap_intermediates,
    decode_roadmap_validity,
)

from . import routes
from .errors import JobTimeoutError, error_of
from .routes import Route

if TYPE_CHECKING:
    from vizmo.api.routes.planners import Catalog

API = "/api/v1"
DEFAULT_TIMEOUT = 60.0
"""Seconds a request may take (an upload of a large folder takes a while)."""
POLL_INTERVAL = 0.25
"""Seconds between two looks at a job while waiting for it."""

T = TypeVar("T")
F = TypeVar("F", bound=Callable[..., Any])


def calls(*used: Route[Any]) -> Callable[[F], F]:
    """Mark a method with the routes it calls (tests check each against the OpenAPI
    document of the app)."""

    def mark(method: F) -> F:
        method.__vizmo_routes__ = used  # type: ignore[attr-defined]
        return method

    return mark


def routes_of(method: Callable[..., Any]) -> tuple[Route[Any], ...]:
    """The routes a method of :class:`VizmoClient` calls (empty if it calls none)."""
    found: tuple[Route[Any], ...] = getattr(method, "__vizmo_routes__", ())
    return found


def service_root(url: str) -> str:
    """The URL of a service without a trailing slash or ``/api/v1``:
    ``http://host:8000/api/v1/`` -> ``http://host:8000``."""
    return url.strip().rstrip("/").removesuffix(API).rstrip("/")


Uploads = Mapping[str, bytes] | Sequence[str | os.PathLike[str]] | str | os.PathLike[str]
"""What :meth:`VizmoClient.upload` takes: workspace path -> content, or files and folders."""


def upload_entries(files: Uploads) -> dict[str, bytes]:
    """Workspace path -> content of what to upload: a mapping as it is; of paths (or one
    path), a file by its name and a folder by every file under it, at its path relative to
    the folder."""
    if isinstance(files, Mapping):
        return dict(files)
    entries: dict[str, bytes] = {}
    for given in [files] if isinstance(files, str | os.PathLike) else files:
        path = Path(given)
        if path.is_dir():
            found = [(f.relative_to(path).as_posix(), f) for f in sorted(path.rglob("*"))]
            found = [(name, f) for name, f in found if f.is_file()]
        else:
            found = [(path.name, path)]
        for name, source in found:
            if name in entries:
                raise ValueError(f"two files would be uploaded as {name!r} (one is {source})")
            entries[name] = source.read_bytes()
    return entries


def _body(model: type[BaseModel], **fields: Any) -> Any:
    """A request body of ``model`` as JSON data, unchecked: the service checks it and
    answers a bad one with an :class:`ApiError` (422) that names the field."""
    return model.model_construct(**fields).model_dump(mode="json")


class VizmoClient:
    """A client of one Vizmo Web service at ``base_url`` (e.g. ``http://127.0.0.1:8000``)
    with an API token (or None, then :meth:`login` gets one).

    ``http`` is the HTTP client to send with (e.g. a ``fastapi.testclient.TestClient``); by
    default the client makes its own and closes it on :meth:`close` or leaving ``with``.
    """

    def __init__(
        self,
        base_url: str,
        token: str | None = None,
        *,
        http: httpx2.Client | None = None,
        timeout: float = DEFAULT_TIMEOUT,
    ) -> None:
        self.base_url = service_root(base_url)
        self.token = token
        self._owned = http is None
        self.http = http if http is not None else httpx2.Client(timeout=timeout)

    def __enter__(self) -> Self:
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        error: BaseException | None,
        trace: TracebackType | None,
    ) -> None:
        self.close()

    def close(self) -> None:
        """Close the HTTP client if this client made it."""
        if self._owned:
            self.http.close()

    # -- sending

    def _send(
        self,
        route: Route[Any],
        *,
        params: Mapping[str, str | int | None] | None = None,
        json: Any = None,
        content: bytes | None = None,
        files: list[tuple[str, tuple[str, bytes, str]]] | None = None,
        data: Mapping[str, str] | None = None,
        headers: Mapping[str, str] | None = None,
        bearer: bool = True,
        **path: str | int,
    ) -> httpx2.Response:
        sent = dict(headers or {})
        if bearer and self.token is not None:
            sent["Authorization"] = f"Bearer {self.token}"
        query = {key: value for key, value in (params or {}).items() if value is not None}
        response = self.http.request(
            route.method,
            self.base_url + API + route.url(**path),
            params=query or None,
            json=json,
            content=content,
            files=files,
            data=data,
            headers=sent,
        )
        if not response.is_success:
            raise error_of(response)
        return response

    def _call(self, route: Route[T], **arguments: Any) -> T:
        response = self._send(route, **arguments)
        if route.returns is None:
            raise TypeError(f"{route.method} {route.path} answers no JSON")
        return route.returns.validate_json(response.content)

    # -- the service and the caller

    @calls(routes.HEALTH)
    def health(self) -> Health:
        """Is the service up (needs no token)."""
        return self._call(routes.HEALTH)

    @calls(routes.ME)
    def me(self) -> Me:
        """The caller."""
        return self._call(routes.ME)

    @calls(routes.LOGIN, routes.CREATE_TOKEN, routes.LOGOUT)
    def login(self, username: str, password: str, token_name: str = "vizmo client") -> TokenCreated:
        """Log in with a password, create an API token (the client uses it from now on) and
        end the session; the token's secret is in ``.token`` of what this returns."""
        login = _body(LoginRequest, username=username, password=password)
        me = self._call(routes.LOGIN, json=login, bearer=False)
        csrf = {"X-CSRF-Token": me.csrf or ""}
        body = _body(TokenCreate, name=token_name)
        created = self._call(routes.CREATE_TOKEN, json=body, headers=csrf, bearer=False)
        self._send(routes.LOGOUT, headers=csrf, bearer=False)
        self.token = created.token
        return created

    @calls(routes.REVOKE_TOKEN)
    def revoke_token(self, token_id: int) -> None:
        """Revoke one of the caller's API tokens (the client's own one too)."""
        self._send(routes.REVOKE_TOKEN, token_id=token_id)

    # -- workspaces and files

    @calls(routes.WORKSPACES)
    def workspaces(self) -> list[WorkspaceOut]:
        """The caller's workspaces."""
        return self._call(routes.WORKSPACES)

    @calls(routes.CREATE_WORKSPACE)
    def create_workspace(self, name: str, description: str = "") -> WorkspaceOut:
        """A new workspace, owned by the caller."""
        body = _body(WorkspaceCreate, name=name, description=description)
        return self._call(routes.CREATE_WORKSPACE, json=body)

    @calls(routes.UPLOAD)
    def upload(
        self,
        workspace: str,
        files: Uploads,
        folder: str = "",
        *,
        message: str = "",
    ) -> list[FileOut]:
        """Upload files in one request: workspace path -> content, or paths of files (by
        name) and folders (every file under one, at its path relative to it); ``folder``
        puts them all in a folder of the workspace. Each becomes a new revision."""
        entries = upload_entries(files)
        if not entries:
            raise ValueError("there is nothing to upload")
        parts = [
            ("files", (name, content, "application/octet-stream"))
            for name, content in entries.items()
        ]
        form = {"folder": folder, "message": message}
        return self._call(routes.UPLOAD, files=parts, data=form, workspace_id=workspace)

    @calls(routes.FILES)
    def files(self, workspace: str) -> list[FileOut]:
        """Every file of a workspace at its newest revision, by path."""
        return self._call(routes.FILES, workspace_id=workspace)

    @calls(routes.DOWNLOAD)
    def download(self, workspace: str, path: str, revision: int | None = None) -> bytes:
        """A file's content: its newest revision, or ``revision``."""
        params = {"revision": revision}
        return self._send(routes.DOWNLOAD, params=params, workspace_id=workspace, path=path).content

    @calls(routes.SAVE)
    def save(
        self,
        workspace: str,
        path: str,
        content: bytes,
        *,
        base_revision: int,
        message: str = "",
    ) -> FileOut:
        """Save ``content`` as the next revision of ``path``, if ``base_revision`` is still
        its newest (0: the file must not exist yet); else raise :class:`StaleRevision` with
        the current revision."""
        return self._call(
            routes.SAVE,
            content=content,
            headers={"If-Match": f'"{base_revision}"'},
            params={"message": message or None},
            workspace_id=workspace,
            path=path,
        )

    @calls(routes.HISTORY)
    def history(self, workspace: str, path: str) -> list[FileOut]:
        """Every revision of a file, newest first (a deleting one included)."""
        return self._call(routes.HISTORY, workspace_id=workspace, path=path)

    # -- what the scene shows (buffers come decoded: see vizmo.scene.layouts)

    @calls(routes.PATH_VALIDITY)
    def path_validity(
        self,
        workspace: str,
        env: str,
        path: str,
        *,
        map: str | None = None,
        query: str | None = None,
    ) -> PathValidity:
        """The validity of each frame of a path, with the bodies in collision; robots it
        does not move stand as in the scene of these files."""
        params = {"env": env, "path": path, "map": map, "query": query}
        return self._call(routes.PATH_VALIDITY, params=params, workspace_id=workspace)

    @calls(routes.ROADMAP_VALIDITY)
    def roadmap_validity(
        self, workspace: str, env: str, map: str
    ) -> tuple[npt.NDArray[np.bool_], npt.NDArray[np.bool_]]:
        """(N,) validity of each roadmap node and (E,) of each edge by the local planner (the
        edges in the roadmap buffer's order)."""
        params = {"env": env, "map": map}
        data = self._send(routes.ROADMAP_VALIDITY, params=params, workspace_id=workspace)
        return decode_roadmap_validity(data.content)

    @calls(routes.ROADMAP_NODE)
    def roadmap_node(self, workspace: str, env: str, map: str, row: int) -> RoadmapNodeInfo:
        """The roadmap node of row ``row``: id, configuration, component, neighbors."""
        params = {"env": env, "map": map, "row": row}
        return self._call(routes.ROADMAP_NODE, params=params, workspace_id=workspace)

    @calls(routes.ROADMAP_EDGE)
    def roadmap_edge(self, workspace: str, env: str, map: str, row: int) -> RoadmapEdgeInfo:
        """The roadmap edge of row ``row`` of the roadmap buffer's edges (each connected pair
        once): its nodes, weight, intermediates and how the file lists it."""
        params = {"env": env, "map": map, "row": row}
        return self._call(routes.ROADMAP_EDGE, params=params, workspace_id=workspace)

    @calls(routes.ROADMAP_INTERMEDIATES)
    def roadmap_intermediates(
        self, workspace: str, env: str, map: str
    ) -> tuple[npt.NDArray[np.float32], npt.NDArray[np.uint32], npt.NDArray[np.uint32]]:
        """The edges as polylines through their intermediate configurations: (K, 3) points,
        (S, 2) segments into the N node positions followed by the points, (S,) edge rows."""
        params = {"env": env, "map": map}
        data = self._send(routes.ROADMAP_INTERMEDIATES, params=params, workspace_id=workspace)
        return decode_roadmap_intermediates(data.content)

    @calls(routes.EDGE_FRAMES)
    def edge_frames(
        self,
        workspace: str,
        env: str,
        map: str,
        row: int,
        *,
        path: str | None = None,
        query: str | None = None,
    ) -> npt.NDArray[np.float32]:
        """(T, B, 7) poses of every scene body as the robot moves along edge ``row`` by the
        local planner; other robots stand as in the scene of these files."""
        params: dict[str, str | int | None] = {
            "env": env,
            "map": map,
            "row": row,
            "path": path,
            "query": query,
        }
        data = self._send(routes.EDGE_FRAMES, params=params, workspace_id=workspace)
        return decode_path_frames(data.content)

    # -- planner jobs

    @calls(routes.PLANNERS)
    def planners(self) -> Catalog:
        """The planners and valid-state samplers, with the JSON Schemas of their parameters."""
        return self._call(routes.PLANNERS)

    @calls(routes.START_JOB)
    def start_job(
        self,
        workspace: str,
        env: str,
        query: str | None,
        request: PlanRequest | None = None,
        *,
        out_map: str | None = None,
        out_path: str | None = None,
        map: str | None = None,
    ) -> JobOut:
        """Start a planner job on workspace files: the environment, a query file (None: the
        problem file's own), optionally a roadmap to continue from; ``request`` says which
        planner, for how long, with which seed and parameters (default: PRM for 10 s).
        The roadmap and path are saved to ``out_map`` and ``out_path`` (default: beside
        the environment, named after it, the planner and the seed)."""
        body = _body(
            JobCreate,
            env=env,
            query=query,
            map=map,
            request=request if request is not None else PlanRequest(),
            out_map=out_map,
            out_path=out_path,
        )
        return self._call(routes.START_JOB, json=body, workspace_id=workspace)

    @calls(routes.START_BENCHMARK)
    def start_benchmark(
        self,
        workspace: str,
        env: str,
        query: str | None,
        runs: list[PlanRequest],
        seeds: list[int],
        *,
        query_index: int = 0,
        out_csv: str | None = None,
        out_log: str | None = None,
    ) -> JobOut:
        """Start a benchmark job: every planner configuration of ``runs`` once per seed on
        query ``query_index``; the rows are saved as CSV to ``out_csv`` and OMPL's benchmark
        log to ``out_log`` (default: beside the environment, named after it and the job).
        Its result holds the summary per configuration."""
        body = _body(
            BenchmarkCreate,
            env=env,
            query=query,
            query_index=query_index,
            runs=runs,
            seeds=seeds,
            out_csv=out_csv,
            out_log=out_log,
        )
        return self._call(routes.START_BENCHMARK, json=body, workspace_id=workspace)

    @calls(routes.JOBS)
    def jobs(self, workspace: str, limit: int = 100) -> list[JobOut]:
        """The workspace's jobs, newest first."""
        return self._call(routes.JOBS, params={"limit": limit}, workspace_id=workspace)

    @calls(routes.JOB)
    def job(self, workspace: str, job_id: str) -> JobOut:
        """One job: its state, progress and (once it ended) result or error."""
        return self._call(routes.JOB, workspace_id=workspace, job_id=job_id)

    @calls(routes.CANCEL_JOB)
    def cancel_job(self, workspace: str, job_id: str) -> JobOut:
        """Cancel a job; it is ``cancelled`` when this returns, or soon after (within 1 s)."""
        return self._call(routes.CANCEL_JOB, workspace_id=workspace, job_id=job_id)

    @calls(routes.JOB)
    def wait_job(
        self,
        workspace: str,
        job_id: str,
        on_progress: Callable[[JobOut], object] | None = None,
        timeout: float | None = None,
        *,
        interval: float = POLL_INTERVAL,
    ) -> JobOut:
        """The job once it has ended (succeeded, failed or cancelled), looked at every
        ``interval`` seconds; ``on_progress`` gets it at each look. Raises
        :class:`JobTimeoutError` if it is still queued or running after ``timeout`` seconds."""
        deadline = None if timeout is None else time.monotonic() + timeout
        while True:
            job = self.job(workspace, job_id)
            if on_progress is not None:
                on_progress(job)
            if job.state.finished:
                return job
            if deadline is not None and time.monotonic() >= deadline:
                raise JobTimeoutError(job_id, job.state.value, timeout or 0.0)
            time.sleep(interval)
