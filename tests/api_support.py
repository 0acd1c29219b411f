"""Helpers for the API tests: an app on SQLite or PostgreSQL, and clients for its users.

Test modules take the fixtures by assigning them (``api = api_support.api``), so that
pytest finds them and ruff sees no unused import.
"""

from __future__ import annotations

import functools
import io
import itertools
import sys
import tempfile
import threading
import zipfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from types import TracebackType
from typing import Any, Self, TypeVar

import httpx2
import numpy as np
import pytest
from argon2 import PasswordHasher
from fastapi import FastAPI
from fastapi.testclient import TestClient
from starlette.testclient import WebSocketTestSession
from starlette.websockets import WebSocketDisconnect

from vizmo.api.app import create_app
from vizmo.api.settings import Settings
from vizmo.demo.scenes import crossing, narrow, write_demo
from vizmo.formats import path as path_format
from vizmo.formats import roadmap as roadmap_format
from vizmo.model import Path as RobotPath
from vizmo.model import Roadmap
from vizmo.store import accounts

API = "/api/v1"
ADMIN_PASSWORD = "admin-password-1"
DATABASES = ["sqlite", "postgresql"]
ERROR_KEYS = {"error", "message", "file", "line", "detail"}
RECEIVE_TIMEOUT = 5.0
"""Seconds a WebSocket receive may take before the test fails (events arrive within ~1 s)."""

T = TypeVar("T")


def make_app(tmp_path: Path, database_url: str | None, **settings: Any) -> FastAPI:
    """The app with its data in ``tmp_path``, on SQLite there (None) or on ``database_url``."""
    return create_app(
        Settings(
            data=tmp_path,
            database_url=database_url or "",
            admin_password=ADMIN_PASSWORD,
            seed_demos=False,
            **settings,
        )
    )


def password_of(username: str) -> str:
    """The password the helpers give a user they create."""
    return ADMIN_PASSWORD if username == "admin" else f"{username}-secret-pw"


def error_of(response: httpx2.Response, status: int) -> dict[str, Any]:
    """The JSON error body of a response that must have ``status``; checks its shape."""
    assert response.status_code == status, (response.status_code, response.text)
    assert response.headers["content-type"].startswith("application/json"), response.headers
    found: dict[str, Any] = response.json()
    assert set(found) == ERROR_KEYS, found
    assert isinstance(found["error"], str) and found["error"], found
    assert isinstance(found["message"], str) and found["message"], found
    return found


@functools.cache
def scene_files() -> dict[str, bytes]:
    """A small scene (the narrow demo's environment and query, a two-node roadmap and a
    two-frame path) as file name -> content; the roadmap names ``narrow.env``."""
    demo = narrow()
    start, goal = demo.queries.queries[0].waypoints[0]
    with tempfile.TemporaryDirectory() as folder:
        written = write_demo(demo, Path(folder))
        target = written[0].parent
        roadmap = Roadmap.from_arrays(
            np.array([0, 1]),
            np.array([start, goal]),
            np.array([[0, 1], [1, 0]]),
            env_file="narrow.env",
        )
        roadmap_format.write(roadmap, target / "narrow.map", demo.environment)
        motion = RobotPath(configs={0: np.array([start, goal])})
        path_format.write(motion, target / "narrow.path", demo.environment)
        return {path.name: path.read_bytes() for path in sorted(target.iterdir())}


@functools.cache
def crossing_files() -> dict[str, bytes]:
    """The crossing demo (a door, obstacle 2, sliding across a corridor along its own path in
    ``crossing.path``) as file name -> content."""
    with tempfile.TemporaryDirectory() as folder:
        target = write_demo(crossing(), Path(folder))[0].parent
        return {path.name: path.read_bytes() for path in sorted(target.iterdir())}


def zip_of(entries: dict[str, bytes]) -> bytes:
    out = io.BytesIO()
    with zipfile.ZipFile(out, "w", compression=zipfile.ZIP_DEFLATED) as archive:
        for name, content in entries.items():
            archive.writestr(name, content)
    return out.getvalue()


