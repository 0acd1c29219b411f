"""The scene of a workspace: the resolved document of an environment with a roadmap, a path
and queries (JSON), and the binary buffers it points to: each mesh's geometry, the roadmap
(node positions, edge pairs, component ids), its configurations, the validity of its nodes
and edges, its edges' polylines through their intermediate configurations, and the path's
per-frame body poses; the validity of each path frame (JSON); and for one roadmap node or
edge the viewer picks, what it is (JSON) and, for an edge, the robot's motion along it.
Layouts: ``vizmo.scene.layouts`` (and ``shared-schema/buffers.json``).

Buffers are answered with an ETag derived from the workspace's files, so a client
revalidates them with ``If-None-Match`` and gets 304 while nothing changed."""

from __future__ import annotations

import asyncio
import hashlib
import json
from collections.abc import Callable
from typing import Annotated, Any, Literal, TypeVar
from urllib.parse import urlencode

from fastapi import APIRouter, Depends, Query, Request, Response
from pydantic import BaseModel, Field

from vizmo.api import drafts
from vizmo.api import workspace_files as loaded
from vizmo.api.auth import ViewerDep
from vizmo.api.pictures import drawn
from vizmo.api.problems import ApiError, not_found
from vizmo.api.seeding import SCENE_FILE
from vizmo.api.services import Services, get_services
from vizmo.formats.registry import FileKind, kind_of
from vizmo.model import Environment, MultiBody, QuerySet, Roadmap
from vizmo.model import Path as RobotPath
from vizmo.render import (
    RenderJob,
    View,
    scene_job,
)
from vizmo.render.job import MAX_SIDE, Camera
from vizmo.scene import (
    MAX_FRAMES,
    PathValidity,
    RoadmapEdgeInfo,
    RoadmapIndex,
    RoadmapNodeInfo,
    check_path_robots,
    check_row,
    current_configurations,
    edge_info,
    edge_motion,
    encode_mesh,
    encode_roadmap_configs,
    node_info,
    obstacle_frames,
    path_buffer,
    path_validity,
    roadmap_buffer,
    roadmap_intermediates_buffer,
    roadmap_validity_buffer,
    robot_frames,
    scene_document,
)
from vizmo.scene.document import SceneDocument

router = APIRouter(prefix="/workspaces/{workspace_id}", tags=["scene"])
ServicesDep = Annotated[Services, Depends(get_services)]
BINARY: dict[int | str, dict[str, Any]] = {
    200: {"content": {"application/octet-stream": {}}},
    304: {"description": "unchanged"},
}
T = TypeVar("T")


class SceneFiles(BaseModel):
    env: str = Field(description="the environment (or problem) file")
    map: str | None = None
    path: str | None = None
    query: str | None = None


class Opened(BaseModel):
    """The files to show, as query parameters (all omitted: the workspace's saved scene)."""

    env: str | None = None
    map: str | None = None
    path: str | None = None
    query: str | None = None


OpenedDep = Annotated[Opened, Query()]


class SceneBuffers(BaseModel):
    """URLs of the binary buffers of the scene (GET them with the same credentials)."""

    meshes: dict[str, str] = Field(description="mesh key -> URL of its mesh buffer")
    roadmap: str | None = None
    roadmap_configs: str | None = None
    roadmap_validity: str | None = None
    roadmap_intermediates: str | None = Field(
        default=None, description="null when the roadmap has no intermediate configurations"
    )
    path: str | None = None


class SceneResponse(BaseModel):
    files: SceneFiles
    states: list[drafts.FileState] = Field(description="each file shown: revision, unsaved edits")
    version: str = Field(description="changes whenever a file of the scene changes")
    document: SceneDocument
    buffers: SceneBuffers


