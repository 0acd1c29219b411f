"""``vizmo.client`` and ``vizmo remote``: every client route is one of the app's OpenAPI
document (method, status, body and response schemas); the client and the commands through
the app in-process (errors, save conflicts, folder uploads, jobs); and the example script
end to end against a real ``vizmo serve``."""

from __future__ import annotations

import getpass
import importlib.util
import inspect
import json
import os
import re
import stat
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path
from types import ModuleType
from typing import Any

import httpx2
import numpy as np
import pytest
from pydantic import TypeAdapter

from tests import api_support
from tests.api_support import ADMIN_PASSWORD, Api, make_app, scene_files
from tests.samples_roadmap import hand_map_file, hand_roadmap
from tests.servers import tail, vizmo_serve
from vizmo import cli
from vizmo.api.openapi import OPENAPI_REFS
from vizmo.client import (
    ApiError,
    JobResult,
    JobState,
    JobTimeoutError,
    PlanRequest,
    StaleRevision,
    VizmoClient,
)
from vizmo.client.client import routes_of
from vizmo.client.errors import error_of
from vizmo.client.routes import Route
from vizmo.collision import CollisionWorld
from vizmo.commands import remote
from vizmo.demo.scenes import narrow
from vizmo.formats.registry import read_path, read_roadmap
from vizmo.scene import roadmap_validity

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "remote_plan.py"
URL = "http://testserver"
SERVED_PASSWORD = "client-admin-password"
fast_passwords = api_support.fast_passwords


@pytest.fixture
def api(tmp_path: Path, fast_passwords: None) -> Iterator[Api]:
    with Api(make_app(tmp_path / "data", None)) as started:
        yield started


@pytest.fixture
def client(api: Api) -> VizmoClient:
    """A client of the admin, through the app in-process."""
    return VizmoClient(URL, api.token("admin"), http=api.anonymous())


# -- the routes against the OpenAPI document


def _client_methods() -> dict[str, Any]:
    return {
        name: method
        for name, method in inspect.getmembers(VizmoClient, inspect.isfunction)
        if not name.startswith("_") and name != "close"
    }


def _schema_of(adapter: TypeAdapter[Any]) -> tuple[dict[str, Any], dict[str, Any]]:
    """The schema of a client type as the OpenAPI document writes it, and its definitions."""
    keyed, top = TypeAdapter.json_schemas(
        [("type", "serialization", adapter)], ref_template=OPENAPI_REFS
    )
    schema = {key: value for key, value in keyed["type", "serialization"].items()}
    return schema, top.get("$defs", {})


def _shape(definition: dict[str, Any]) -> tuple[Any, ...]:
    """What a model's schema says of its fields: their names, which are required, and the
    models they refer to (FastAPI rewrites defaults and numbers, not these)."""
    properties = definition.get("properties", {})
    refs = sorted(
        {
            f"{name}:{ref}"
            for name, schema in properties.items()
            for ref in re.findall(r'"\$ref": "([^"]+)"', json.dumps(schema))
        }
    )
    return sorted(properties), sorted(definition.get("required", [])), refs, definition.get("enum")


def _untitled(schema: dict[str, Any]) -> dict[str, Any]:
    return {key: value for key, value in schema.items() if key != "title"}


def test_every_client_method_calls_routes_of_the_openapi_document(tmp_path: Path) -> None:
    document = make_app(tmp_path, None).openapi()
    paths, components = document["paths"], document["components"]["schemas"]
    methods = _client_methods()
    assert {"health", "login", "save", "start_job", "wait_job"} <= set(methods)
    for name, method in methods.items():
        used: tuple[Route[Any], ...] = routes_of(method)
        assert used, f"VizmoClient.{name} names no route"
        for route in used:
            where = f"VizmoClient.{name}: {route.method} {route.path}"
            operation = paths.get("/api/v1" + route.path, {}).get(route.method.lower())
            assert operation is not None, f"{where} is not in the OpenAPI document"
            answer = operation["responses"].get(str(route.status))
            assert answer is not None, f"{where}: no {route.status} answer"
            if route.returns is None:
                assert set(answer.get("content", {})) <= {route.media}, where
            else:
                declared = answer["content"]["application/json"]["schema"]
                schema, definitions = _schema_of(route.returns)
                assert _untitled(schema) == _untitled(declared), where
                for model, definition in definitions.items():
                    assert _shape(components.get(model, {})) == _shape(definition), (
                        f"{where}: {model} differs"
                    )
            body = operation.get("requestBody", {}).get("content", {})
            if route.body == "json":
                assert route.model is not None
                expected = {"$ref": OPENAPI_REFS.format(model=route.model.__name__)}
                assert body["application/json"]["schema"] == expected, where
            elif route.body == "multipart":
                assert set(body) == {"multipart/form-data"}, where
            else:
                assert body == {}, where
            parameters = {p["name"] for p in operation.get("parameters", [])}
            assert set(route.query) <= parameters, f"{where}: {route.query} vs {parameters}"


