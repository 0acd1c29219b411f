"""``vizmo serve`` as a real process: it starts (seeding the demo workspaces on the first
start), answers over HTTP, and stops cleanly on SIGTERM."""

from __future__ import annotations

import json
import signal
from collections.abc import Iterator
from pathlib import Path

import httpx2
import pytest

from tests.servers import Served, tail, vizmo_serve

PASSWORD = "serve-admin-password"


@pytest.fixture
def served(tmp_path: Path) -> Iterator[Served]:
    with vizmo_serve(tmp_path, PASSWORD) as server:
        yield server
    process, log = server.process, server.log
    # uvicorn shuts down, then re-raises the signal so the exit status tells of it
    assert process.returncode in (0, -signal.SIGTERM), f"exit {process.returncode}:\n{tail(log)}"
    text = log.read_text()
    assert "Application shutdown complete" in text and "Traceback" not in text, tail(log)


def test_serve_answers_over_http(served: Served) -> None:
    with httpx2.Client(base_url=served.url, timeout=30) as client:
        health = client.get("/api/v1/health")
        assert health.json()["status"] == "ok" and health.json()["database"] == "sqlite"
        assert client.get("/api/v1/workspaces").status_code == 401

        login = client.post("/api/v1/auth/login", json={"username": "admin", "password": PASSWORD})
        assert login.status_code == 200, login.text
        assert client.cookies.get("vizmo_session") and client.cookies.get("vizmo_csrf")
        client.headers["X-CSRF-Token"] = client.cookies["vizmo_csrf"]

        demos = client.get("/api/v1/workspaces").json()
        assert sorted(item["name"] for item in demos) == ["arm", "crossing", "maze", "narrow"]
        assert all(item["role"] == "owner" for item in demos)
        for demo in demos:
            listed = client.get(f"/api/v1/workspaces/{demo['id']}/files").json()
            names = {item["path"] for item in listed}
            assert "vizmo-scene.json" in names and f"{demo['name']}.env" in names
            assert f"{demo['name']}.query" in names
        narrow = next(item for item in demos if item["name"] == "narrow")
        files = client.get(f"/api/v1/workspaces/{narrow['id']}/files").json()
        suffixes = {Path(item["path"]).suffix for item in files}
        assert {".env", ".map", ".path", ".query", ".json"} <= suffixes
        scene = client.get(f"/api/v1/workspaces/{narrow['id']}/files/vizmo-scene.json")
        opens = json.loads(scene.content)["open"]
        assert opens == {
            "env": "narrow.env",
            "map": "narrow.map",
            "path": "narrow.path",
            "query": "narrow.query",
        }

        created = client.post("/api/v1/workspaces", json={"name": "smoke"})
        assert created.status_code == 201, created.text
        workspace = created.json()["id"]
        uploaded = client.post(
            f"/api/v1/workspaces/{workspace}/files",
            files=[
                ("files", ("env/a.env", b"first", "application/octet-stream")),
                ("files", ("b.txt", b"second", "text/plain")),
            ],
        )
        assert uploaded.status_code == 201, uploaded.text
        listed = client.get(f"/api/v1/workspaces/{workspace}/files").json()
        assert [item["path"] for item in listed] == ["b.txt", "env/a.env"]
        got = client.get(f"/api/v1/workspaces/{workspace}/files/env/a.env")
        assert got.status_code == 200 and got.content == b"first"

        openapi = client.get("/api/v1/openapi.json")
        assert openapi.status_code == 200
        assert "/api/v1/workspaces/{workspace_id}/files" in openapi.json()["paths"]
        docs = client.get("/api/v1/docs")
        assert docs.status_code == 200 and docs.headers["content-type"].startswith("text/html")
        assert "swagger" in docs.text.lower()