class _Scene:
    """The files a request names, loaded from a checkout of the workspace."""

    def __init__(self, services: Services, found: loaded.Checkout, files: SceneFiles) -> None:
        self.services, self.found, self.files = services, found, files
        self.env = drafts.environment(services, found, files.env)
        self.version = drafts.version(
            services, found, self.env, [files.env, files.map, files.path, files.query]
        )
        """The revisions and drafts of these files: what their buffers are made from."""

    def roadmap(self) -> Roadmap | None:
        name = self.files.map
        return None if name is None else drafts.roadmap(self.services, self.found, self.env, name)

    def path(self) -> RobotPath | None:
        name = self.files.path
        if name is None:
            return None
        return drafts.robot_path(self.services, self.found, self.env, name)

    def queries(self) -> QuerySet | None:
        name = self.files.query
        return None if name is None else drafts.queries(self.services, self.found, self.env, name)

    def cached(self, kind: str, build: Callable[[], T]) -> T:
        """What ``build`` makes of these files (a buffer's bytes, say), made once per
        revision of them."""
        key = ("scene", kind, self.version, *self.files.model_dump().values())
        return loaded.cached(self.services, key, build)

    def roadmap_index(self, roadmap: Roadmap) -> RoadmapIndex:
        """The index of the roadmap, made once per revision of it and its environment and
        shared by the scenes that show the same map."""
        files = [self.files.env, self.files.map]
        version = drafts.version(self.services, self.found, self.env, files)
        key = ("roadmap-index", version, self.env.path, self.files.map)
        return loaded.cached(self.services, key, lambda: RoadmapIndex.of(roadmap))


def _saved_selection(found: loaded.Checkout) -> SceneFiles:
    """What the workspace opens by default: its ``vizmo-scene.json``, else its first
    environment file."""
    if SCENE_FILE in found.heads:
        try:
            opened = json.loads(found.local(SCENE_FILE).read_text())["open"]
            return SceneFiles.model_validate(opened)
        except (ValueError, KeyError, TypeError) as error:
            raise ApiError(
                422, "format_error", f"{SCENE_FILE}: not a scene file ({error})", file=SCENE_FILE
            ) from None
    for path in sorted(found.heads):
        if kind_of(path) is FileKind.ENVIRONMENT:
            return SceneFiles(env=path)
    raise not_found("this workspace has no environment file to show")


def _selection(found: loaded.Checkout, opened: Opened) -> SceneFiles:
    if opened == Opened():
        return _saved_selection(found)
    env = opened.env if opened.env is not None else _saved_selection(found).env
    return SceneFiles(env=env, map=opened.map, path=opened.path, query=opened.query)


def _buffer_url(workspace_id: str, kind: str, files: SceneFiles, *names: str, **extra: str) -> str:
    """The URL of a buffer, naming only the files it is made from (so it is shared by the
    scenes that differ in the others)."""
    chosen = files.model_dump()
    params = {name: chosen[name] for name in names if chosen[name] is not None} | extra
    return f"/api/v1/workspaces/{workspace_id}/buffers/{kind}?{urlencode(params)}"


def _etag(scene: _Scene, kind: str) -> tuple[str, dict[str, str]]:
    """The ETag of what ``kind`` makes of the scene's files at their revisions, and the
    headers of a response that carries it."""
    names = json.dumps([kind, scene.version, scene.files.model_dump()], sort_keys=True)
    etag = '"' + hashlib.sha256(names.encode()).hexdigest()[:32] + '"'
    return etag, {"ETag": etag, "Cache-Control": "private, no-cache"}


def _binary(
    request: Request,
    scene: _Scene,
    kind: str,
    build: Callable[[], bytes],
    *,
    keep: bool = True,
    misfit: str = "these files",
) -> Response:
    """The buffer with an ETag of its files' revisions; ``keep``: cached once built (not for
    the many small ones, such as one edge's frames, which would push the parsed files out
    of the shared cache). A ``ValueError`` of ``build`` is a 422: ``misfit`` does not fit
    the environment."""
    etag, headers = _etag(scene, kind)
    if request.headers.get("if-none-match") == etag:
        return Response(status_code=304, headers=headers)
    try:
        data = scene.cached(kind, build) if keep else build()
    except ValueError as error:
        raise ApiError(422, "invalid", f"{misfit} does not fit the environment: {error}") from None
    return Response(data, media_type="application/octet-stream", headers=headers)


