"""The authorization matrix: every route of the app, called by every kind of caller.

Anonymous callers get 401 (WebSocket: close 4401); someone who is not a member of the
workspace gets 404 (4404), exactly what a workspace that does not exist gets; a member
below the route's role gets 403; a member with the role gets the route's success status.
``ROUTES`` lists every route with the request that exercises it and the least it needs;
a route the app has and the table lacks fails ``test_every_route_is_in_the_table``.
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import httpx2
from fastapi.routing import APIRoute, APIWebSocketRoute, iter_route_contexts
from fastapi.testclient import TestClient

from tests import api_support
from tests.api_support import (
    API,
    Api,
    close_code,
    connect,
    error_of,
    password_of,
    receive,
    receive_until,
    scene_files,
    upload,
    zip_of,
)
from tests.samples_campus import CAMPUS_OSM
from vizmo.api.seeding import seed_campus
from vizmo.store.tables import Role

database_url = api_support.database_url
fast_passwords = api_support.fast_passwords
api = api_support.api

ANONYMOUS, OUTSIDER, ADMIN = "anonymous", "outsider", "admin"
VIEWER, EDITOR, OWNER = "viewer", "editor", "owner"
CALLERS = [ANONYMOUS, OUTSIDER, ADMIN, VIEWER, EDITOR, OWNER]
"""``admin`` is an administrator who is no member of the workspace: access to a workspace
is by membership alone."""
MEMBER_ROLES = {VIEWER: Role.VIEWER, EDITOR: Role.EDITOR, OWNER: Role.OWNER}
PUBLIC, USER, ADMIN_ONLY = "public", "user", "admin only"
FILE = "folder/doc.txt"
MISSING = "0123456789abcdef"
"""A workspace id that does not exist."""
ENV = "scene/narrow.env"
CAMPUS = "Demo campus"
"""The demo campus (private: its routes need a login)."""
ROUTE = {"campus": CAMPUS, "start": "library", "goal": "stadium", "modes": ["walk"]}
SCENE = {
    "env": ENV,
    "map": "scene/narrow.map",
    "path": "scene/narrow.path",
    "query": "scene/narrow.query",
}
START = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
"""A configuration of the narrow scene's robot."""
WS = "WS"
"""The method of the WebSocket route in the table."""

_unique = itertools.count(1)


@dataclass(frozen=True)
class Target:
    """What one call works on: a workspace (with ``FILE`` at revision 1, the editor and the
    viewer as members), for ``caller``."""

    world: World
    workspace: str
    caller: str

    @property
    def base(self) -> str:
        return f"{API}/workspaces/{self.workspace}"


Maker = Callable[[TestClient, Target], httpx2.Response]


@dataclass(frozen=True)
class Route:
    method: str
    path: str
    minimum: str | Role
    """PUBLIC, USER (any logged-in caller), ADMIN_ONLY or the least workspace role."""
    success: int
    make: Maker | None
    mutates: bool = False
    """Whether an allowed call changes the workspace (it then gets a fresh one)."""


class World:
    """Users of every kind, their API tokens, and a workspace for the calls that are refused
    (which must leave it as it was)."""

    def __init__(self, api: Api) -> None:
        self.api = api
        for name in (OUTSIDER, VIEWER, EDITOR, OWNER, ADMIN):
            api.token(name)
        api.create_user("bystander")
        self.spare_user = api.create_user("spare")["id"]
        spare = api.admin.post(f"{API}/auth/tokens", json={"name": "spare"})
        assert spare.status_code == 201, spare.text
        self.admin_token_id: int = spare.json()["id"]
        self.shared = self.workspace(scene=True)
        assert seed_campus(api.app.state.services)

    def client(self, caller: str) -> TestClient:
        """A new client (a fresh cookie jar) for the caller."""
        return self.api.anonymous() if caller == ANONYMOUS else self.api.token_client(caller)

    def workspace(self, *, scene: bool = False) -> str:
        """A new workspace; with ``scene``, the files the scene and compute routes read."""
        owner = self.client(OWNER)
        workspace = self.api.create_workspace(owner)
        files = {FILE: b"first", "other.txt": b"other"}
        if scene:
            files |= {f"scene/{name}": content for name, content in scene_files().items()}
        response = upload(owner, workspace, files)
        assert response.status_code == 201, response.text
        self.api.add_member(owner, workspace, EDITOR, "editor")
        self.api.add_member(owner, workspace, VIEWER, "viewer")
        return workspace

    def state(self, workspace: str) -> list[Any]:
        """What the owner sees of a workspace: itself, members, files, history, events."""
        owner = self.client(OWNER)
        base = f"{API}/workspaces/{workspace}"
        found = []
        for path in ("", "/members", "/files", f"/history/{FILE}", "/events"):
            response = owner.get(base + path)
            assert response.status_code == 200, response.text
            found.append(response.json())
        return found


