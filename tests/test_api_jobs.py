"""Planner jobs through the API: start one, follow it on the WebSocket (``job_progress`` at
least every 0.5 s, then ``job_finished``), find its roadmap and path saved as revisions,
cancel one, refuse bad requests, and fail the jobs a stopped server left behind. The jobs
run for real, each in a process of its own."""

from __future__ import annotations

import itertools
import tempfile
import time
from collections.abc import Callable, Iterator
from datetime import datetime
from pathlib import Path
from typing import Any

import pytest
from fastapi.testclient import TestClient

from tests import api_support
from tests.api_support import (
    API,
    Api,
    connect,
    download,
    error_of,
    files_of,
    make_app,
    receive_until,
    scene_files,
    upload,
)
from vizmo.collision import CollisionWorld, check_batch
from vizmo.demo.scenes import maze, write_demo
from vizmo.formats import roadmap as roadmap_format
from vizmo.formats.registry import read_environment, read_path
from vizmo.jobs.manager import RESTARTED
from vizmo.jobs.records import JobFileRef, JobFiles
from vizmo.planning.catalog import CatalogError, planner_spec, validate_params
from vizmo.planning.request import PlanRequest
from vizmo.scene import decode_roadmap
from vizmo.store import accounts
from vizmo.store import jobs as stored

database_url = api_support.database_url
fast_passwords = api_support.fast_passwords
api = api_support.api

MAZE: dict[str, Any] = {"env": "maze/maze.env", "query": "maze/maze.query"}
NARROW: dict[str, Any] = {"env": "scene/narrow.env", "query": "scene/narrow.query"}
PROGRESS_INTERVAL = 0.5
SLACK = 0.1
"""Event timestamps are taken in the database transaction, a little after the report."""
JOB_TIMEOUT = 30.0


@pytest.fixture
def sqlite_api(tmp_path: Path, fast_passwords: None) -> Iterator[Api]:
    """The app on SQLite only (the tests that need no second database)."""
    with Api(make_app(tmp_path / "data", None)) as started:
        yield started


def maze_files() -> dict[str, bytes]:
    with tempfile.TemporaryDirectory() as folder:
        return {f"maze/{p.name}": p.read_bytes() for p in write_demo(maze(), Path(folder))}


def team(api: Api) -> tuple[str, TestClient, TestClient, TestClient]:
    """A workspace of alice (owner) with bob (editor) and carol (viewer), holding the maze
    and the narrow scene; their clients."""
    alice, bob, carol = (api.token_client(name) for name in ("alice", "bob", "carol"))
    workspace = api.create_workspace(alice, "planning")
    api.add_member(alice, workspace, "bob", "editor")
    api.add_member(alice, workspace, "carol", "viewer")
    scene = {f"scene/{name}": content for name, content in scene_files().items()}
    assert upload(alice, workspace, {**maze_files(), **scene}).status_code == 201
    return workspace, alice, bob, carol


def start(client: TestClient, workspace: str, **body: Any) -> dict[str, Any]:
    response = client.post(f"{API}/workspaces/{workspace}/jobs", json=body)
    assert response.status_code == 201, response.text
    job: dict[str, Any] = response.json()
    return job


def wait_finished(client: TestClient, workspace: str, job: str) -> dict[str, Any]:
    deadline = time.monotonic() + JOB_TIMEOUT
    while time.monotonic() < deadline:
        found: dict[str, Any] = client.get(f"{API}/workspaces/{workspace}/jobs/{job}").json()
        if found["finished_at"] is not None:
            return found
        time.sleep(0.05)
    pytest.fail(f"job {job} did not end within {JOB_TIMEOUT:g} s")


def job_event(kind: str, job: str) -> Callable[[dict[str, Any]], bool]:
    def wanted(message: dict[str, Any]) -> bool:
        return bool(
            message["type"] == "event"
            and message["kind"] == kind
            and message["payload"]["job_id"] == job
        )

    return wanted