class Api:
    """One app with its lifespan running (migrations, the admin) for as long as it is
    entered, and clients for its users: each from :meth:`login` or :meth:`token_client` has
    its own cookie jar."""

    def __init__(self, app: FastAPI) -> None:
        self.app = app
        self.client = TestClient(app)
        self._tokens: dict[str, str] = {}
        self._names = itertools.count(1)

    def __enter__(self) -> Self:
        self.client.__enter__()
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        error: BaseException | None,
        trace: TracebackType | None,
    ) -> None:
        self.client.__exit__(kind, error, trace)

    def anonymous(self) -> TestClient:
        """A client with no credentials and an empty cookie jar."""
        return TestClient(self.app)

    def login(self, username: str, password: str | None = None) -> TestClient:
        """A client logged in with a session cookie; unsafe requests send the CSRF token."""
        client = TestClient(self.app)
        response = client.post(
            f"{API}/auth/login",
            json={"username": username, "password": password or password_of(username)},
        )
        assert response.status_code == 200, response.text
        client.headers["X-CSRF-Token"] = response.json()["csrf"]
        return client

    def bearer(self, token: str) -> TestClient:
        return TestClient(self.app, headers={"Authorization": f"Bearer {token}"})

    def token(self, username: str) -> str:
        """An API token of ``username`` (created, with the user, on first use)."""
        if username not in self._tokens:
            if username != "admin" and not self.user_exists(username):
                self.create_user(username)
            session = self.login(username)
            response = session.post(f"{API}/auth/tokens", json={"name": "tests"})
            assert response.status_code == 201, response.text
            self._tokens[username] = response.json()["token"]
        return self._tokens[username]

    def token_client(self, username: str) -> TestClient:
        """A client with ``Authorization: Bearer`` for ``username`` (no CSRF needed)."""
        return self.bearer(self.token(username))

    @property
    def admin(self) -> TestClient:
        return self.token_client("admin")

    def user_exists(self, username: str) -> bool:
        response = self.admin.get(f"{API}/users")
        assert response.status_code == 200, response.text
        return username in {user["username"] for user in response.json()}

    def create_user(
        self, username: str, password: str | None = None, *, admin: bool = False
    ) -> dict[str, Any]:
        response = self.admin.post(
            f"{API}/users",
            json={
                "username": username,
                "password": password or password_of(username),
                "is_admin": admin,
            },
        )
        assert response.status_code == 201, response.text
        created: dict[str, Any] = response.json()
        return created

    def create_workspace(self, client: TestClient, name: str | None = None) -> str:
        name = name or f"workspace {next(self._names)}"
        response = client.post(f"{API}/workspaces", json={"name": name})
        assert response.status_code == 201, response.text
        workspace: str = response.json()["id"]
        return workspace

    def add_member(self, owner: TestClient, workspace: str, username: str, role: str) -> None:
        response = owner.put(
            f"{API}/workspaces/{workspace}/members/{username}", json={"role": role}
        )
        assert response.status_code == 200, response.text


def upload(
    client: TestClient,
    workspace: str,
    files: dict[str, bytes],
    **form: str,
) -> httpx2.Response:
    """POST the files (name -> content) to the workspace in the multipart field ``files``."""
    parts = [
        ("files", (name, content, "application/octet-stream")) for name, content in files.items()
    ]
    response: httpx2.Response = client.post(
        f"{API}/workspaces/{workspace}/files", files=parts, data=form
    )
    return response


def files_of(client: TestClient, workspace: str) -> dict[str, dict[str, Any]]:
    """Path -> head revision of every file of the workspace."""
    response = client.get(f"{API}/workspaces/{workspace}/files")
    assert response.status_code == 200, response.text
    return {item["path"]: item for item in response.json()}


def download(client: TestClient, workspace: str, path: str, **params: int) -> httpx2.Response:
    response: httpx2.Response = client.get(
        f"{API}/workspaces/{workspace}/files/{path}", params=params
    )
    return response