def _own_token(client: TestClient, target: Target) -> httpx2.Response:
    created = client.post(f"{API}/auth/tokens", json={"name": "to revoke"})
    token = created.json()["id"] if created.status_code == 201 else target.world.admin_token_id
    response: httpx2.Response = client.delete(f"{API}/auth/tokens/{token}")
    return response


def _same_password(client: TestClient, target: Target) -> httpx2.Response:
    password = password_of(target.caller)
    response: httpx2.Response = client.put(
        f"{API}/auth/password", json={"old_password": password, "new_password": password}
    )
    return response


def _import(client: TestClient, _target: Target) -> httpx2.Response:
    archive = zip_of({"a.txt": b"a", "b/c.txt": b"c"})
    response: httpx2.Response = client.post(
        f"{API}/workspaces/import",
        files={"file": ("export.zip", archive, "application/zip")},
        data={"name": "imported"},
    )
    return response


ACCOUNT_ROUTES = [
    Route("GET", f"{API}/health", PUBLIC, 200, lambda c, t: c.get(f"{API}/health")),
    Route(
        "POST",
        f"{API}/auth/login",
        PUBLIC,
        200,
        lambda c, t: c.post(
            f"{API}/auth/login",
            json={"username": OUTSIDER, "password": password_of(OUTSIDER)},
        ),
    ),
    Route("POST", f"{API}/auth/logout", USER, 204, lambda c, t: c.post(f"{API}/auth/logout")),
    Route("GET", f"{API}/auth/me", USER, 200, lambda c, t: c.get(f"{API}/auth/me")),
    Route("PUT", f"{API}/auth/password", USER, 204, _same_password),
    Route("GET", f"{API}/auth/tokens", USER, 200, lambda c, t: c.get(f"{API}/auth/tokens")),
    Route(
        "POST",
        f"{API}/auth/tokens",
        USER,
        201,
        lambda c, t: c.post(f"{API}/auth/tokens", json={"name": "another"}),
    ),
    Route("DELETE", f"{API}/auth/tokens/{{token_id}}", USER, 204, _own_token),
    Route("GET", f"{API}/users", ADMIN_ONLY, 200, lambda c, t: c.get(f"{API}/users")),
    Route(
        "POST",
        f"{API}/users",
        ADMIN_ONLY,
        201,
        lambda c, t: c.post(
            f"{API}/users",
            json={"username": f"created-{next(_unique)}", "password": "long enough"},
        ),
    ),
    Route(
        "PATCH",
        f"{API}/users/{{user_id}}",
        ADMIN_ONLY,
        200,
        lambda c, t: c.patch(f"{API}/users/{t.world.spare_user}", json={"disabled": False}),
    ),
    Route("GET", f"{API}/workspaces", USER, 200, lambda c, t: c.get(f"{API}/workspaces")),
    Route(
        "POST",
        f"{API}/workspaces",
        USER,
        201,
        lambda c, t: c.post(f"{API}/workspaces", json={"name": "mine"}),
    ),
    Route("POST", f"{API}/workspaces/import", USER, 201, _import),
    Route("GET", f"{API}/planners", USER, 200, lambda c, t: c.get(f"{API}/planners")),
    Route(
        "GET",
        f"{API}/navigator/campuses",
        PUBLIC,
        200,
        lambda c, t: c.get(f"{API}/navigator/campuses"),
    ),
    Route(
        "GET",
        f"{API}/navigator/campuses/{{name}}",
        USER,
        200,
        lambda c, t: c.get(f"{API}/navigator/campuses/{CAMPUS}"),
    ),
    Route(
        "GET",
        f"{API}/navigator/campuses/{{name}}/places",
        USER,
        200,
        lambda c, t: c.get(f"{API}/navigator/campuses/{CAMPUS}/places", params={"q": "lib"}),
    ),
    Route(
        "PUT",
        f"{API}/navigator/campuses/{{name}}/public",
        ADMIN_ONLY,
        200,
        lambda c, t: c.put(f"{API}/navigator/campuses/{CAMPUS}/public", json={"public": False}),
    ),
    Route(
        "PUT",
        f"{API}/navigator/campuses/{{name}}",
        ADMIN_ONLY,
        200,
        lambda c, t: c.put(f"{API}/navigator/campuses/Imported", content=CAMPUS_OSM.encode()),
    ),
    Route(
        "POST",
        f"{API}/navigator/routes",
        USER,
        200,
        lambda c, t: c.post(f"{API}/navigator/routes", json=ROUTE),
    ),
    Route(
        "POST",
        f"{API}/navigator/routes/image",
        USER,
        200,
        lambda c, t: c.post(
            f"{API}/navigator/routes/image", json={**ROUTE, "width": 64, "height": 48}
        ),
    ),
    Route(
        "POST",
        f"{API}/navigator/routes/movie",
        USER,
        200,
        lambda c, t: c.post(
            f"{API}/navigator/routes/movie",
            json={**ROUTE, "width": 64, "height": 48, "fps": 4, "seconds": 1},
        ),
    ),
]