def test_a_job_runs_and_saves_its_roadmap_and_path(api: Api, tmp_path: Path) -> None:
    workspace, _alice, bob, carol = team(api)
    with connect(carol, f"/ws/workspaces/{workspace}") as socket:
        job = start(bob, workspace, **MAZE, request={"planner": "rrtconnect", "seed": 7})
        assert job["state"] in ("queued", "running") and job["owner"] == "bob"
        assert job["request"]["planner"] == "RRTConnect"  # as the catalog spells it
        assert job["files"]["env"] == {"path": "maze/maze.env", "revision": 1}
        assert job["files"]["query"] == {"path": "maze/maze.query", "revision": 1}
        assert {m["path"] for m in job["files"]["meshes"]} == {"maze/robot.g", "maze/wall.g"}
        assert job["files"]["out_map"] == "maze/maze-RRTConnect-7.map"
        assert job["files"]["out_path"] == "maze/maze-RRTConnect-7.path"
        assert job["command"].startswith(
            "vizmo plan maze/maze.env --query maze/maze.query --planner RRTConnect"
        )
        assert (
            "--seed 7" in job["command"]
            and "--out-map maze/maze-RRTConnect-7.map" in job["command"]
        )
        running, _ = receive_until(socket, job_event("job_progress", job["id"]), 20)
        assert running["payload"]["state"] == "running"
        assert set(running["payload"]["progress"]) == {
            "elapsed",
            "nodes",
            "edges",
            "components",
            "collision_checks",
            "runs_done",
            "runs_total",
        }
        assert running["payload"]["progress"]["runs_total"] == 0  # no benchmark
        finished, skipped = receive_until(socket, job_event("job_finished", job["id"]), 20)
    payload = finished["payload"]
    assert finished["actor"] == "bob"
    assert payload["state"] == "succeeded" and payload["error"] is None
    saved = {"maze/maze-RRTConnect-7.map": 1, "maze/maze-RRTConnect-7.path": 1}
    assert {f["path"]: f["revision"] for f in payload["files"]} == saved
    changed = [m for m in skipped if m["kind"] == "files_changed"]
    assert len(changed) == 1 and changed[0]["actor"] == "bob"

    done = carol.get(f"{API}/workspaces/{workspace}/jobs/{job['id']}").json()
    assert done["state"] == "succeeded" and done["error"] is None
    result = done["result"]
    assert result["solved"] and result["exact"] and result["nodes"] >= 2
    assert result["files"] == payload["files"]
    assert done["started_at"] is not None and done["finished_at"] is not None
    assert datetime.fromisoformat(done["finished_at"]) >= datetime.fromisoformat(done["started_at"])
    assert done["progress"]["elapsed"] > 0

    listed = files_of(carol, workspace)
    for path in saved:
        assert listed[path]["author"] == "bob"
        assert listed[path]["message"] == f"planner job {job['id']}: RRTConnect seed 7"
    for name, content in maze_files().items():
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_bytes(content)
    environment = read_environment(tmp_path / "maze/maze.env")
    for path in saved:
        (tmp_path / path).write_bytes(download(carol, workspace, path).content)
    motion = read_path(tmp_path / "maze/maze-RRTConnect-7.path", environment=environment)
    assert check_batch(CollisionWorld(environment), motion.configs, names=False).valid.all()
    graph = roadmap_format.read(tmp_path / "maze/maze-RRTConnect-7.map", environment=environment)
    assert graph.node_count == result["nodes"]

    buffer = carol.get(f"{API}/workspaces/{workspace}/jobs/{job['id']}/roadmap")
    assert buffer.status_code == 200
    assert buffer.headers["content-type"] == "application/octet-stream"
    positions, _edges, _components = decode_roadmap(buffer.content)
    assert len(positions) == result["nodes"]

    jobs = carol.get(f"{API}/workspaces/{workspace}/jobs").json()
    assert [j["id"] for j in jobs] == [job["id"]]


def test_progress_every_half_second_roadmap_while_running_and_cancel(sqlite_api: Api) -> None:
    workspace, _alice, bob, carol = team(sqlite_api)
    base = f"{API}/workspaces/{workspace}"
    with connect(carol, f"/ws/workspaces/{workspace}") as socket:
        job = start(bob, workspace, **NARROW, request={"planner": "PRM", "time_limit": 30})
        progress: list[dict[str, Any]] = []
        while len(progress) < 6 or progress[-1]["payload"]["progress"]["nodes"] == 0:
            event, _ = receive_until(socket, job_event("job_progress", job["id"]), 20)
            progress.append(event)
        stamps = [datetime.fromisoformat(e["created_at"]).timestamp() for e in progress[1:]]
        gaps = [b - a for a, b in itertools.pairwise(stamps)]
        assert max(gaps) < PROGRESS_INTERVAL + SLACK, gaps
        assert progress[-1]["payload"]["progress"]["nodes"] > 0
        running = carol.get(f"{base}/jobs/{job['id']}").json()
        assert running["state"] == "running" and running["progress"]["nodes"] > 0

        snapshot = carol.get(f"{base}/jobs/{job['id']}/roadmap")
        assert snapshot.status_code == 200, snapshot.text
        assert len(decode_roadmap(snapshot.content)[0]) > 0

        assert error_of(carol.post(f"{base}/jobs/{job['id']}/cancel"), 403)
        asked = time.monotonic()
        cancelled = bob.post(f"{base}/jobs/{job['id']}/cancel")
        assert time.monotonic() - asked < 1.0
        assert cancelled.status_code == 200, cancelled.text
        assert cancelled.json()["state"] == "cancelled"
        finished, _ = receive_until(socket, job_event("job_finished", job["id"]))
        assert finished["payload"]["state"] == "cancelled"
        assert finished["payload"]["files"] == []
    again = bob.post(f"{base}/jobs/{job['id']}/cancel")
    assert error_of(again, 409)["error"] == "conflict"
    assert not any(path.startswith("scene/narrow-PRM") for path in files_of(bob, workspace))