# -- the client through the app


def test_login_creates_a_token_and_ends_the_session(api: Api) -> None:
    http = api.anonymous()
    with VizmoClient(URL + "/api/v1/", None, http=http) as scripted:
        created = scripted.login("admin", ADMIN_PASSWORD, token_name="a script")
        assert scripted.token == created.token and created.name == "a script"
        me = scripted.me()
        assert me.user.username == "admin" and me.csrf is None
        assert "vizmo_session" not in http.cookies
        assert created.id in {row["id"] for row in api.admin.get("/api/v1/auth/tokens").json()}
        with pytest.raises(ApiError) as refused:
            scripted.login("admin", "wrong password")
    error = refused.value
    assert (error.status, error.error, error.file, error.line, error.detail) == (
        401,
        "bad_credentials",
        None,
        None,
        None,
    )
    assert error.message == "wrong user name or password"
    assert scripted.health().status == "ok"


def test_errors_carry_the_fields_of_the_json_body(client: VizmoClient, api: Api) -> None:
    with pytest.raises(ApiError) as missing:
        client.files("no-such-workspace")
    assert (missing.value.status, missing.value.error) == (404, "not_found")
    assert str(missing.value) == "no such workspace (404 not_found)"

    with pytest.raises(ApiError) as invalid:
        client.create_workspace("x" * 201)
    assert (invalid.value.status, invalid.value.error) == (422, "invalid")
    assert invalid.value.detail[0]["location"] == ["body", "name"]

    with pytest.raises(ApiError) as anonymous:
        VizmoClient(URL, None, http=api.anonymous()).workspaces()
    assert (anonymous.value.status, anonymous.value.error) == (401, "not_authenticated")

    located = error_of(
        httpx2.Response(
            422,
            json={
                "error": "format_error",
                "message": "bad.env:2:1: the file ends early",
                "file": "bad.env",
                "line": 2,
                "detail": {"column": 1},
            },
        )
    )
    assert (located.file, located.line, located.detail) == ("bad.env", 2, {"column": 1})
    assert str(located) == "bad.env:2:1: the file ends early (422 format_error)"
    foreign = error_of(httpx2.Response(502, text="<html>Bad Gateway</html>"))
    assert (foreign.status, foreign.error, foreign.message) == (
        502,
        "http_502",
        "<html>Bad Gateway</html>",
    )


def test_a_stale_save_raises_stale_revision(client: VizmoClient) -> None:
    workspace = client.create_workspace("saves").id
    first = client.save(workspace, "notes/a.txt", b"one", base_revision=0, message="new")
    assert (first.path, first.revision, first.message) == ("notes/a.txt", 1, "new")
    second = client.save(workspace, "notes/a.txt", b"two", base_revision=1)
    assert second.revision == 2
    with pytest.raises(StaleRevision) as stale:
        client.save(workspace, "notes/a.txt", b"three", base_revision=1)
    assert stale.value.current_revision == 2 and stale.value.path == "notes/a.txt"
    assert (stale.value.status, stale.value.error) == (409, "conflict")
    with pytest.raises(StaleRevision) as exists:
        client.save(workspace, "notes/a.txt", b"again", base_revision=0)
    assert exists.value.current_revision == 2
    assert client.download(workspace, "notes/a.txt") == b"two"
    assert client.download(workspace, "notes/a.txt", revision=1) == b"one"
    assert [item.revision for item in client.history(workspace, "notes/a.txt")] == [2, 1]