def _compute(kind: str, body: dict[str, Any]) -> Maker:
    return lambda c, t: c.post(f"{t.base}/compute/{kind}", json=body)


W = f"{API}/workspaces/{{workspace_id}}"
WORKSPACE_ROUTES = [
    Route("GET", W, Role.VIEWER, 200, lambda c, t: c.get(t.base)),
    Route(
        "PATCH",
        W,
        Role.OWNER,
        200,
        lambda c, t: c.patch(t.base, json={"name": "renamed", "description": "new"}),
        mutates=True,
    ),
    Route("DELETE", W, Role.OWNER, 204, lambda c, t: c.delete(t.base), mutates=True),
    Route("GET", f"{W}/members", Role.VIEWER, 200, lambda c, t: c.get(f"{t.base}/members")),
    Route(
        "PUT",
        f"{W}/members/{{username}}",
        Role.OWNER,
        200,
        lambda c, t: c.put(f"{t.base}/members/bystander", json={"role": "editor"}),
        mutates=True,
    ),
    Route(
        "DELETE",
        f"{W}/members/{{username}}",
        Role.OWNER,
        204,
        lambda c, t: c.delete(f"{t.base}/members/{VIEWER}"),
        mutates=True,
    ),
    Route("GET", f"{W}/export", Role.VIEWER, 200, lambda c, t: c.get(f"{t.base}/export")),
    Route("GET", f"{W}/files", Role.VIEWER, 200, lambda c, t: c.get(f"{t.base}/files")),
    Route(
        "POST",
        f"{W}/files",
        Role.EDITOR,
        201,
        lambda c, t: upload(c, t.workspace, {"new/upload.txt": b"new"}),
        mutates=True,
    ),
    Route(
        "GET",
        f"{W}/files/{{path:path}}",
        Role.VIEWER,
        200,
        lambda c, t: c.get(f"{t.base}/files/{FILE}"),
    ),
    Route(
        "PUT",
        f"{W}/files/{{path:path}}",
        Role.EDITOR,
        200,
        lambda c, t: c.put(
            f"{t.base}/files/{FILE}", content=b"second", headers={"If-Match": '"1"'}
        ),
        mutates=True,
    ),
    Route(
        "DELETE",
        f"{W}/files/{{path:path}}",
        Role.EDITOR,
        200,
        lambda c, t: c.delete(f"{t.base}/files/{FILE}"),
        mutates=True,
    ),
    Route(
        "GET",
        f"{W}/history/{{path:path}}",
        Role.VIEWER,
        200,
        lambda c, t: c.get(f"{t.base}/history/{FILE}"),
    ),
    Route(
        "POST",
        f"{W}/restore/{{path:path}}",
        Role.EDITOR,
        200,
        lambda c, t: c.post(f"{t.base}/restore/{FILE}", json={"revision": 1}),
        mutates=True,
    ),
    Route("GET", f"{W}/events", Role.VIEWER, 200, lambda c, t: c.get(f"{t.base}/events")),
    Route(
        "GET", f"{W}/scene", Role.VIEWER, 200, lambda c, t: c.get(f"{t.base}/scene", params=SCENE)
    ),
    Route(
        "GET",
        f"{W}/buffers/mesh",
        Role.VIEWER,
        200,
        lambda c, t: c.get(f"{t.base}/buffers/mesh", params={"env": ENV, "key": "plate.g"}),
    ),
    Route(
        "GET",
        f"{W}/buffers/roadmap",
        Role.VIEWER,
        200,
        lambda c, t: c.get(f"{t.base}/buffers/roadmap", params=SCENE),
    ),
    Route(
        "GET",
        f"{W}/buffers/roadmap-configs",
        Role.VIEWER,
        200,
        lambda c, t: c.get(f"{t.base}/buffers/roadmap-configs", params=SCENE),
    ),
    Route(
        "GET",
        f"{W}/buffers/path",
        Role.VIEWER,
        200,
        lambda c, t: c.get(f"{t.base}/buffers/path", params=SCENE),
    ),
    Route(
        "GET",
        f"{W}/buffers/roadmap-validity",
        Role.VIEWER,
        200,
        lambda c, t: c.get(f"{t.base}/buffers/roadmap-validity", params=SCENE),
    ),
    Route(
        "GET",
        f"{W}/scene/path-validity",
        Role.VIEWER,
        200,
        lambda c, t: c.get(f"{t.base}/scene/path-validity", params=SCENE),
    ),
    Route(
        "GET",
        f"{W}/buffers/roadmap-intermediates",
        Role.VIEWER,
        200,
        lambda c, t: c.get(f"{t.base}/buffers/roadmap-intermediates", params=SCENE),
    ),
    Route(
        "GET",
        f"{W}/buffers/edge-frames",
        Role.VIEWER,
        200,
        lambda c, t: c.get(f"{t.base}/buffers/edge-frames", params={**SCENE, "row": 0}),
    ),
    Route(
        "GET",
        f"{W}/scene/roadmap-node",
        Role.VIEWER,
        200,
        lambda c, t: c.get(f"{t.base}/scene/roadmap-node", params={**SCENE, "row": 1}),
    ),
    Route(
        "GET",
        f"{W}/scene/roadmap-edge",
        Role.VIEWER,
        200,
        lambda c, t: c.get(f"{t.base}/scene/roadmap-edge", params={**SCENE, "row": 0}),
    ),
    *(
        Route(
            "POST",
            f"{W}/compute/{kind}",
            Role.VIEWER,
            200,
            _compute(kind, body),
        )
        for kind, body in [
            ("kinematics", {"env": ENV, "robots": {"0": [START]}}),
            ("collision", {"env": ENV, "robots": {"0": [START]}}),
            ("clearance", {"env": ENV, "robots": {"0": [START]}}),
            ("edges", {"env": ENV, "starts": {"0": [START]}, "goals": {"0": [START]}}),
        ]
    ),
]