def _load(services: Services, workspace_id: str, opened: Opened) -> _Scene:
    found = loaded.checkout(services, workspace_id)
    return _Scene(services, found, _selection(found, opened))


@router.get("/scene", summary="The scene document: ?env=&map=&path=&query= or the saved scene")
def get_scene(access: ViewerDep, services: ServicesDep, opened: OpenedDep) -> SceneResponse:
    scene = _load(services, access.workspace.id, opened)
    roadmap, robot_path, queries = scene.roadmap(), scene.path(), scene.queries()

    def build() -> SceneDocument:
        try:
            return scene_document(
                scene.env.environment, queries=queries, roadmap=roadmap, path=robot_path
            )
        except (ValueError, KeyError) as error:
            raise ApiError(422, "invalid", f"these files do not fit together: {error}") from None

    # A million-edge roadmap takes a second to summarize (components, path nodes): once per
    # revision of the files.
    document = scene.cached("document", build)
    ws, files = access.workspace.id, scene.files
    buffers = SceneBuffers(
        meshes={m.key: _buffer_url(ws, "mesh", files, "env", key=m.key) for m in document.meshes},
        roadmap=None if roadmap is None else _buffer_url(ws, "roadmap", files, "env", "map"),
        roadmap_configs=None
        if roadmap is None
        else _buffer_url(ws, "roadmap-configs", files, "env", "map"),
        roadmap_validity=None
        if roadmap is None
        else _buffer_url(ws, "roadmap-validity", files, "env", "map"),
        roadmap_intermediates=None
        if roadmap is None or len(roadmap.intermediates) == 0
        else _buffer_url(ws, "roadmap-intermediates", files, "env", "map"),
        path=None
        if robot_path is None
        else _buffer_url(ws, "path", files, "env", "map", "path", "query"),
    )
    shown = [p for p in files.model_dump().values() if p is not None]
    return SceneResponse(
        files=files,
        states=drafts.file_states(services, ws, shown),
        version=scene.version,
        document=document,
        buffers=buffers,
    )


@router.get(
    "/scene/environment",
    summary="The environment's model (?env=), with its unsaved edits: what edits start from",
)
def get_environment(access: ViewerDep, services: ServicesDep, opened: OpenedDep) -> Environment:
    _required(opened, "env")
    return _load(services, access.workspace.id, Opened(env=opened.env)).env.environment


def _scene_path(services: Services, workspace_id: str, opened: Opened) -> tuple[_Scene, RobotPath]:
    """The environment and the path a path route names (``?env=&path=``, both required)."""
    _required(opened, "env", "path")
    scene = _load(services, workspace_id, Opened(env=opened.env, path=opened.path))
    path = scene.path()
    assert path is not None
    return scene, path


class PathFrame(BaseModel):
    frame: int
    frames: int = Field(description="frame count of the path")
    robot_frames: int = Field(
        description="how many frames the robots' configurations run to (what frame edits "
        "take); later frames hold their last, while obstacles' own frames go on"
    )
    configs: dict[int, list[float]] = Field(description="robot index -> its configuration")
    obstacles: dict[int, list[float]] = Field(
        description="moving obstacle index -> its configuration, for the obstacles the path moves"
    )
    node_ids: dict[int, int] | None = Field(
        description="robot index -> the roadmap node the frame stands on (-1: none)"
    )


@router.get(
    "/scene/path-frame",
    summary="The configurations of one path frame (?env=&path=&frame=), to edit it",
)
def path_frame(
    access: ViewerDep,
    services: ServicesDep,
    opened: OpenedDep,
    frame: Annotated[int, Query(ge=0)],
) -> PathFrame:
    scene, robot_path = _scene_path(services, access.workspace.id, opened)
    if robot_path.link_poses is not None:
        raise ApiError(422, "invalid", f"{opened.path} holds per-link poses, not configurations")
    if frame >= robot_path.frame_count:
        raise ApiError(422, "invalid", f"{opened.path} has {robot_path.frame_count} frames")
    environment = scene.env.environment
    try:
        check_path_robots(environment, robot_path)
    except ValueError as error:
        raise ApiError(422, "invalid", f"{opened.path}: {error}") from None
    ids = robot_path.node_ids
    held = {r: robot_frames(environment, robot_path, r) for r in robot_path.configs}
    return PathFrame(
        frame=frame,
        frames=robot_path.frame_count,
        robot_frames=max((len(c) for c in robot_path.configs.values()), default=0),
        configs={r: c[min(frame, len(c) - 1)].tolist() for r, c in held.items()},
        obstacles={k: c[frame].tolist() for k, c in obstacle_frames(robot_path).items()},
        node_ids=None
        if ids is None
        else {r: int(i[frame]) if frame < len(i) else -1 for r, i in ids.items()},
    )


