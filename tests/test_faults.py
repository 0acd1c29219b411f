"""Faults (issue 8), each on real servers: a Celery worker SIGKILLed mid-job, the API server
restarted mid-job (in Celery mode: the new one follows the workers' jobs to their end; a
local ``vizmo serve`` SIGKILLed: the next start fails its jobs), Redis stopped and started
again mid-job, and the snapshot browser killed mid-picture. Nothing saved is lost, every job
ends (succeeded, or failed with its reason in the record), the API answers a clear 503 while
a dependency is away (never a 500), and the service comes back by itself."""

from __future__ import annotations

import os
import signal
from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

import pytest
from celery.result import AsyncResult

from tests import api_support
from tests.api_support import ADMIN_PASSWORD, API, Api, error_of, files_of, make_app
from tests.servers import RedisServer, alive, processes, stopped, vizmo_serve, wait_until
from tests.test_api_jobs import MAZE, NARROW, maze_files, start, team, wait_finished
from tests.test_api_snapshot import OPENED
from tests.test_jobs_celery import CeleryWorker, wait_planning, wait_running
from vizmo.client import VizmoClient
from vizmo.jobs.celery_app import QUEUE_LOST, WORKER_LOST, create_celery
from vizmo.jobs.manager import RESTARTED
from vizmo.planning.request import PlanRequest
from vizmo.store.tables import JobState

fast_passwords = api_support.fast_passwords
started = api_support.scene_workspace
LONG = {"planner": "PRM", "time_limit": 30}
"""A job that plans until it is stopped (the narrow scene keeps PRM busy)."""
END_TIMEOUT = 60.0
"""Seconds a job may take to end once its fault happened (a lost worker is noticed within
about 10 s)."""


@pytest.fixture(scope="module")
def broker() -> Iterator[RedisServer]:
    """A Redis of this module's own, since its tests stop it."""
    with RedisServer() as server:
        yield server


@pytest.fixture(scope="module")
def worker(broker: RedisServer) -> Iterator[CeleryWorker]:
    with CeleryWorker(broker.url(0)) as started_worker:
        yield started_worker


def celery_app(data: Path, redis_url: str) -> Api:
    return Api(make_app(data, None, jobs="celery", redis_url=redis_url))


def ended(client: Any, workspace: str, job: str) -> dict[str, Any]:
    """The job once it has ended (its fault may take :data:`END_TIMEOUT` to notice)."""
    url = f"{API}/workspaces/{workspace}/jobs/{job}"
    found: dict[str, Any] = {}

    def finished() -> bool:
        found.update(client.get(url).json())
        return found["finished_at"] is not None

    wait_until(finished, timeout=END_TIMEOUT, describe=lambda: f"job {job} to end: {found}")
    return found


def revisions(client: Any, workspace: str) -> dict[str, int]:
    return {path: entry["revision"] for path, entry in files_of(client, workspace).items()}


def assert_saved(client: Any, workspace: str, job: dict[str, Any]) -> None:
    """A job that succeeded, its outputs saved at the revisions it names."""
    assert job["state"] == "succeeded", job["error"]
    listed = revisions(client, workspace)
    for saved in job["result"]["files"]:
        assert listed[saved["path"]] == saved["revision"]


def test_a_killed_worker_fails_its_job_and_a_new_worker_takes_the_next(
    tmp_path: Path, broker: RedisServer, fast_passwords: None
) -> None:
    url = broker.url(1)  # not the module's worker's: only the victim may take these jobs
    with celery_app(tmp_path / "data", url) as api, CeleryWorker(url) as victim:
        workspace, _alice, bob, _carol = team(api)
        job = start(bob, workspace, **NARROW, request=LONG)
        process = wait_running(victim, bob, workspace, job["id"])
        os.kill(victim.pid, signal.SIGKILL)
        failed = ended(bob, workspace, job["id"])
        assert failed["state"] == "failed" and failed["error"] == WORKER_LOST
        wait_until(lambda: not alive(process), timeout=10, describe="the job to die with it")

        with CeleryWorker(url):
            job = start(bob, workspace, **MAZE, request={"planner": "RRTConnect", "seed": 7})
            assert_saved(bob, workspace, wait_finished(bob, workspace, job["id"]))


def test_a_restarted_server_follows_the_jobs_the_workers_run_to_their_end(
    tmp_path: Path, worker: CeleryWorker, fast_passwords: None
) -> None:
    """The server stops while the workers run two jobs. One ends while no server listens
    (its outcome waits in Redis); one is still running when the new server starts (or ends
    just before: either way the new server must record it and save its files)."""
    data = tmp_path / "data"
    with celery_app(data, worker.redis_url) as first:
        workspace, _alice, bob, _carol = team(first)
        before = revisions(bob, workspace)
        request = {"planner": "RRTstar", "seed": 3}  # optimizing: plans for its whole limit
        long = start(bob, workspace, **MAZE, request={**request, "time_limit": 8})
        wait_planning(bob, workspace, long["id"])
        short = start(bob, workspace, **MAZE, request={**request, "seed": 4, "time_limit": 2})
    outcome = AsyncResult(short["id"], app=create_celery(worker.redis_url))
    wait_until(outcome.ready, timeout=30, describe="the short job to end")

    with celery_app(data, worker.redis_url) as second:
        bob = second.token_client("bob")
        for job in (short, long):
            assert_saved(bob, workspace, ended(bob, workspace, job["id"]))
        after = revisions(bob, workspace)
    assert {path: after[path] for path in before} == before  # what was saved is still there


