"""Hostile uploads over HTTP, beyond tests/test_api_files.py (names, zips, declared sizes):

- meshes that are not meshes (NaN or infinite coordinates, headers claiming a billion
  vertices, triangles naming vertices that do not exist): stored as uploaded, like any file,
  and refused with one 422 naming the environment's line and the mesh (at its line, in a
  text format) by every route that reads them;
- bodies sent without a Content-Length (chunked): cut off at the limit with a 413, on every
  route that reads a body (taken from the app's route table, so that none is forgotten);
- bodies over 1 MiB, or of unknown size, from a caller who is not logged in: a 401 before
  a byte is read;
- a real ``vizmo serve`` with a low ``VIZMO_MAX_UPLOAD``: it answers an over-size chunked
  body before it has come, and its peak memory barely moves for bodies of many times the
  limit, zip bombs and absurd meshes.
"""

from __future__ import annotations

import base64
import http.client
import io
import itertools
import json
import re
import select
import socket
import struct
import zipfile
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any
from urllib.parse import urlsplit

import httpx2
import pytest
from fastapi import FastAPI, params
from fastapi.routing import APIRoute, iter_route_contexts
from fastapi.testclient import TestClient

from tests import api_support
from tests.api_support import API, Api, error_of, files_of, make_app, scene_files, upload
from tests.servers import Served, vizmo_serve
from vizmo.api.auth import SESSION_COOKIE
from vizmo.api.limits import ANONYMOUS_BODY
from vizmo.api.settings import MIB
from vizmo.client import VizmoClient

fast_passwords = api_support.fast_passwords
scene_workspace = api_support.scene_workspace
ENV = "narrow.env"
OPENED = {"env": ENV}
FREE = [0.0, 3.0, 0.0, 0.0, 0.0, 0.0]
"""A configuration of the narrow scene's robot clear of the plates."""

# ---------------------------------------------------------------- meshes that are not meshes

TRIANGLE_OBJ = "v 0 0 0\nv 1 0 0\nv 0 1 0\n"
BILLION = 10**9


def ascii_ply(vertex_rows: str, face_rows: str, vertices: int = 3, faces: int = 1) -> str:
    return (
        f"ply\nformat ascii 1.0\nelement vertex {vertices}\nproperty float x\n"
        f"property float y\nproperty float z\nelement face {faces}\n"
        f"property list uchar int vertex_indices\nend_header\n{vertex_rows}{face_rows}"
    )


def binary_ply(vertices: int, faces: int) -> bytes:
    """A binary PLY whose header counts ``vertices`` and ``faces``, holding one triangle."""
    header = (
        f"ply\nformat binary_little_endian 1.0\nelement vertex {vertices}\nproperty float x\n"
        f"property float y\nproperty float z\nelement face {faces}\n"
        "property list uchar int vertex_indices\nend_header\n"
    )
    return (
        header.encode()
        + struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0)
        + struct.pack("<B3i", 3, 0, 1, 2)
    )


def binary_stl(count: int, corner: float) -> bytes:
    """A binary STL whose header counts ``count`` triangles, holding one, with ``corner``
    as one coordinate."""
    triangle = struct.pack("<12fH", 0, 0, 1, 0, 0, 0, corner, 0, 0, 0, 1, 0, 0)
    return bytes(80) + struct.pack("<I", count) + triangle


def ascii_stl(corner: str) -> str:
    return (
        "solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n"
        f"vertex {corner} 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid s\n"
    )


def gltf_claiming(count: int) -> str:
    """A glTF with one embedded triangle whose accessors claim ``count`` items."""
    data = struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0) + struct.pack("<3I", 0, 1, 2)
    document = {
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
        "buffers": [
            {
                "uri": "data:application/octet-stream;base64," + base64.b64encode(data).decode(),
                "byteLength": len(data),
            }
        ],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 36},
            {"buffer": 0, "byteOffset": 36, "byteLength": 12},
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": count, "type": "VEC3"},
            {"bufferView": 1, "componentType": 5125, "count": count, "type": "SCALAR"},
        ],
    }
    return json.dumps(document)


@dataclass(frozen=True)
class BadMesh:
    name: str
    content: bytes
    problem: str
    """What the message says is wrong."""
    line: int | None = None
    """The mesh file's line the message names (text formats only)."""

    @property
    def where(self) -> str:
        return self.name if self.line is None else f"{self.name}:{self.line}"