class ObstaclePath(BaseModel):
    obstacle: int = Field(description="the moving obstacle's index among the obstacles")
    frames: int = Field(description="frame count of the whole path")
    configs: list[list[float]] = Field(
        description="the obstacle's own frames; none when the path leaves it at rest"
    )


@router.get(
    "/scene/obstacle-path",
    summary="A moving obstacle's own frames in a path (?env=&path=&obstacle=), to edit them",
)
def obstacle_path(
    access: ViewerDep,
    services: ServicesDep,
    opened: OpenedDep,
    obstacle: Annotated[int, Query(ge=0)],
) -> ObstaclePath:
    scene, motion = _scene_path(services, access.workspace.id, opened)
    obstacles = scene.env.environment.obstacles
    if obstacle >= len(obstacles) or not obstacles[obstacle].moving:
        raise ApiError(
            422, "invalid", f"{opened.env}: obstacle {obstacle} is not a moving obstacle"
        )
    configs = motion.obstacles.get(obstacle)
    return ObstaclePath(
        obstacle=obstacle,
        frames=motion.frame_count,
        configs=[] if configs is None else configs.tolist(),
    )


@router.get(
    "/snapshot",
    summary="A PNG of the scene (?env=&map=&path=&query= as /scene), drawn by the server's "
    "renderer; the same picture of the same files comes from a cache",
    response_class=Response,
    responses={200: {"content": {"image/png": {}}}, 304: {"description": "unchanged"}},
)
async def snapshot(
    request: Request,
    access: ViewerDep,
    services: ServicesDep,
    opened: OpenedDep,
    *,
    width: Annotated[int, Query(ge=1, le=MAX_SIDE)] = 1280,
    height: Annotated[int, Query(ge=1, le=MAX_SIDE)] = 720,
    camera: Annotated[Camera | None, Query(description="a preset view; none: the fit")] = None,
    frame: Annotated[int, Query(ge=0, description="the path frame shown")] = 0,
    roadmap: bool = True,
    ghosts: bool = True,
) -> Response:
    """Async, so that a request waiting for its picture holds no worker thread."""
    scene = await asyncio.to_thread(_load, services, access.workspace.id, opened)
    view = View(width, height, camera, frame, roadmap=roadmap, ghosts=ghosts)
    etag, headers = _etag(scene, f"snapshot {view}")
    if request.headers.get("if-none-match") == etag:
        return Response(status_code=304, headers=headers)
    png = services.pictures.get(etag)
    if png is None:

        def job() -> RenderJob:
            return scene_job(
                scene.env.environment,
                roadmap=scene.roadmap(),
                path=scene.path(),
                queries=scene.queries(),
                view=view,
            )

        try:
            made = await asyncio.to_thread(job)
        except ValueError as error:
            raise ApiError(422, "invalid", f"these files do not fit together: {error}") from None
        png = await drawn(services, made)
        services.pictures.put(etag, png)
    return Response(png, media_type="image/png", headers=headers)


def _required(opened: Opened, *names: str) -> None:
    missing = [name for name in names if getattr(opened, name) is None]
    if missing:
        raise ApiError(
            422, "invalid", "name the files: " + ", ".join(f"?{name}=..." for name in missing)
        )


def _roadmap_scene(
    services: Services, workspace_id: str, opened: Opened, *, others: bool = False
) -> tuple[_Scene, Roadmap]:
    """The scene of ``?env=&map=`` (with ``others``, also of the query and path named)."""
    _required(opened, "env", "map")
    chosen = opened if others else Opened(env=opened.env, map=opened.map)
    scene = _load(services, workspace_id, chosen)
    roadmap = scene.roadmap()
    assert roadmap is not None
    return scene, roadmap


