"""Planner jobs on Celery (``VIZMO_JOBS=celery``): a real Redis (tests/servers.py) and a real
worker (``vizmo worker``, a process of its own), driven through the API: a job runs end to end
and saves its files, a cancel stops it within a second, and a job whose process is killed
fails alone while the worker goes on with the next."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
import uuid
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

import pytest

from tests import api_support
from tests.api_support import API, Api, connect, files_of, make_app, receive_until
from tests.servers import RedisServer, ServerProcess, alive, processes, wait_until
from tests.test_api_jobs import MAZE, NARROW, job_event, start, team, wait_finished
from vizmo.jobs.celery_app import create_celery

fast_passwords = api_support.fast_passwords

CANCEL_LATENCY = 1.0
WORKER_DB = 0
"""The Redis database of this module's worker (broker, results, progress, cancel flags)."""


class CeleryWorker(ServerProcess):
    """``vizmo worker`` on a Redis, as docker-compose.yml runs it. SIGQUIT stops it at once
    (a cold shutdown: a warm one would wait for the running jobs)."""

    name = "celery-worker"
    stop_signal = signal.SIGQUIT
    startup_timeout = 60.0

    def __init__(self, redis_url: str) -> None:
        super().__init__()
        self.redis_url = redis_url
        self.node = f"vizmo-test-{uuid.uuid4().hex[:8]}@localhost"

    def prepare(self) -> None:
        """The worker needs no files: its broker holds everything."""

    def command(self) -> list[str]:
        vizmo = Path(sys.executable).with_name("vizmo")
        return [str(vizmo), "worker", "--concurrency", "2", "--hostname", self.node]

    def spawn(
        self, argv: Sequence[str], *, env: Mapping[str, str] | None = None
    ) -> subprocess.Popen[bytes]:
        return super().spawn(argv, env={"VIZMO_REDIS_URL": self.redis_url, **(env or {})})

    def ready(self) -> bool:
        return b" ready." in self.log_path.read_bytes()

    @property
    def pid(self) -> int:
        assert self.process is not None
        return self.process.pid

    def job_processes(self) -> list[int]:
        """The job processes the worker runs now (its children started by ``spawn``)."""
        return processes(b"spawn_main", parent=self.pid)


@pytest.fixture(scope="module")
def worker(redis_server: RedisServer) -> Iterator[CeleryWorker]:
    redis_server.flush(WORKER_DB)
    with CeleryWorker(redis_server.url(WORKER_DB)) as started:
        replies = create_celery(started.redis_url).control.ping([started.node], timeout=5.0)
        assert replies, "the worker does not answer"
        yield started


@pytest.fixture
def celery_api(tmp_path: Path, worker: CeleryWorker, fast_passwords: None) -> Iterator[Api]:
    app = make_app(tmp_path / "data", None, jobs="celery", redis_url=worker.redis_url)
    with Api(app) as started:
        yield started


def wait_planning(client: Any, workspace: str, job: str) -> None:
    """Wait until the job runs and reports nodes (through ``client``, of any server)."""

    def planning() -> bool:
        found = client.get(f"{API}/workspaces/{workspace}/jobs/{job}").json()
        return bool(found["state"] == "running" and (found["progress"] or {}).get("nodes", 0))

    wait_until(planning, timeout=30, describe=f"job {job} to plan")


def wait_running(worker: CeleryWorker, client: Any, workspace: str, job: str) -> int:
    """The job's process, once the job reports nodes (the worker's only job)."""
    wait_planning(client, workspace, job)
    found = worker.job_processes()
    assert len(found) == 1, found
    return found[0]


def test_jobs_on_a_celery_worker(celery_api: Api, worker: CeleryWorker) -> None:
    """One test, so that one worker serves it all (xdist would start one per process)."""
    workspace, _alice, bob, carol = team(celery_api)
    base = f"{API}/workspaces/{workspace}"

    # A job whose process is killed fails, with the signal named; the worker lives on.
    job = start(bob, workspace, **NARROW, request={"planner": "PRM", "time_limit": 30})
    os.kill(wait_running(worker, bob, workspace, job["id"]), signal.SIGKILL)
    failed = wait_finished(bob, workspace, job["id"])
    assert failed["state"] == "failed"
    assert failed["error"].startswith("the planner process died with signal 9 (SIGKILL)")
    assert worker.process is not None and worker.process.poll() is None

    # A cancel stops a running job within a second.
    job = start(bob, workspace, **NARROW, request={"planner": "PRM", "time_limit": 30})
    process = wait_running(worker, bob, workspace, job["id"])
    asked = time.monotonic()
    cancelled = bob.post(f"{base}/jobs/{job['id']}/cancel")
    assert cancelled.status_code == 200, cancelled.text
    assert cancelled.json()["state"] == "cancelled"
    wait_until(lambda: not alive(process), timeout=CANCEL_LATENCY, describe="the job to stop")
    assert time.monotonic() - asked < CANCEL_LATENCY + 0.5
    assert worker.job_processes() == []

    # The next job runs end to end: progress and the end on the WebSocket, files saved.
    with connect(carol, f"/ws/workspaces/{workspace}") as socket:
        job = start(bob, workspace, **MAZE, request={"planner": "RRTConnect", "seed": 7})
        running, _ = receive_until(socket, job_event("job_progress", job["id"]), 20)
        assert running["payload"]["state"] == "running"
        finished, _ = receive_until(socket, job_event("job_finished", job["id"]), 30)
    assert finished["payload"]["state"] == "succeeded", finished["payload"]["error"]
    done = wait_finished(carol, workspace, job["id"])
    assert done["state"] == "succeeded" and done["result"]["solved"]
    listed = files_of(carol, workspace)
    for saved in done["result"]["files"]:
        assert listed[saved["path"]]["revision"] == saved["revision"]
        assert listed[saved["path"]]["author"] == "bob"
    roadmap = carol.get(f"{base}/jobs/{job['id']}/roadmap")
    assert roadmap.status_code == 200 and roadmap.content[:4] == b"VZRM"