NOT_FINITE = "vertex coordinate is not a finite number"
BAD_MESHES = [
    BadMesh("nan.obj", b"v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n", NOT_FINITE, 2),
    BadMesh("inf.off", b"OFF\n3 1 0\n0 0 0\n0 inf 0\n0 1 0\n3 0 1 2\n", NOT_FINITE, 4),
    BadMesh("overflow.stl", ascii_stl("1e999").encode(), NOT_FINITE, 5),
    BadMesh("nan.ply", ascii_ply("0 0 0\nnan 0 0\n0 1 0\n", "3 0 1 2\n").encode(), NOT_FINITE, 11),
    BadMesh("nan-binary.stl", binary_stl(1, float("nan")), NOT_FINITE),
    BadMesh("nan.g", b"1 3 1 3\n1 1\n0 0 0\nnan 0 0\n0 1 0\n1 2 -3\n", "bad number", 4),
    BadMesh("billion.g", f"1 {BILLION} {BILLION} 0\n1 1\n0 0 0\n".encode(), "unexpected end", 3),
    BadMesh(
        "billion.off",
        f"OFF\n{BILLION} {BILLION} 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n".encode(),
        "cannot read OFF mesh",
    ),
    BadMesh("billion.ply", binary_ply(BILLION, BILLION), "cannot read PLY mesh"),
    BadMesh("billion-faces.ply", binary_ply(3, BILLION), "cannot read PLY mesh"),
    BadMesh("billion.stl", binary_stl(BILLION, 1.0), "no triangles in the file"),
    BadMesh("billion.gltf", gltf_claiming(BILLION).encode(), "cannot read GLTF mesh"),
    BadMesh("outside.obj", (TRIANGLE_OBJ + "f 1 2 99\n").encode(), "cannot read OBJ mesh"),
    BadMesh(
        "outside.ply",
        ascii_ply("0 0 0\n1 0 0\n0 1 0\n", "3 0 1 9\n").encode(),
        "triangle names a vertex that does not exist",
    ),
    BadMesh(
        "outside.g", b"1 3 1 3\n1 1\n0 0 0\n1 0 0\n0 1 0\n1 2 -9\n", "vertex index out of range", 6
    ),
    BadMesh("no-triangles.obj", TRIANGLE_OBJ.encode(), "no triangles in the file"),
]
ABSURD = [mesh for mesh in BAD_MESHES if mesh.name.startswith("billion")]


def scene_with(mesh: str) -> dict[str, bytes]:
    """The narrow scene's environment with its plates made of ``mesh``."""
    return {ENV: scene_files()[ENV].replace(b"plate.g", mesh.encode())}


def line_naming(mesh: str) -> int:
    """The environment's line where a body names ``mesh`` first."""
    lines = scene_with(mesh)[ENV].decode().splitlines()
    return next(number for number, line in enumerate(lines, start=1) if mesh in line)


def mesh_uses(client: TestClient, workspace: str, mesh: str) -> dict[str, httpx2.Response]:
    """What each route that reads the environment's meshes (but for the snapshot) answers,
    by route."""
    base = f"{API}/workspaces/{workspace}"
    return {
        "scene": client.get(f"{base}/scene", params=OPENED),
        "environment": client.get(f"{base}/scene/environment", params=OPENED),
        "mesh buffer": client.get(f"{base}/buffers/mesh", params={**OPENED, "key": mesh}),
        "collision": client.post(
            f"{base}/compute/collision", json={"env": ENV, "robots": {"0": [FREE]}}
        ),
        "clearance": client.post(
            f"{base}/compute/clearance", json={"env": ENV, "robots": {"0": [FREE]}}
        ),
    }


@pytest.mark.parametrize("mesh", BAD_MESHES, ids=lambda mesh: mesh.name)
def test_a_bad_mesh_is_refused_wherever_it_is_used(
    scene_workspace: tuple[Api, TestClient, str], mesh: BadMesh
) -> None:
    _api, client, workspace = scene_workspace
    stored = upload(client, workspace, {**scene_with(mesh.name), mesh.name: mesh.content})
    assert stored.status_code == 201, "files are stored as they are, and read when used"
    uses = mesh_uses(client, workspace, mesh.name)
    # refused before anything is drawn or planned: no renderer, no job process
    base = f"{API}/workspaces/{workspace}"
    uses["snapshot"] = client.get(f"{base}/snapshot", params=OPENED)
    uses["job"] = client.post(f"{base}/jobs", json={"env": ENV, "query": "narrow.query"})
    answers = {use: error_of(response, 422) for use, response in uses.items()}
    first = answers["scene"]
    assert (first["error"], first["file"], first["line"]) == (
        "format_error",
        ENV,
        line_naming(mesh.name),
    ), first
    assert f"({mesh.where}: {mesh.problem}" in first["message"], first["message"]
    assert all(answer == first for answer in answers.values()), answers