def within(seconds: float, action: Callable[[], T], what: str) -> T:
    """``action()``, run in a thread; fails the test if it has not returned after ``seconds``
    (a blocking WebSocket receive must not hang the suite)."""
    outcome: list[Any] = []

    def run() -> None:
        try:
            outcome.append((True, action()))
        except BaseException as error:
            outcome.append((False, error))

    worker = threading.Thread(target=run, daemon=True)
    worker.start()
    worker.join(seconds)
    if not outcome:
        pytest.fail(f"timed out after {seconds:g} s waiting for {what}")
    succeeded, value = outcome[0]
    if not succeeded:
        raise value
    result: T = value
    return result


def receive(socket: WebSocketTestSession, timeout: float = RECEIVE_TIMEOUT) -> dict[str, Any]:
    """The next JSON message of a WebSocket, within ``timeout`` seconds."""
    message: dict[str, Any] = within(timeout, socket.receive_json, "a WebSocket message")
    return message


def receive_until(
    socket: WebSocketTestSession,
    wanted: Callable[[dict[str, Any]], bool],
    timeout: float = RECEIVE_TIMEOUT,
) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    """Messages until one is ``wanted``: that one, and those skipped before it."""
    skipped: list[dict[str, Any]] = []
    while True:
        message = receive(socket, timeout)
        if wanted(message):
            return message, skipped
        skipped.append(message)


@pytest.fixture(params=DATABASES)
def database_url(request: pytest.FixtureRequest) -> str | None:
    """None for SQLite in the test's data folder, or the URL of a new empty PostgreSQL
    database (tests/conftest.py's ``postgres_database_url``, only asked for when needed)."""
    if request.param == "sqlite":
        return None
    url: str = request.getfixturevalue("postgres_database_url")
    return url


@pytest.fixture
def fast_passwords(monkeypatch: pytest.MonkeyPatch) -> None:
    """Cheap argon2 parameters: the defaults take ~0.2 s per hash or login, which the API
    tests (dozens of users and logins) cannot afford; the hashing itself is unchanged and
    the real parameters are exercised by the served app in test_serve.py."""
    monkeypatch.setattr(
        accounts, "_hasher", PasswordHasher(time_cost=1, memory_cost=1024, parallelism=1)
    )


@pytest.fixture
def scene_workspace(tmp_path: Path, fast_passwords: None) -> Iterator[tuple[Api, TestClient, str]]:
    """An app on SQLite with a user's workspace holding the narrow scene (``scene_files``):
    the app, the user's token client and the workspace id."""
    with Api(make_app(tmp_path / "data", None)) as app:
        client = app.token_client("sceneuser")
        workspace = app.create_workspace(client)
        assert upload(client, workspace, scene_files()).status_code == 201
        yield app, client, workspace


@pytest.fixture
def api(tmp_path: Path, database_url: str | None, fast_passwords: None) -> Iterator[Api]:
    """The app on both databases, started."""
    with Api(make_app(tmp_path / "data", database_url)) as started:
        yield started


@contextmanager
def connect(client: TestClient, url: str, **kwargs: Any) -> Iterator[WebSocketTestSession]:
    """``client.websocket_connect(url)``, entered and left within a timeout."""
    socket = client.websocket_connect(url, **kwargs)
    within(RECEIVE_TIMEOUT, socket.__enter__, f"the WebSocket {url} to open")
    try:
        yield socket
    except BaseException:
        failure = sys.exc_info()
        within(RECEIVE_TIMEOUT, lambda: socket.__exit__(*failure), "the WebSocket to close")
        raise
    within(RECEIVE_TIMEOUT, lambda: socket.__exit__(None, None, None), "the WebSocket to close")


def close_code(client: TestClient, url: str, **kwargs: Any) -> int:
    """The code the server closes a WebSocket with before saying anything."""
    try:
        with connect(client, url, **kwargs) as socket:
            message = receive(socket)
    except WebSocketDisconnect as closed:
        return closed.code
    pytest.fail(f"{url}: expected the server to close, got {message}")