def test_bad_requests_are_refused(sqlite_api: Api) -> None:
    workspace, _alice, bob, carol = team(sqlite_api)
    url = f"{API}/workspaces/{workspace}/jobs"

    def refused(status: int, *, client: TestClient = bob, **body: Any) -> str:
        message: str = error_of(client.post(url, json=body), status)["message"]
        return message

    with pytest.raises(CatalogError) as unknown:
        planner_spec("Nonesuch")
    assert refused(422, **MAZE, request={"planner": "Nonesuch"}) == str(unknown.value)
    with pytest.raises(CatalogError) as bad_param:
        validate_params(planner_spec("PRM"), {"no_such_param": 1})
    assert refused(422, **MAZE, request={"params": {"no_such_param": 1}}) == str(bad_param.value)
    assert "sampler" in refused(422, **MAZE, request={"sampler": "nonesuch"})
    assert "time_limit" in refused(422, **MAZE, request={"time_limit": -1})
    assert "no query 3" in refused(422, **MAZE, request={"query": 3})
    assert "holds no query" in refused(422, env="maze/maze.env")
    assert "replace a file the job reads" in refused(422, **MAZE, out_map="maze/maze.query")
    assert "missing.env" in refused(404, env="maze/missing.env", query="maze/maze.query")
    assert "missing.query" in refused(404, env="maze/maze.env", query="maze/missing.query")
    assert "old.map" in refused(404, **MAZE, map="maze/old.map")
    assert refused(403, client=carol, **MAZE)
    assert carol.get(url).json() == []


def test_a_job_continues_from_a_roadmap(sqlite_api: Api) -> None:
    workspace, _alice, bob, _carol = team(sqlite_api)
    request = {"planner": "PRM", "seed": 3, "time_limit": 5}
    first = start(bob, workspace, **MAZE, request=request, out_map="runs/first.map")
    first = wait_finished(bob, workspace, first["id"])
    assert first["state"] == "succeeded", first["error"]
    second = start(
        bob,
        workspace,
        **MAZE,
        map="runs/first.map",
        request={**request, "seed": 4},
        out_map="runs/first.map",
    )
    assert second["files"]["map"] == {"path": "runs/first.map", "revision": 1}
    assert "--map runs/first.map" in second["command"]
    second = wait_finished(bob, workspace, second["id"])
    assert second["state"] == "succeeded", second["error"]
    assert second["result"]["nodes"] >= first["result"]["nodes"]
    saved = {f["path"]: f["revision"] for f in second["result"]["files"]}
    assert saved["runs/first.map"] == 2  # a new revision of the map it continued


def test_jobs_a_stopped_server_left_fail_on_the_next_start(
    tmp_path: Path, fast_passwords: None
) -> None:
    data = tmp_path / "data"
    with Api(make_app(data, None)) as first:
        alice = first.token_client("alice")
        workspace = first.create_workspace(alice)
        services = first.app.state.services
        with services.db.write() as session:
            owner = accounts.user_by_name(session, "alice")
            for job_id, running in (("left-queued", False), ("left-running", True)):
                stored.create(
                    session,
                    job_id=job_id,
                    workspace_id=workspace,
                    owner=owner,
                    request=PlanRequest(seed=1).model_dump(mode="json"),
                    files=JobFiles(
                        env=JobFileRef(path="a.env", revision=1),
                        out_map="a.map",
                        out_path="a.path",
                    ).model_dump(mode="json"),
                    command="vizmo plan a.env --planner PRM",
                )
                if running:
                    stored.mark_running(session, job_id)
    with Api(make_app(data, None)) as second:
        alice = second.token_client("alice")
        base = f"{API}/workspaces/{workspace}"
        for job_id in ("left-queued", "left-running"):
            found = alice.get(f"{base}/jobs/{job_id}").json()
            assert found["state"] == "failed" and found["error"] == RESTARTED
        events = alice.get(f"{base}/events").json()
        ended = [e["payload"]["job_id"] for e in events if e["type"] == "job_finished"]
        assert sorted(ended) == ["left-queued", "left-running"]