QUERY = SCENE["query"]
EDIT = {"id": "e1", "env": ENV, "file": QUERY, "edit": {"op": "remove_query", "index": 0}}
"""An edit of the scene's query file (a draft of it)."""


def _scene_in(target: Target) -> None:
    """The scene's files in a fresh workspace (the shared one has them already)."""
    if _fresh(target):
        scene = {f"scene/{name}": content for name, content in scene_files().items()}
        assert upload(target.world.client(OWNER), target.workspace, scene).status_code == 201


def _with_scene(call: Maker) -> Maker:
    def made(client: TestClient, target: Target) -> httpx2.Response:
        _scene_in(target)
        return call(client, target)

    return made


def _discard(client: TestClient, target: Target) -> httpx2.Response:
    _scene_in(target)
    if _fresh(target):  # an allowed call: there is a draft to discard
        made = target.world.client(OWNER).post(f"{target.base}/edits", json=EDIT)
        assert made.status_code == 200, made.text
    response: httpx2.Response = client.post(f"{target.base}/edits/discard", params={"path": QUERY})
    return response


EDIT_ROUTES = [
    Route(
        "GET",
        f"{W}/scene/path-frame",
        Role.VIEWER,
        200,
        lambda c, t: c.get(f"{t.base}/scene/path-frame", params={**SCENE, "frame": 0}),
    ),
    Route(
        "GET",
        f"{W}/snapshot",
        Role.VIEWER,
        200,
        lambda c, t: c.get(f"{t.base}/snapshot", params={**SCENE, "width": 64, "height": 48}),
    ),
    Route(
        "GET",
        f"{W}/scene/obstacle-path",
        Role.VIEWER,
        422,
        lambda c, t: c.get(f"{t.base}/scene/obstacle-path", params={**SCENE, "obstacle": 0}),
    ),
    Route(
        "GET",
        f"{W}/scene/environment",
        Role.VIEWER,
        200,
        lambda c, t: c.get(f"{t.base}/scene/environment", params={"env": ENV}),
    ),
    Route(
        "POST",
        f"{W}/scene/path-validity",
        Role.VIEWER,
        200,
        lambda c, t: c.post(f"{t.base}/scene/path-validity", json=SCENE),
    ),
    Route(
        "POST",
        f"{W}/check-text",
        Role.VIEWER,
        200,
        lambda c, t: c.post(
            f"{t.base}/check-text", json={"path": QUERY, "text": "0 0 0 0 0 0 0\n", "env": ENV}
        ),
    ),
    Route(
        "GET",
        f"{W}/edits",
        Role.VIEWER,
        200,
        lambda c, t: c.get(f"{t.base}/edits", params={"path": QUERY}),
    ),
    Route(
        "POST",
        f"{W}/edits",
        Role.EDITOR,
        200,
        _with_scene(lambda c, t: c.post(f"{t.base}/edits", json=EDIT)),
        mutates=True,
    ),
    Route(
        "POST",
        f"{W}/edits/save",
        Role.EDITOR,
        200,
        _with_scene(
            lambda c, t: c.post(
                f"{t.base}/edits/save", json={"path": QUERY, "env": ENV, "revision": 1}
            )
        ),
        mutates=True,
    ),
    Route("POST", f"{W}/edits/discard", Role.EDITOR, 204, _discard, mutates=True),
]
"""The mutating ones get a workspace of their own for each allowed call, with the scene."""
WORKSPACE_ROUTES += EDIT_ROUTES