ROADMAP = "the roadmap"
"""What does not fit when a roadmap buffer cannot be built (see ``_binary``)."""


def _picked(roadmap: Roadmap, index: RoadmapIndex, what: Literal["node", "edge"], row: int) -> None:
    try:
        check_row(roadmap, index, what, row)
    except ValueError as error:
        raise ApiError(422, "invalid", str(error)) from None


Row = Annotated[int, Query(description="the row of the node or edge (see the roadmap buffer)")]


@router.get(
    "/buffers/mesh", summary="A mesh's geometry (VZMS)", response_class=Response, responses=BINARY
)
def mesh_buffer(
    request: Request, access: ViewerDep, services: ServicesDep, opened: OpenedDep, key: str
) -> Response:
    _required(opened, "env")
    scene = _load(services, access.workspace.id, Opened(env=opened.env))
    mesh = scene.env.environment.meshes.get(key)
    if mesh is None:
        raise not_found(f"{opened.env} has no mesh {key!r}")
    return _binary(request, scene, f"mesh:{key}", lambda: encode_mesh(mesh))


@router.get(
    "/buffers/roadmap",
    summary="A roadmap's node positions, edges and components (VZRM)",
    response_class=Response,
    responses=BINARY,
)
def roadmap_positions_buffer(
    request: Request, access: ViewerDep, services: ServicesDep, opened: OpenedDep
) -> Response:
    scene, roadmap = _roadmap_scene(services, access.workspace.id, opened)
    environment = scene.env.environment

    return _binary(
        request, scene, "roadmap", lambda: roadmap_buffer(environment, roadmap), misfit=ROADMAP
    )


@router.get(
    "/buffers/roadmap-configs",
    summary="A roadmap's node configurations (VZRC)",
    response_class=Response,
    responses=BINARY,
)
def roadmap_configs_buffer(
    request: Request, access: ViewerDep, services: ServicesDep, opened: OpenedDep
) -> Response:
    scene, roadmap = _roadmap_scene(services, access.workspace.id, opened)
    return _binary(
        request, scene, "configs", lambda: encode_roadmap_configs(roadmap.configs, roadmap.ids)
    )


@router.get(
    "/buffers/roadmap-validity",
    summary="Validity of a roadmap's nodes and edges by the local planner (VZRV)",
    response_class=Response,
    responses=BINARY,
)
def roadmap_validity_of(
    request: Request, access: ViewerDep, services: ServicesDep, opened: OpenedDep
) -> Response:
    scene, roadmap = _roadmap_scene(services, access.workspace.id, opened)
    env = scene.env

    def build() -> bytes:
        with env.lock:
            return roadmap_validity_buffer(env.world, roadmap, scene.roadmap_index(roadmap))

    return _binary(request, scene, "roadmap-validity", build, misfit=ROADMAP)


@router.get(
    "/buffers/roadmap-intermediates",
    summary="A roadmap's edges as polylines through their intermediate configurations (VZRI)",
    response_class=Response,
    responses=BINARY,
)
def roadmap_intermediates_of(
    request: Request, access: ViewerDep, services: ServicesDep, opened: OpenedDep
) -> Response:
    scene, roadmap = _roadmap_scene(services, access.workspace.id, opened)
    environment = scene.env.environment

    def build() -> bytes:
        return roadmap_intermediates_buffer(environment, roadmap, scene.roadmap_index(roadmap))

    return _binary(request, scene, "roadmap-intermediates", build, misfit=ROADMAP)