def test_the_planner_catalog(sqlite_api: Api) -> None:
    anonymous = sqlite_api.anonymous().get(f"{API}/planners")
    assert error_of(anonymous, 401)
    catalog = sqlite_api.token_client("alice").get(f"{API}/planners").json()
    planners = {p["name"]: p for p in catalog["planners"]}
    assert {"PRM", "RRTConnect", "RRTstar"} <= set(planners)
    prm = planners["PRM"]
    assert set(prm) == {"name", "description", "optimizing", "uses_sampler", "schema"}
    assert prm["uses_sampler"] and not prm["optimizing"] and planners["RRTstar"]["optimizing"]
    assert prm["schema"]["type"] == "object" and "max_nearest_neighbors" in str(prm["schema"])
    samplers = {s["name"]: s for s in catalog["samplers"]}
    assert "uniform" in samplers and set(samplers["gaussian"]) == {"name", "description", "schema"}


# --- benchmarks ----------------------------------------------------------------------------


def test_a_benchmark_job_saves_its_rows_and_ompl_log(sqlite_api: Api) -> None:
    workspace, _alice, bob, carol = team(sqlite_api)
    runs = [{"planner": "RRTConnect", "time_limit": 5}, {"planner": "prm", "time_limit": 5}]
    body = {**MAZE, "runs": runs, "seeds": [1, 2], "out_csv": "bench/maze.csv"}
    with connect(carol, f"/ws/workspaces/{workspace}") as socket:
        response = bob.post(f"{API}/workspaces/{workspace}/benchmarks", json=body)
        assert response.status_code == 201, response.text
        job = response.json()
        assert job["kind"] == "benchmark" and job["request"] is None
        assert [r["planner"] for r in job["benchmark"]["runs"]] == ["RRTConnect", "PRM"]
        assert job["command"].count("vizmo plan") == 4 and "--seed 2" in job["command"]
        progressed, _ = receive_until(
            socket,
            lambda m: (
                job_event("job_progress", job["id"])(m)
                and m["payload"]["progress"]["runs_done"] > 0
            ),
            JOB_TIMEOUT,
        )
        assert progressed["payload"]["progress"]["runs_total"] == 4
        finished, _ = receive_until(socket, job_event("job_finished", job["id"]), JOB_TIMEOUT)
    assert finished["payload"]["state"] == "succeeded", finished["payload"]["error"]
    ended = wait_finished(carol, workspace, job["id"])
    result = ended["result"]
    assert result["runs"] == 4 and result["errors"] == 0
    assert [s["label"] for s in result["summary"]] == ["RRTConnect", "PRM"]
    assert all(s["runs"] == 2 and s["success_rate"] == 1.0 for s in result["summary"])
    log_name = ended["files"]["out_log"]
    assert log_name.startswith("maze/maze-benchmark-") and log_name.endswith(".log")
    assert {f["path"] for f in result["files"]} == {"bench/maze.csv", log_name}

    rows = download(carol, workspace, "bench/maze.csv").text.splitlines()
    assert len(rows) == 1 + 4 and rows[0].startswith("config,")
    log = download(carol, workspace, log_name).text
    assert log.startswith("OMPL version") and "2 planners" in log
    history = carol.get(f"{API}/workspaces/{workspace}/history/bench/maze.csv").json()
    assert history[0]["message"].startswith(f"benchmark job {job['id']}: 2 configurations")


def test_bad_benchmark_requests_are_refused(sqlite_api: Api) -> None:
    workspace, _alice, bob, carol = team(sqlite_api)
    url = f"{API}/workspaces/{workspace}/benchmarks"
    runs = [{"planner": "RRTConnect", "time_limit": 1}]

    def refused(status: int, *, client: TestClient = bob, **body: Any) -> str:
        message: str = error_of(client.post(url, json={**MAZE, **body}), status)["message"]
        return message

    assert "Nonesuch" in refused(422, runs=[{"planner": "Nonesuch"}], seeds=[1])
    assert "out of range" in refused(422, runs=runs, seeds=[0])
    assert "a benchmark may hold 1000" in refused(422, runs=runs * 2, seeds=list(range(1, 502)))
    assert "no query 4" in refused(422, runs=runs, seeds=[1], query_index=4)
    assert "share a file" in refused(422, runs=runs, seeds=[1], out_csv="a.x", out_log="a.x")
    assert refused(422, runs=[], seeds=[1])
    assert refused(403, client=carol, runs=runs, seeds=[1])