JOB = {
    "env": ENV,
    "query": SCENE["query"],
    "request": {"planner": "RRTConnect", "time_limit": 0.3, "seed": 7},
}
"""A short job on the scene (the narrow plates)."""
BENCHMARK = {
    "env": ENV,
    "query": SCENE["query"],
    "runs": [{"planner": "RRTConnect", "time_limit": 0.3}],
    "seeds": [1],
}
"""A benchmark of one short run on the scene."""
NO_JOB = "00000000deadbeef"
"""A job id for the calls that are refused before any job is looked up."""


def _fresh(target: Target) -> bool:
    """Whether the call works on a new workspace of its own (one that an allowed call of a
    mutating route gets), which holds no scene until a job maker uploads it."""
    return target.workspace not in (target.world.shared, MISSING)


def _job(target: Target, **request: object) -> str:
    """A job of the owner in the target's workspace (NO_JOB where only refusals come)."""
    if not _fresh(target):
        return NO_JOB
    owner = target.world.client(OWNER)
    scene = {f"scene/{name}": content for name, content in scene_files().items()}
    assert upload(owner, target.workspace, scene).status_code == 201
    body = {**JOB, "request": {**JOB["request"], **request}}  # type: ignore[dict-item]
    created = owner.post(f"{target.base}/jobs", json=body)
    assert created.status_code == 201, created.text
    job: str = created.json()["id"]
    return job