def test_an_empty_byu_mesh_is_an_empty_body(scene_workspace: tuple[Api, TestClient, str]) -> None:
    """BYU's ``0 0 0 0`` (what the writer makes of an empty mesh) is a body without triangles,
    which takes no part in collisions: answered, never a 500."""
    _api, client, workspace = scene_workspace
    assert upload(client, workspace, {"plate.g": b"0 0 0 0\n"}).status_code == 201
    answers = mesh_uses(client, workspace, "plate.g")
    assert {use: response.status_code for use, response in answers.items()} == dict.fromkeys(
        answers, 200
    )
    assert answers["collision"].json()["valid"] == [True]


# ----------------------------------------------------- every route that reads a body, chunked

LIMIT = 1024
PIECE = b"x" * 65536


def body_routes(app: FastAPI) -> list[tuple[str, str, bool]]:
    """(method, path, takes a form) of every route that reads a request body: one with a body
    parameter, or one given the request itself (to read its stream), but for a GET."""
    found: list[tuple[str, str, bool]] = []
    for context in iter_route_contexts(app.routes):
        route = context.original_route
        if not isinstance(route, APIRoute) or context.path is None:
            continue
        field = route.body_field
        if field is None and route.dependant.request_param_name is None:
            continue
        form = field is not None and isinstance(field.field_info, params.Form)
        methods = sorted((route.methods or set()) - {"GET", "HEAD"})
        found += [(method, context.path, form) for method in methods]
    return found


def endless(prefix: bytes, size: int) -> Iterator[bytes]:
    """``prefix`` then ``x`` up to ``size`` bytes in all, in pieces: a body without a
    Content-Length. (No piece is empty: in a chunked body, that would end it.)"""
    if prefix:
        yield prefix
    for _ in range(0, size - len(prefix), len(PIECE)):
        yield PIECE


MULTIPART_START = (
    b'--bound\r\nContent-Disposition: form-data; name="file"; filename="big.bin"\r\n'
    b"Content-Type: application/octet-stream\r\n\r\n"
)
MULTIPART = "multipart/form-data; boundary=bound"
JSON_START = b'{"env": "'


@pytest.fixture
def small(tmp_path: Path, fast_passwords: None) -> Iterator[Api]:
    """An app that takes at most LIMIT bytes per request."""
    with Api(make_app(tmp_path / "data", None, max_upload=LIMIT)) as started:
        yield started


def test_every_route_that_reads_a_body_refuses_an_over_size_chunked_one(small: Api) -> None:
    routes = body_routes(small.app)
    paths = {path for _, path, _ in routes}
    must = ["/files", "/files/{path:path}", "/workspaces/import", "/navigator/campuses/{name}"]
    must += ["/edits", "/edits/save", "/compute/collision", "/compute/edges", "/jobs"]
    assert all(any(path.endswith(end) for path in paths) for end in must), sorted(paths)
    admin = small.admin
    values = {
        "workspace_id": small.create_workspace(admin),
        "path": "big.bin",
        "username": "admin",
        "user_id": str(admin.get(f"{API}/users").json()[0]["id"]),
        "name": "campus",
    }
    for method, path, form in routes:
        url = re.sub(r"\{(\w+)(?::\w+)?\}", lambda found: values[found.group(1)], path)
        prefix, kind = (MULTIPART_START, MULTIPART) if form else (JSON_START, "application/json")
        response = admin.request(
            method,
            url,
            content=endless(prefix, LIMIT + MIB + 2 * len(PIECE)),
            headers={"Content-Type": kind, "If-None-Match": "*"},
        )
        assert response.status_code == 413, (method, path, response.text)
        body = error_of(response, 413)
        assert body["error"] == "too_large" and str(LIMIT) in body["message"], (path, body)
    assert files_of(admin, values["workspace_id"]) == {}, "nothing may be stored"


