"""The service under load on loopback (issue 8's targets): a real ``vizmo serve`` with its
demos, 50 simulated users browsing, saving, running small planner jobs and asking for
snapshots for 60 s (``vizmo.client.load``), then 200 WebSocket clients on one workspace
hearing 20 broadcasts. Prints p50/p99 per action, the errors, the fan-out's p50/p99, and
whether the targets are met: no error, and every client hears a broadcast within 100 ms at
p99.

Run: ``.venv/bin/python bench/bench_load.py``
"""

from __future__ import annotations

import asyncio
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import httpx2
from bench_api import free_port

from vizmo.client.load import error_summary, run

PASSWORD = "bench-password"
USERS, SECONDS, SOCKETS, BROADCASTS = 50, 60.0, 200, 20
FANOUT_P99_MS = 100.0
PROBLEM_LINES = 60
STARTUP = 120.0
"""Seconds the first start may take: migrations, the admin, planning the demos."""


def serve(data: Path) -> tuple[subprocess.Popen[bytes], str]:
    """``vizmo serve`` on a free port, healthy, with its output in ``data/serve.log``."""
    port = free_port()
    data.mkdir()
    env = {k: v for k, v in os.environ.items() if not k.startswith("VIZMO_")}
    env["VIZMO_ADMIN_PASSWORD"] = PASSWORD
    command = [sys.executable, "-m", "vizmo.cli", "serve", "--port", str(port), "--data", str(data)]
    with (data / "serve.log").open("wb") as log:
        process = subprocess.Popen(command, stdout=log, stderr=subprocess.STDOUT, env=env)
    base = f"http://127.0.0.1:{port}"
    deadline = time.monotonic() + STARTUP
    while time.monotonic() < deadline and process.poll() is None:
        try:
            if httpx2.get(f"{base}/api/v1/health", timeout=2).status_code == 200:
                return process, base
        except httpx2.TransportError:
            time.sleep(0.2)
    process.kill()
    tail = (data / "serve.log").read_text(errors="replace").splitlines()[-20:]
    raise RuntimeError("vizmo serve did not start:\n" + "\n".join(tail))


def server_problems(log: Path) -> list[str]:
    """The server log's warnings and errors, each traceback shown by its last line."""
    lines = log.read_text(errors="replace").splitlines()
    return [
        line
        for line in lines
        if line and not line[0].isspace() and not line.startswith(("INFO:", "Traceback", "["))
    ]


def main() -> None:
    with tempfile.TemporaryDirectory() as scratch:
        process, base = serve(Path(scratch) / "data")
        try:
            report = asyncio.run(
                run(
                    base,
                    "admin",
                    PASSWORD,
                    users=USERS,
                    seconds=SECONDS,
                    sockets=SOCKETS,
                    broadcasts=BROADCASTS,
                )
            )
        finally:
            process.terminate()
            process.wait(30)
            problems = server_problems(Path(scratch) / "data" / "serve.log")
    load, fanout = report.summary()["load"], report.summary()["fanout"]
    print(f"{USERS} users for {SECONDS:g} s:")
    for action, figures in load["actions"].items():
        print(
            f"  {action:>8}: {figures['count']:5d} done, p50 {figures['p50_ms']} ms, "
            f"p99 {figures['p99_ms']} ms, max {figures['max_ms']} ms"
        )
    latency = fanout["latency"]
    print(
        f"fan-out: {fanout['connected']}/{SOCKETS} sockets, {fanout['broadcasts']} broadcasts: "
        f"p50 {latency['p50_ms']} ms, p99 {latency['p99_ms']} ms, max {latency['max_ms']} ms, "
        f"{fanout['missed']} missed"
    )
    errors = report.errors
    print(f"errors: {len(errors)}")
    for error in error_summary(errors):
        print(f"  {error['count']}x {error['action']}: {error['reason']}")
    if problems:
        print("the server's log lines about problems:")
        print("\n".join(problems[:PROBLEM_LINES]))
    p99 = latency["p99_ms"]
    fast = p99 is not None and p99 < FANOUT_P99_MS
    print(
        f"targets: zero errors {'met' if not errors else 'NOT met'}; fan-out p99 < "
        f"{FANOUT_P99_MS:g} ms {'met' if fast else 'NOT met'}"
    )


if __name__ == "__main__":
    main()
