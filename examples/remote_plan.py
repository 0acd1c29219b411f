"""Plan on a Vizmo Web service from a script, end to end.

Logs in (creating an API token, revoked at the end), creates a workspace, uploads the narrow
demo problem, runs a PRM job on it while printing its progress, downloads the roadmap and the
path the job saved, and prints a summary as JSON.

    make run                                   # in another terminal: the service on :8000
    VIZMO_ADMIN_PASSWORD=... .venv/bin/python examples/remote_plan.py --out narrow-run

The URL defaults to ``VIZMO_URL`` or http://127.0.0.1:8000; the password comes from
``VIZMO_ADMIN_PASSWORD`` (or a prompt).
"""

from __future__ import annotations

import argparse
import getpass
import json
import os
import socket
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from vizmo.client import Job, JobResult, PlanRequest, VizmoClient
from vizmo.demo.scenes import narrow, write_demo
from vizmo.demo.workspaces import NARROW_MOUTH_X
from vizmo.formats import query as query_format
from vizmo.model import Query, QuerySet

QUERY = "narrow-mouth.query"


def write_problem(folder: Path) -> Path:
    """The narrow demo's files in ``folder/narrow/``, plus :data:`QUERY`: the demo's query
    through a waypoint at the slot's mouth. The cube starts in the slot between the plates,
    where it barely fits; uniform samples practically never land there, so PRM finds no way
    out on its own (the service's *narrow* demo workspace plans the same way)."""
    demo = narrow()
    problem = write_demo(demo, folder)[0].parent
    start, goal = demo.queries.queries[0].waypoints[0]
    mouth = start.copy()
    mouth[0] = NARROW_MOUTH_X
    through = QuerySet(queries=[Query(waypoints={0: np.array([start, mouth, goal])})])
    query_format.write(through, problem / QUERY, environment=demo.environment)
    return problem


def show(job: Job) -> None:
    """The job's progress on stderr, one line rewritten in place."""
    if isinstance(job.result, JobResult):
        counts = f"nodes {job.result.nodes}  edges {job.result.edges}  {job.result.time:.1f} s"
    elif job.progress is not None:
        counts = f"nodes {job.progress.nodes}  edges {job.progress.edges}"
        counts += f"  {job.progress.elapsed:.1f} s"
    else:
        counts = ""
    sys.stderr.write(f"\r{job.state.value:<9}  {counts}".ljust(60))
    sys.stderr.flush()


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--url", default=os.environ.get("VIZMO_URL", "http://127.0.0.1:8000"))
    parser.add_argument("--user", default="admin")
    parser.add_argument("--out", type=Path, default=Path("remote-plan"), help="for the files")
    parser.add_argument("--time", type=float, default=10.0, help="the planner's time limit")
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args(argv)
    password = os.environ.get("VIZMO_ADMIN_PASSWORD") or getpass.getpass(f"{args.user}: ")

    with VizmoClient(args.url) as client:
        token = client.login(
            args.user, password, token_name=f"remote_plan.py on {socket.gethostname()}"
        )
        try:
            workspace = client.create_workspace(
                f"remote plan {time.strftime('%Y-%m-%d %H:%M:%S')}",
                "made by examples/remote_plan.py",
            )
            with tempfile.TemporaryDirectory() as folder:
                uploaded = client.upload(workspace.id, [write_problem(Path(folder))])
            request = PlanRequest(planner="PRM", time_limit=args.time, seed=args.seed)
            job = client.start_job(workspace.id, "narrow.env", QUERY, request)
            print(f"job {job.id}: {job.command}", file=sys.stderr)
            job = client.wait_job(workspace.id, job.id, on_progress=show, timeout=args.time + 120)
            sys.stderr.write("\n")
            if job.result is None:
                print(f"job {job.id} {job.state.value}: {job.error}", file=sys.stderr)
                return 1
            args.out.mkdir(parents=True, exist_ok=True)
            saved = []
            for output in job.result.files:
                content = client.download(workspace.id, output.path, output.revision)
                target = args.out / Path(output.path).name
                target.write_bytes(content)
                saved.append(
                    {"path": output.path, "revision": output.revision, "file": str(target)}
                )
        finally:
            client.revoke_token(token.id)

    result = job.result
    if not isinstance(result, JobResult):
        print(f"job {job.id} ended {job.state.value}: {job.error}", file=sys.stderr)
        return 1
    summary = {
        "workspace": workspace.id,
        "uploaded": sorted(item.path for item in uploaded),
        "job": job.id,
        "state": job.state.value,
        "solved": result.solved,
        "planning_seconds": round(result.time, 3),
        "nodes": result.nodes,
        "edges": result.edges,
        "path_length": round(result.path_length, 3),
        "saved": saved,
    }
    print(json.dumps(summary, indent=2))
    return 0 if result.solved else 1


if __name__ == "__main__":
    sys.exit(main())
