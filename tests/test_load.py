"""``vizmo.client.load`` and ``vizmo load`` against a real ``vizmo serve``: a short run does
every action without an error, every socket hears every broadcast, and the run leaves
neither its workspace nor its tokens behind. (How fast is the bench's business:
bench/bench_load.py.)"""

from __future__ import annotations

import asyncio
import json
from collections.abc import Iterator
from pathlib import Path

import httpx2
import pytest

from tests.api_support import make_app
from tests.servers import Served, vizmo_serve
from vizmo import cli
from vizmo.client import load
from vizmo.client.load import ACTIONS, run

PASSWORD = "load-admin-password"
DEMOS = {"narrow", "maze", "arm", "crossing"}


@pytest.fixture(scope="module")
def served(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Served]:
    with vizmo_serve(tmp_path_factory.mktemp("load"), PASSWORD) as started:
        yield started


def test_the_routes_it_calls_beyond_the_clients_are_the_apps(tmp_path: Path) -> None:
    paths = make_app(tmp_path, None).openapi()["paths"]
    for route in (load.SCENE, load.SNAPSHOT, load.EXPORT, load.IMPORT, load.DELETE_WORKSPACE):
        operation = paths.get("/api/v1" + route.path, {}).get(route.method.lower())
        assert operation is not None, f"{route.method} {route.path} is not in the OpenAPI document"
        assert str(route.status) in operation["responses"], f"{route.method} {route.path}"


def leftovers(url: str) -> tuple[set[str], list[object]]:
    """The admin's workspaces and live API tokens."""
    with httpx2.Client(base_url=f"{url}/api/v1") as http:
        http.post("/auth/login", json={"username": "admin", "password": PASSWORD})
        names = {w["name"] for w in http.get("/workspaces").json()}
        return names, http.get("/auth/tokens").json()


def test_a_short_run_does_everything_without_an_error(served: Served) -> None:
    report = asyncio.run(
        run(
            served.url,
            "admin",
            PASSWORD,
            users=5,
            seconds=8,
            sockets=20,
            broadcasts=3,
            think=0.5,
            weights=dict.fromkeys(ACTIONS, 1.0),
        )
    )
    assert report.errors == [], report.summary()
    assert report.load is not None and report.fanout is not None
    assert all(report.load.latencies[action] for action in ACTIONS), report.summary()
    fanout = report.fanout
    assert (fanout.connected, fanout.broadcasts, fanout.missed) == (20, 3, 0)
    assert len(fanout.latencies) == 20 * 3
    assert leftovers(served.url) == (DEMOS, [])


def test_the_command_prints_the_figures_and_refuses_a_wrong_password(
    served: Served, capsys: pytest.CaptureFixture[str]
) -> None:
    tiny = ["--users", "2", "--seconds", "1", "--sockets", "2", "--broadcasts", "1"]
    assert cli.main(["load", served.url, "--password", PASSWORD, *tiny]) == 0
    printed = json.loads(capsys.readouterr().out)
    assert printed["ok"] and printed["fanout"]["connected"] == 2
    assert cli.main(["load", served.url, "--password", "wrong", *tiny]) == 2
    assert "wrong user name or password" in capsys.readouterr().err