@router.get(
    "/buffers/edge-frames",
    summary="The robot's motion along a roadmap edge by the local planner, through its "
    f"intermediate configurations (VZPF, at most {MAX_FRAMES} frames); other robots stand as "
    "in the scene",
    response_class=Response,
    responses=BINARY,
)
def edge_frames_buffer(
    request: Request, access: ViewerDep, services: ServicesDep, opened: OpenedDep, row: Row
) -> Response:
    scene, roadmap = _roadmap_scene(services, access.workspace.id, opened, others=True)
    index = scene.roadmap_index(roadmap)
    _picked(roadmap, index, "edge", row)
    env = scene.env

    def build() -> bytes:
        with env.lock:
            motion = edge_motion(env.world, roadmap, index, row)
        rest = current_configurations(
            env.environment, queries=scene.queries(), roadmap=roadmap, path=scene.path()
        )
        return path_buffer(env.environment, motion, rest=rest)

    return _binary(request, scene, f"edge-frames:{row}", build, keep=False)


@router.get(
    "/buffers/path",
    summary="A path's per-frame body poses (VZPF); robots it does not move stand as in the scene",
    response_class=Response,
    responses=BINARY,
)
def path_frames_buffer(
    request: Request, access: ViewerDep, services: ServicesDep, opened: OpenedDep
) -> Response:
    _required(opened, "env", "path")
    scene = _load(services, access.workspace.id, opened)
    robot_path = scene.path()
    assert robot_path is not None
    environment = scene.env.environment

    def build() -> bytes:
        rest = current_configurations(
            environment, queries=scene.queries(), roadmap=scene.roadmap(), path=robot_path
        )
        return path_buffer(environment, robot_path, rest=rest)

    return _binary(request, scene, "path", build, misfit="the path")


def _path_validity(scene: _Scene, env: loaded.LoadedEnvironment) -> PathValidity:
    robot_path = scene.path()
    assert robot_path is not None
    rest = current_configurations(
        env.environment, queries=scene.queries(), roadmap=scene.roadmap(), path=robot_path
    )
    try:
        with env.lock:
            return path_validity(env.world, robot_path, rest=rest)
    except ValueError as error:
        name = scene.files.path
        raise ApiError(422, "invalid", f"{name}: {error}", file=name) from None


@router.get(
    "/scene/path-validity",
    summary="Validity of each path frame, with the scene bodies in collision; robots the path "
    "does not move stand as in the scene",
)
def path_validity_of(access: ViewerDep, services: ServicesDep, opened: OpenedDep) -> PathValidity:
    _required(opened, "env", "path")
    scene = _load(services, access.workspace.id, opened)
    return scene.cached("path-validity", lambda: _path_validity(scene, scene.env))


class OverlaidPath(Opened):
    multibodies: dict[int, MultiBody] = Field(
        default_factory=dict,
        description="multibody index -> a multibody in place of the environment's (an "
        "obstacle being dragged), for this check only",
    )


@router.post(
    "/scene/path-validity",
    summary="Validity of each path frame with some multibodies put in place of the "
    "environment's (an obstacle being dragged)",
)
def overlaid_path_validity(
    body: OverlaidPath, access: ViewerDep, services: ServicesDep
) -> PathValidity:
    opened = Opened(env=body.env, map=body.map, path=body.path, query=body.query)
    _required(opened, "env", "path")
    scene = _load(services, access.workspace.id, opened)
    return _path_validity(scene, drafts.overlaid(scene.env, body.multibodies))


@router.get(
    "/scene/roadmap-node",
    summary="One roadmap node by its row: its id, configuration, component and neighbors",
)
def roadmap_node(
    access: ViewerDep, services: ServicesDep, opened: OpenedDep, row: Row
) -> RoadmapNodeInfo:
    scene, roadmap = _roadmap_scene(services, access.workspace.id, opened)
    index = scene.roadmap_index(roadmap)
    _picked(roadmap, index, "node", row)
    return node_info(roadmap, index, row)


@router.get(
    "/scene/roadmap-edge",
    summary="One roadmap edge by its row in the roadmap buffer: its nodes, weight, "
    "intermediates and how the file lists it",
)
def roadmap_edge(
    access: ViewerDep, services: ServicesDep, opened: OpenedDep, row: Row
) -> RoadmapEdgeInfo:
    scene, roadmap = _roadmap_scene(services, access.workspace.id, opened)
    index = scene.roadmap_index(roadmap)
    _picked(roadmap, index, "edge", row)
    return edge_info(roadmap, index, row)