def test_only_a_known_caller_may_send_a_large_body(tmp_path: Path, fast_passwords: None) -> None:
    """The app reads a body before it looks at who sent it: over ANONYMOUS_BODY, or of
    unknown size, the caller must be known first (a made-up session cookie is no one)."""
    large = json.dumps({"username": "admin", "password": "x" * ANONYMOUS_BODY}).encode()
    kind = {"Content-Type": "application/json"}
    with Api(make_app(tmp_path / "data", None)) as api:
        anonymous, admin = api.anonymous(), api.admin
        made_up = TestClient(api.app, cookies={SESSION_COOKIE: "made-up"})
        refusals = [
            anonymous.post(f"{API}/auth/login", content=large, headers=kind),
            anonymous.post(f"{API}/auth/login", content=iter([large]), headers=kind),  # chunked
            made_up.post(f"{API}/auth/login", content=large, headers=kind),
        ]
        for refused in refusals:
            body = error_of(refused, 401)
            assert body["error"] == "not_authenticated" and str(ANONYMOUS_BODY) in body["message"]
        small = anonymous.post(f"{API}/auth/login", json={"username": "admin", "password": "x"})
        assert error_of(small, 401)["message"] == "wrong user name or password"
        known = admin.post(f"{API}/auth/login", content=large, headers=kind)
        assert "at most 1024 characters" in error_of(known, 422)["message"], "read, then refused"


# ------------------------------------------------------------------------- a real server

SERVED_LIMIT = 2 * MIB
SENT = 32 * SERVED_LIMIT
"""What a client offers: many times the limit (the server answers before it has come)."""
PASSWORD = "uploads-admin-password"
PEAK_GROWTH = 24 * MIB
"""How far the server's peak memory may rise over what it holds: well above the few MiB
that it may read of a body (limit plus multipart slack, joined once), and far below what
it is offered."""


@pytest.fixture(scope="module")
def served(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Served]:
    settings = {"VIZMO_MAX_UPLOAD": str(SERVED_LIMIT)}
    with vizmo_serve(tmp_path_factory.mktemp("uploads"), PASSWORD, settings) as started:
        yield started


@dataclass(frozen=True)
class Remote:
    """The admin's API token and a workspace of theirs holding the narrow scene."""

    served: Served
    token: str
    workspace: str

    def http(self) -> httpx2.Client:
        return httpx2.Client(
            base_url=self.served.url + API,
            headers={"Authorization": f"Bearer {self.token}"},
            timeout=60,
        )

    def paths(self) -> set[str]:
        with VizmoClient(self.served.url, self.token) as client:
            return {item.path for item in client.files(self.workspace)}


@pytest.fixture(scope="module")
def remote(served: Served) -> Remote:
    with VizmoClient(served.url, None) as client:
        token = client.login("admin", PASSWORD).token
        workspace = client.create_workspace("uploads").id
        client.upload(workspace, scene_files())
    return Remote(served, token, workspace)


@dataclass(frozen=True)
class Answer:
    status: int
    body: dict[str, Any]
    sent: int
    """Bytes sent (the chunked body's framing too) when the answer came."""


def send_chunked(
    served: Served, method: str, path: str, headers: dict[str, str], prefix: bytes
) -> Answer:
    """Send ``prefix`` and then ``x`` up to :data:`SENT` bytes as a chunked body, over a raw
    socket, until the server answers (a client library would send the whole body first);
    the answer and how much had been sent by then."""
    address = urlsplit(served.url)
    head = f"{method} {API}{path} HTTP/1.1\r\nHost: {address.netloc}\r\n"
    head += "Transfer-Encoding: chunked\r\nConnection: close\r\n"
    head += "".join(f"{name}: {value}\r\n" for name, value in headers.items())
    frames = (f"{len(piece):x}\r\n".encode() + piece + b"\r\n" for piece in endless(prefix, SENT))
    body = itertools.chain(frames, [b"0\r\n\r\n"])
    with socket.create_connection((address.hostname, address.port), timeout=60) as sock:
        sock.sendall(head.encode() + b"\r\n")
        sock.setblocking(False)
        pending, sent = b"", 0
        while True:
            pending = pending or next(body, b"")
            readable, writable, _ = select.select([sock], [sock] if pending else [], [], 60)
            if readable:
                break
            assert writable, "the server neither read nor answered for 60 s"
            try:
                count = sock.send(pending)
            except (BrokenPipeError, ConnectionResetError):
                break  # it stopped reading: its answer is waiting
            pending, sent = pending[count:], sent + count
        sock.setblocking(True)
        response = http.client.HTTPResponse(sock)
        response.begin()
        assert response.getheader("content-type", "").startswith("application/json")
        return Answer(response.status, json.loads(response.read()), sent)