def test_redis_stopped_and_started_again_mid_job(
    tmp_path: Path, broker: RedisServer, worker: CeleryWorker, fast_passwords: None
) -> None:
    """This Redis keeps nothing on disk, so it comes back empty: the running job goes on in
    its worker and ends succeeded; a job queued before the outage is gone from the queue and
    fails saying so; while Redis is away, starting or stopping a job is a 503."""
    with celery_app(tmp_path / "data", worker.redis_url) as api:
        workspace, _alice, bob, _carol = team(api)
        base = f"{API}/workspaces/{workspace}"
        running = start(bob, workspace, **MAZE, request={"planner": "RRTstar", "time_limit": 6})
        wait_planning(bob, workspace, running["id"])
        with stopped(broker):
            refused = error_of(bob.post(f"{base}/jobs", json=MAZE), 503)
            assert refused["error"] == "unavailable" and "could not be queued" in refused["message"]
            never = ended(bob, workspace, refused["detail"]["job_id"])
            assert never["state"] == "failed" and never["error"] == refused["message"]
            assert (
                "unreachable"
                in error_of(bob.post(f"{base}/jobs/{running['id']}/cancel"), 503)["message"]
            )
            assert bob.get(f"{base}/jobs").status_code == 200
        assert_saved(bob, workspace, ended(bob, workspace, running["id"]))

        job = start(bob, workspace, **MAZE, request={"planner": "RRTConnect", "seed": 7})
        assert_saved(bob, workspace, ended(bob, workspace, job["id"]))


def test_a_job_lost_from_the_queue_fails_saying_so(
    tmp_path: Path, broker: RedisServer, fast_passwords: None
) -> None:
    """No worker serves this database, so the jobs wait in Redis's queue, which a restart
    of Redis (keeping nothing on disk) empties. A queued job cancelled while Redis is away
    is cancelled at once (no worker can have it) and stays so."""
    with celery_app(tmp_path / "data", broker.url(2)) as api:
        workspace, _alice, bob, _carol = team(api)
        job, dropped = start(bob, workspace, **MAZE), start(bob, workspace, **MAZE)
        with stopped(broker):
            cancelled = bob.post(f"{API}/workspaces/{workspace}/jobs/{dropped['id']}/cancel")
            assert cancelled.status_code == 200 and cancelled.json()["state"] == "cancelled"
        lost = ended(bob, workspace, job["id"])
        assert lost["state"] == "failed" and lost["error"] == QUEUE_LOST
        assert ended(bob, workspace, dropped["id"])["state"] == "cancelled"


def test_a_killed_local_server_fails_its_jobs_at_the_next_start_and_keeps_every_file(
    tmp_path: Path,
) -> None:
    def saved(vizmo: VizmoClient) -> dict[str, int]:
        return {entry.path: entry.revision for entry in vizmo.files(workspace)}

    def planning() -> bool:
        found = vizmo.job(workspace, job.id)
        return found.state is JobState.RUNNING and bool(found.progress and found.progress.nodes)

    with vizmo_serve(tmp_path, ADMIN_PASSWORD) as served, VizmoClient(served.url, None) as vizmo:
        vizmo.login("admin", ADMIN_PASSWORD)
        workspace = vizmo.create_workspace("faults").id
        vizmo.upload(workspace, maze_files())
        before = saved(vizmo)
        job = vizmo.start_job(
            workspace, **MAZE, request=PlanRequest(planner="RRTstar", time_limit=30)
        )
        wait_until(planning, timeout=30, describe="the job to plan")
        (process,) = processes(b"spawn_main", parent=served.process.pid)
        served.process.kill()
        served.process.wait()
    wait_until(lambda: not alive(process), timeout=10, describe="the job to die with it")

    with vizmo_serve(tmp_path, ADMIN_PASSWORD) as again, VizmoClient(again.url, None) as vizmo:
        vizmo.login("admin", ADMIN_PASSWORD)
        failed = vizmo.job(workspace, job.id)
        assert failed.state is JobState.FAILED and failed.error == RESTARTED
        assert saved(vizmo) == before
        job = vizmo.start_job(workspace, **MAZE, request=PlanRequest(planner="RRTConnect", seed=7))
        done = vizmo.wait_job(workspace, job.id, timeout=END_TIMEOUT)
        assert done.state is JobState.SUCCEEDED and done.result is not None, done.error
        assert {f.path: f.revision for f in done.result.files}.items() <= saved(vizmo).items()


def test_a_killed_snapshot_browser_gives_a_picture_or_a_503_and_the_next_one_works(
    started: tuple[Api, Any, str],
) -> None:
    """Chromium is killed as a picture is asked for: cold (while it starts), warm, and warm
    twice (the second time as the renderer starts it again for the picture's retry)."""
    api, client, workspace = started
    marker = api.app.state.services.renderer().marker.encode()
    url = f"{API}/workspaces/{workspace}/snapshot"

    def kill_chromium(before: frozenset[int] = frozenset()) -> frozenset[int]:
        """SIGKILL this renderer's Chromium once one runs that is not one of ``before``."""
        wait_until(lambda: bool(set(processes(marker)) - before), timeout=30, describe="a Chromium")
        killed = frozenset(processes(marker))
        for pid in killed:
            os.kill(pid, signal.SIGKILL)
        return killed

    for width, kills in ((320, 1), (330, 1), (340, 2)):  # a new size is never in the cache
        with ThreadPoolExecutor(max_workers=1) as asking:
            answer = asking.submit(client.get, url, params={**OPENED, "width": width})
            killed = kill_chromium()
            if kills == 2:
                kill_chromium(killed)
            response = answer.result(timeout=120)
        if response.status_code != 200:
            assert error_of(response, 503)["error"] == "no_renderer"
        else:
            assert response.content.startswith(b"\x89PNG")
        again = client.get(url, params={**OPENED, "width": width, "height": 200})
        assert again.status_code == 200 and again.content.startswith(b"\x89PNG"), again.text