def test_upload_keeps_the_paths_under_a_folder(client: VizmoClient, tmp_path: Path) -> None:
    problem = tmp_path / "problem"
    (problem / "meshes" / "parts").mkdir(parents=True)
    (problem / "a.env").write_bytes(b"env")
    (problem / "meshes" / "parts" / "b.g").write_bytes(b"mesh")
    single = tmp_path / "notes.txt"
    single.write_bytes(b"notes")
    workspace = client.create_workspace("uploads").id

    uploaded = client.upload(workspace, [problem, single], message="first")
    assert sorted(item.path for item in uploaded) == ["a.env", "meshes/parts/b.g", "notes.txt"]
    assert {item.message for item in uploaded} == {"first"}
    client.upload(workspace, {"x/y.txt": b"y"}, folder="inbox")
    assert [item.path for item in client.files(workspace)] == [
        "a.env",
        "inbox/x/y.txt",
        "meshes/parts/b.g",
        "notes.txt",
    ]
    assert client.download(workspace, "meshes/parts/b.g") == b"mesh"
    clash = tmp_path / "other"
    clash.mkdir()
    (clash / "a.env").write_bytes(b"clash")
    with pytest.raises(ValueError, match=r"a\.env"):
        client.upload(workspace, [problem, clash])
    with pytest.raises(ValueError, match="nothing to upload"):
        client.upload(workspace, {})


def test_the_scene_calls(client: VizmoClient) -> None:
    workspace = client.create_workspace("picks").id
    client.upload(workspace, scene_files() | {"items.map": hand_map_file()})
    env, map = "narrow.env", "items.map"
    node = client.roadmap_node(workspace, env, map, 1)
    assert (node.row, node.id, node.degree, node.neighbors) == (1, 20, 3, [0, 2, 3])
    edge = client.roadmap_edge(workspace, env, map, 2)
    assert (edge.from_id, edge.to_id, edge.weight, edge.intermediates) == (20, 40, 4.0, 2)
    with pytest.raises(ApiError) as refused:
        client.roadmap_edge(workspace, env, map, 5)
    assert refused.value.status == 422 and "no edge row 5" in refused.value.message
    frames = client.edge_frames(workspace, env, map, 2, query="narrow.query", path="narrow.path")
    assert frames.shape == (65, 3, 7) and frames.dtype == np.float32
    _points, segments, edges = client.roadmap_intermediates(workspace, env, map)
    assert segments.tolist() == [[1, 5], [5, 6], [6, 3], [2, 7], [7, 3]]
    assert edges.tolist() == [2, 2, 2, 4, 4]
    nodes, pairs = client.roadmap_validity(workspace, env, map)
    direct = roadmap_validity(CollisionWorld(narrow().environment), hand_roadmap())
    assert (nodes.tolist(), pairs.tolist()) == (direct[0].tolist(), direct[1].tolist())
    validity = client.path_validity(workspace, env, "narrow.path", query="narrow.query")
    assert (validity.frames, validity.valid, validity.invalid) == (2, [True, True], 0)


# -- the commands through the app


def _example() -> ModuleType:
    """examples/remote_plan.py as a module (its problem files are the ones jobs use here)."""
    spec = importlib.util.spec_from_file_location("remote_plan_example", EXAMPLE)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture
def config(api: Api, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """``vizmo remote`` with its configuration in ``tmp_path``, talking to the app."""
    path = tmp_path / "config" / "remote.json"
    monkeypatch.setenv("VIZMO_REMOTE_CONFIG", str(path))
    for name in ("VIZMO_URL", "VIZMO_TOKEN", "VIZMO_PASSWORD"):
        monkeypatch.delenv(name, raising=False)
    monkeypatch.setattr(
        remote, "connect", lambda url, token: VizmoClient(url, token, http=api.anonymous())
    )
    return path


def vizmo(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, Any, str]:
    """``vizmo remote ARGV``: the exit status, stdout (as JSON when it is), stderr."""
    try:
        status = cli.main(["remote", *argv])
    except SystemExit as usage:  # argparse refused the arguments
        status = int(usage.code or 0)
    out, err = capsys.readouterr()
    try:
        document = json.loads(out)
    except ValueError:
        document = out
    return status, document, err


def _refused(status: int, err: str, *expected: str) -> None:
    assert status == 2, err
    assert err.startswith("vizmo remote: ") and err.count("\n") == 1, err
    for text in expected:
        assert text in err, err


def test_remote_login_keeps_a_private_token(
    config: Path, api: Api, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    _refused(*vizmo(capsys, "workspaces")[::2], "not logged in", "vizmo remote login")

    monkeypatch.setenv("VIZMO_PASSWORD", "wrong")
    _refused(*vizmo(capsys, "login", URL, "--user", "admin")[::2], "wrong user name or password")
    assert not config.exists()

    monkeypatch.delenv("VIZMO_PASSWORD")
    prompts: list[str] = []

    def typed(prompt: str) -> str:
        prompts.append(prompt)
        return ADMIN_PASSWORD

    monkeypatch.setattr(getpass, "getpass", typed)
    status, said, err = vizmo(capsys, "login", URL, "--user", "admin", "--token-name", "laptop")
    assert status == 0, err
    assert prompts == [f"password of admin at {URL}: "]
    assert (said["url"], said["user"], said["config"]) == (URL, "admin", str(config))
    assert said["token"]["name"] == "laptop" and "token" not in said["token"]
    assert stat.S_IMODE(config.stat().st_mode) == 0o600
    kept = json.loads(config.read_text())
    assert kept["url"] == URL and kept["token"].startswith(said["token"]["prefix"])
    assert api.bearer(kept["token"]).get("/api/v1/auth/me").json()["user"]["username"] == "admin"

    status, created, err = vizmo(capsys, "create-workspace", "plates", "--description", "d")
    assert status == 0, err
    status, listed, err = vizmo(capsys, "workspaces")
    assert status == 0 and [item["name"] for item in listed] == ["plates"], err
    assert listed[0]["id"] == created["id"] and listed[0]["role"] == "owner"

    monkeypatch.setenv("VIZMO_URL", "http://elsewhere.example")
    _refused(*vizmo(capsys, "workspaces")[::2], "no API token for http://elsewhere.example")
    monkeypatch.setenv("VIZMO_URL", URL + "/api/v1/")
    assert vizmo(capsys, "workspaces")[1] == listed
    monkeypatch.delenv("VIZMO_URL")
    monkeypatch.setenv("VIZMO_TOKEN", "vzt_not-a-token")
    _refused(*vizmo(capsys, "workspaces")[::2], "401 not_authenticated")
    monkeypatch.delenv("VIZMO_TOKEN")
    config.unlink()
    monkeypatch.setenv("VIZMO_URL", URL)
    monkeypatch.setenv("VIZMO_TOKEN", kept["token"])
    assert vizmo(capsys, "workspaces")[1] == listed


def _logged_in(config: Path, api: Api) -> None:
    config.parent.mkdir(parents=True, exist_ok=True)
    config.write_text(json.dumps({"url": URL, "token": api.token("admin")}))


def test_remote_file_commands(
    config: Path, api: Api, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    _logged_in(config, api)
    problem = tmp_path / "problem"
    (problem / "meshes").mkdir(parents=True)
    (problem / "a.env").write_text("env 1\n")
    (problem / "meshes" / "b.g").write_text("mesh\n")
    workspace = vizmo(capsys, "create-workspace", "files")[1]["id"]

    status, uploaded, err = vizmo(capsys, "upload", "files", str(problem), "--folder", "p")
    assert status == 0, err
    assert sorted(item["path"] for item in uploaded) == ["p/a.env", "p/meshes/b.g"]
    _refused(*vizmo(capsys, "upload", "files", str(tmp_path / "missing"))[::2], "missing")
    _refused(*vizmo(capsys, "files", "no-such-workspace")[::2], "no workspace 'no-such-workspace'")

    edited = tmp_path / "edited.env"
    edited.write_text("env 2\n")
    status, saved, err = vizmo(capsys, "save", workspace, "p/a.env", str(edited), "--message", "m")
    assert status == 0 and (saved["revision"], saved["message"]) == (2, "m"), err
    status, fresh, err = vizmo(capsys, "save", "files", "p/new.txt", str(edited), "--message", "n")
    assert status == 0 and fresh["revision"] == 1, err
    status, _, err = vizmo(
        capsys, "save", "files", "p/a.env", str(edited), "--message", "x", "--base", "1"
    )
    _refused(status, err, "p/a.env was saved meanwhile", "revision 2 is the newest", "--base 2")

    status, history, err = vizmo(capsys, "history", "files", "p/a.env")
    assert status == 0 and [item["revision"] for item in history] == [2, 1], err
    status, listed, err = vizmo(capsys, "files", "files")
    assert status == 0 and [item["path"] for item in listed] == [
        "p/a.env",
        "p/meshes/b.g",
        "p/new.txt",
    ]
    assert vizmo(capsys, "download", "files", "p/a.env", "--revision", "1")[1] == "env 1\n"
    target = tmp_path / "out.env"
    status, wrote, err = vizmo(capsys, "download", "files", "p/a.env", "-o", str(target))
    assert status == 0 and wrote["size"] == 6 and target.read_text() == "env 2\n", err
    _refused(*vizmo(capsys, "download", "files", "p/none.env")[::2], "404 not_found")


def test_remote_plan_waits_with_progress(
    config: Path, api: Api, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    _logged_in(config, api)
    problem = _example().write_problem(tmp_path)
    vizmo(capsys, "create-workspace", "narrow")
    assert vizmo(capsys, "upload", "narrow", str(problem))[0] == 0
    status, catalog, err = vizmo(capsys, "planners")
    assert status == 0 and "PRM" in {item["name"] for item in catalog["planners"]}, err
    assert all("schema" in item for item in catalog["planners"] + catalog["samplers"])

    plan = ["plan", "narrow", "--env", "narrow.env", "--query", "narrow-mouth.query"]
    status, job, err = vizmo(
        capsys, *plan, "--planner", "prm", "--seed", "3", "--time", "5", "--wait"
    )
    assert status == 0, err
    assert job["state"] == "succeeded" and job["result"]["solved"], job
    assert job["request"]["planner"] == "PRM" and job["request"]["seed"] == 3
    assert {item["path"] for item in job["result"]["files"]} == {
        "narrow-PRM-3.map",
        "narrow-PRM-3.path",
    }
    assert err.startswith("\r") and err.endswith("\n") and "succeeded" in err, err
    assert vizmo(capsys, "job", "narrow", job["id"])[1]["finished_at"] == job["finished_at"]

    _refused(*vizmo(capsys, *plan, "--planner", "PRM", "--param", "nonsense=1")[::2], "nonsense")
    status, _, err = vizmo(capsys, *plan, "--planner", "PRM", "--time", "-1")
    assert status == 2 and "argument --time: must be more than 0, got -1" in err, err

    status, running, err = vizmo(capsys, *plan, "--planner", "RRTstar", "--time", "30")
    assert status == 0 and running["state"] in ("queued", "running"), err
    status, cancelled, err = vizmo(capsys, "cancel", "narrow", running["id"])
    assert status == 0 and cancelled["id"] == running["id"], err
    status, ended, err = vizmo(capsys, "job", "narrow", running["id"], "--wait", "--timeout", "10")
    assert err.startswith("\rcancelled"), err
    _refused(status, err.splitlines()[-1] + "\n", f"job {running['id']} cancelled")
    assert ended["state"] == "cancelled"
    status, jobs, err = vizmo(capsys, "jobs", "narrow")
    assert status == 0 and [item["id"] for item in jobs] == [running["id"], job["id"]], err


def test_the_client_follows_a_job(client: VizmoClient, tmp_path: Path) -> None:
    catalog = client.planners()
    prm = next(planner for planner in catalog.planners if planner.name == "PRM")
    assert prm.uses_sampler and not prm.optimizing and prm.schema_["type"] == "object"
    workspace = client.create_workspace("jobs").id
    client.upload(workspace, [_example().write_problem(tmp_path)])
    request = PlanRequest(planner="PRM", time_limit=5, seed=1)
    started = client.start_job(
        workspace,
        "narrow.env",
        "narrow-mouth.query",
        request,
        out_map="out/r.map",
        out_path="out/p.path",
    )
    assert started.state in (JobState.QUEUED, JobState.RUNNING)
    assert started.files.env.path == "narrow.env" and started.files.out_map == "out/r.map"
    seen: list[JobState] = []
    with pytest.raises(JobTimeoutError):
        client.wait_job(workspace, started.id, timeout=0.0)
    ended = client.wait_job(
        workspace, started.id, on_progress=lambda job: seen.append(job.state), timeout=60
    )
    assert ended.state is JobState.SUCCEEDED and seen[-1] is JobState.SUCCEEDED
    assert isinstance(ended.result, JobResult) and ended.result.solved
    saved = {item.path: item.revision for item in ended.result.files}
    assert saved == {"out/r.map": 1, "out/p.path": 1}
    assert client.download(workspace, "out/p.path").startswith(b"VIZMO_PATH_FILE")
    assert [job.id for job in client.jobs(workspace)] == [started.id]

    with pytest.raises(ApiError) as missing:
        client.start_job(workspace, "nowhere.env", None)
    assert (missing.value.status, missing.value.error) == (404, "not_found")
    with pytest.raises(ApiError) as refused:
        client.cancel_job(workspace, started.id)
    assert refused.value.status == 409


# -- against a real server


@pytest.fixture
def served(tmp_path: Path) -> Iterator[str]:
    """``vizmo serve`` on a free port (the first start seeds the demos): its URL."""
    with vizmo_serve(tmp_path, SERVED_PASSWORD) as server:
        yield server.url
    assert "Traceback" not in server.log.read_text(), tail(server.log)


def test_the_example_and_the_commands_against_a_real_server(served: str, tmp_path: Path) -> None:
    env = {key: value for key, value in os.environ.items() if not key.startswith("VIZMO_")}
    env |= {"VIZMO_URL": served, "VIZMO_ADMIN_PASSWORD": SERVED_PASSWORD}
    out = tmp_path / "out"
    ran = subprocess.run(
        [sys.executable, str(EXAMPLE), "--out", str(out), "--time", "10"],
        env=env,
        capture_output=True,
        timeout=120,
        check=False,
    )
    progress = ran.stderr.decode()
    assert ran.returncode == 0, ran.stdout.decode() + progress
    summary = json.loads(ran.stdout)
    assert summary["state"] == "succeeded" and summary["solved"], summary
    assert "narrow.env" in summary["uploaded"] and "narrow-mouth.query" in summary["uploaded"]
    assert "\rrunning" in progress and "\rsucceeded" in progress, progress
    files = {Path(item["file"]).suffix: Path(item["file"]) for item in summary["saved"]}
    assert set(files) == {".map", ".path"}
    assert read_roadmap(files[".map"]).node_count == summary["nodes"]
    assert len(read_path(files[".path"]).configs[0]) >= 2

    env |= {"VIZMO_REMOTE_CONFIG": str(tmp_path / "remote.json"), "VIZMO_PASSWORD": SERVED_PASSWORD}
    remote_command = [sys.executable, "-m", "vizmo.cli", "remote"]
    login = subprocess.run(
        [*remote_command, "login", served, "--user", "admin"],
        env=env,
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    assert login.returncode == 0, login.stderr
    listed = subprocess.run(
        [*remote_command, "workspaces"],
        env=env,
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    assert listed.returncode == 0, listed.stderr
    names = {item["name"] for item in json.loads(listed.stdout)}
    assert {"narrow", "arm", "maze"} < names and summary["workspace"] in {
        item["id"] for item in json.loads(listed.stdout)
    }
    token = json.loads((tmp_path / "remote.json").read_text())["token"]
    with httpx2.Client(base_url=served, headers={"Authorization": f"Bearer {token}"}) as http:
        names = {item["name"] for item in http.get("/api/v1/auth/tokens").json()}
    assert not any(name.startswith("remote_plan.py") for name in names), names