def _stop(target: Target, job: str) -> None:
    """Cancel a job the call no longer needs (saves the CPU for the other calls)."""
    if job != NO_JOB:
        target.world.client(OWNER).post(f"{target.base}/jobs/{job}/cancel")


def _starting(
    route: str, body: Mapping[str, object]
) -> Callable[[TestClient, Target], httpx2.Response]:
    """The call that starts a job by POST to ``route`` (then cancels it)."""

    def start(client: TestClient, target: Target) -> httpx2.Response:
        if _fresh(target):
            scene = {f"scene/{name}": content for name, content in scene_files().items()}
            assert upload(target.world.client(OWNER), target.workspace, scene).status_code == 201
        response: httpx2.Response = client.post(f"{target.base}/{route}", json=body)
        if response.status_code == 201:
            _stop(target, response.json()["id"])
        return response

    return start


def _get_job(client: TestClient, target: Target) -> httpx2.Response:
    job = _job(target)
    response: httpx2.Response = client.get(f"{target.base}/jobs/{job}")
    _stop(target, job)
    return response


def _cancel_job(client: TestClient, target: Target) -> httpx2.Response:
    job = _job(target, time_limit=30.0)
    response: httpx2.Response = client.post(f"{target.base}/jobs/{job}/cancel")
    return response


def _job_roadmap(client: TestClient, target: Target) -> httpx2.Response:
    job = _job(target)
    if job != NO_JOB:
        owner = target.world.client(OWNER)
        for _ in range(400):  # until it has ended: then its final roadmap is there
            if owner.get(f"{target.base}/jobs/{job}").json()["finished_at"] is not None:
                break
            time.sleep(0.05)
    response: httpx2.Response = client.get(f"{target.base}/jobs/{job}/roadmap")
    return response


JOB_ROUTES = [
    Route("POST", f"{W}/jobs", Role.EDITOR, 201, _starting("jobs", JOB), mutates=True),
    Route(
        "POST",
        f"{W}/benchmarks",
        Role.EDITOR,
        201,
        _starting("benchmarks", BENCHMARK),
        mutates=True,
    ),
    Route("GET", f"{W}/jobs", Role.VIEWER, 200, lambda c, t: c.get(f"{t.base}/jobs")),
    Route("GET", f"{W}/jobs/{{job_id}}", Role.VIEWER, 200, _get_job, mutates=True),
    Route("POST", f"{W}/jobs/{{job_id}}/cancel", Role.EDITOR, 200, _cancel_job, mutates=True),
    Route("GET", f"{W}/jobs/{{job_id}}/roadmap", Role.VIEWER, 200, _job_roadmap, mutates=True),
]
"""The "mutating" job routes get a workspace of their own for each allowed call: there the
job is made first (a call that is refused never reaches a job)."""
WORKSPACE_ROUTES += JOB_ROUTES

SOCKET_ROUTES = [Route(WS, "/ws/workspaces/{workspace_id}", Role.VIEWER, 0, None)]
ROUTES = ACCOUNT_ROUTES + WORKSPACE_ROUTES + SOCKET_ROUTES


def expected(route: Route, caller: str) -> int:
    if route.minimum == PUBLIC:
        return route.success
    if caller == ANONYMOUS:
        return 401
    if route.minimum == USER:
        return route.success
    if route.minimum == ADMIN_ONLY:
        return route.success if caller == ADMIN else 403
    assert isinstance(route.minimum, Role)
    role = MEMBER_ROLES.get(caller)
    if role is None:
        return 404
    return route.success if role.rank >= route.minimum.rank else 403


REFUSALS = {401: "not_authenticated", 403: "forbidden", 404: "not_found"}