def hostile_bodies(remote: Remote) -> list[tuple[str, str, dict[str, str], bytes]]:
    """(method, path, headers, start of the body) of an over-size body for each kind of
    route: a file's save, an upload, a workspace's import, a campus, a computation, edits."""
    bearer = {"Authorization": f"Bearer {remote.token}"}
    form = {**bearer, "Content-Type": MULTIPART}
    data = {**bearer, "Content-Type": "application/json"}
    files = f"/workspaces/{remote.workspace}"
    return [
        ("PUT", f"{files}/files/big.bin", {**bearer, "If-None-Match": "*"}, b""),
        ("POST", f"{files}/files", form, MULTIPART_START),
        ("POST", "/workspaces/import", form, MULTIPART_START),
        ("PUT", "/navigator/campuses/big?file=big.osm", bearer, b"<osm>"),
        ("POST", f"{files}/compute/collision", data, JSON_START),
        ("POST", f"{files}/edits", data, JSON_START),
    ]


def test_an_over_size_chunked_body_is_answered_before_it_has_come(remote: Remote) -> None:
    before = remote.paths()
    for method, path, headers, prefix in hostile_bodies(remote):
        answer = send_chunked(remote.served, method, path, headers, prefix)
        assert (answer.status, answer.body.get("error")) == (413, "too_large"), (path, answer)
        assert str(SERVED_LIMIT) in answer.body["message"], answer.body
        assert answer.sent < SENT // 2, f"{path}: answered only after {answer.sent} bytes"
    assert remote.paths() == before, "nothing may be stored"


def bomb(unpacked: int, declared: int | None = None) -> bytes:
    """A zip of one entry of ``unpacked`` zero bytes (compressed about a thousand times),
    whose central directory says it unpacks to ``declared`` bytes (the truth by default)."""
    out = io.BytesIO()
    entry = zipfile.ZipInfo("zeros.bin")
    entry.compress_type = zipfile.ZIP_DEFLATED
    with zipfile.ZipFile(out, "w") as archive, archive.open(entry, "w") as stream:
        for _ in range(unpacked // MIB):
            stream.write(bytes(MIB))
    data = bytearray(out.getvalue())
    if declared is not None:
        struct.pack_into("<I", data, data.index(b"PK\x01\x02") + 24, declared)
    return bytes(data)


def status_lines(pid: int) -> dict[str, int]:
    """The memory lines of ``/proc/PID/status``, in bytes."""
    found = {}
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        name, _, value = line.partition(":")
        if name.startswith("Vm") and value.strip().endswith("kB"):
            found[name] = int(value.split()[0]) * 1024
    return found


def test_the_servers_memory_stays_bounded(remote: Remote) -> None:
    """Peak memory (VmHWM, reset through ``/proc/PID/clear_refs``) over what the server held
    before: over-size chunked bodies, zip bombs that unpack to a hundred times the limit
    (their headers true, or lying), and meshes whose headers claim a billion vertices."""
    bodies = hostile_bodies(remote)
    bombs = [bomb(128 * SERVED_LIMIT), bomb(128 * SERVED_LIMIT, declared=1000)]
    files = f"/workspaces/{remote.workspace}"

    def hostile(http: httpx2.Client) -> None:
        for method, path, headers, prefix in bodies:
            assert send_chunked(remote.served, method, path, headers, prefix).status == 413
        for archive in bombs:
            unpacked = http.post(
                f"{files}/files",
                files={"files": ("bomb.zip", archive, "application/zip")},
                data={"unpack": "true"},
            )
            assert error_of(unpacked, 400)["error"] == "invalid", unpacked.text
        for mesh in ABSURD:
            parts = {**scene_with(mesh.name), mesh.name: mesh.content}
            stored = http.post(f"{files}/files", files=[("files", item) for item in parts.items()])
            assert stored.status_code == 201, stored.text
            assert error_of(http.get(f"{files}/scene", params=OPENED), 422)["file"] == ENV

    pid = remote.served.process.pid
    with remote.http() as http:
        hostile(http)  # once first, so that what is loaded on first use is there already
        held = status_lines(pid)["VmRSS"]
        Path(f"/proc/{pid}/clear_refs").write_text("5")  # VmHWM counts from now on
        hostile(http)
        peak = status_lines(pid)["VmHWM"]
    offered = len(bodies) * SENT + len(bombs) * 128 * SERVED_LIMIT
    assert peak - held < PEAK_GROWTH, (
        f"peak {peak / MIB:.0f} MiB over {held / MIB:.0f} MiB held, for {offered / MIB:.0f} MiB "
        "offered"
    )