def check_calls(world: World, routes: list[Route]) -> list[str]:
    """Every route, called by every caller; the problems found."""
    problems = []
    for route in routes:
        assert route.make is not None
        outsider_body = None
        for caller in CALLERS:
            want = expected(route, caller)
            fresh = route.mutates and want == route.success
            target = Target(world, world.workspace() if fresh else world.shared, caller)
            response = route.make(world.client(caller), target)
            where = f"{route.method} {route.path} as {caller}"
            if response.status_code != want:
                problems.append(
                    f"{where}: {response.status_code}, expected {want}: {response.text}"
                )
            elif want in REFUSALS:
                body = error_of(response, want)
                if body["error"] != REFUSALS[want]:
                    problems.append(
                        f"{where}: error {body['error']!r}, expected {REFUSALS[want]!r}"
                    )
                if caller == OUTSIDER:
                    outsider_body = body
        if isinstance(route.minimum, Role):
            missing = route.make(world.client(OWNER), Target(world, MISSING, OWNER))
            where = f"{route.method} {route.path} for a missing workspace"
            if missing.status_code != 404:
                problems.append(f"{where}: {missing.status_code}, expected 404")
            elif error_of(missing, 404) != outsider_body:
                problems.append(
                    f"{where}: {missing.json()} differs from a non-member's {outsider_body}"
                )
    return problems


def test_account_routes(api: Api) -> None:
    world = World(api)
    before = world.state(world.shared)
    problems = check_calls(world, ACCOUNT_ROUTES)
    assert not problems, "\n".join(problems)
    users = [user["username"] for user in api.admin.get(f"{API}/users").json()]
    assert len([name for name in users if name.startswith("created-")]) == 1, users
    assert world.state(world.shared) == before


def test_workspace_routes(api: Api) -> None:
    world = World(api)
    before = world.state(world.shared)
    problems = check_calls(world, WORKSPACE_ROUTES)
    assert not problems, "\n".join(problems)
    assert world.state(world.shared) == before, "a refused call changed the workspace"


def test_websocket_route(api: Api) -> None:
    world = World(api)
    url = f"/ws/workspaces/{world.shared}"
    assert close_code(world.client(ANONYMOUS), url) == 4401
    assert close_code(world.client(OUTSIDER), url) == 4404
    assert close_code(world.client(ADMIN), url) == 4404
    assert close_code(world.client(OWNER), f"/ws/workspaces/{MISSING}") == 4404
    for caller, role in MEMBER_ROLES.items():
        with connect(world.client(caller), url) as socket:
            hello = receive(socket)
            assert hello["type"] == "hello" and hello["role"] == role.value, hello
            request = {**EDIT, "id": caller, "edit": {"op": "set_boundary", "boundary": None}}
            socket.send_json({"type": "scene_edit", "edit": {**request, "file": ENV}})
            if role == Role.VIEWER:
                error, _ = receive_until(socket, lambda m: m["type"] == "error")
                assert error["error"] == "forbidden", error
                socket.send_json({"type": "ping"})
                receive_until(socket, lambda m: m["type"] == "pong")
            else:
                event, skipped = receive_until(
                    socket, lambda m: m["type"] == "event" and m["kind"] == "scene_edit"
                )
                assert event["payload"]["id"] == caller
                assert event["payload"]["connection"] == hello["connection"]
                assert event["actor"] == caller
                assert all(m["type"] == "event" for m in skipped), skipped
    events = world.client(OWNER).get(f"{API}/workspaces/{world.shared}/events").json()
    edits = [event["actor"] for event in events if event["type"] == "scene_edit"]
    assert edits == [EDITOR, OWNER], "the viewer's edit must not be stored"


def test_every_route_is_in_the_table(tmp_path: Any) -> None:
    """A new route fails here until it is in ``ROUTES`` (with who may call it)."""
    app = api_support.make_app(tmp_path, None)
    served = set()
    for context in iter_route_contexts(app.routes):
        route = context.original_route
        if isinstance(route, APIWebSocketRoute):
            served.add((WS, context.path))
        elif isinstance(route, APIRoute):
            served.update((method, context.path) for method in route.methods or ())
    table = {(route.method, route.path) for route in ROUTES}
    assert len(table) == len(ROUTES), "a route is in the table twice"
    assert not served - table, f"routes missing from the authorization table: {served - table}"
    assert not table - served, f"routes in the table the app does not have: {table - served}"
