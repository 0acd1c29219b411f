"""The service over real HTTP (uvicorn in its own process, httpx on loopback):

- latency of ``POST /compute/collision`` on the narrow demo for 1 configuration and for a
  batch of 1,000, median and p95, beside the same ``check_batch`` called in-process (the
  floor; the difference is HTTP, JSON, auth and the cache lookup);
- bytes per edge of the roadmap buffer for a map of 100,000 nodes and 1,000,000 edges,
  beside the same roadmap as JSON (node positions and edge pairs as number lists), and the
  time to serve it cold (parse, FK, encode) and warm (cached).

Run: ``.venv/bin/python bench/bench_api.py``
"""

from __future__ import annotations

import json
import os
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import httpx2
import numpy as np

from vizmo.collision import CollisionWorld, check_batch
from vizmo.demo.scenes import narrow, write_demo
from vizmo.formats import roadmap as roadmap_format
from vizmo.model import Roadmap

PASSWORD = "bench-password"
SERVER = """
import sys, uvicorn
from pathlib import Path
from vizmo.api.app import create_app
from vizmo.api.settings import Settings
app = create_app(Settings(data=Path(sys.argv[1]), admin_password=sys.argv[3], seed_demos=False))
uvicorn.run(app, host="127.0.0.1", port=int(sys.argv[2]), log_level="warning")
"""


def free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port: int = probe.getsockname()[1]
        return port


def start_server(data: Path) -> tuple[subprocess.Popen[bytes], str]:
    port = free_port()
    process = subprocess.Popen(
        [sys.executable, "-c", SERVER, str(data), str(port), PASSWORD],
        env={**os.environ, "PYTHONUNBUFFERED": "1"},
    )
    base = f"http://127.0.0.1:{port}"
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        try:
            if httpx2.get(f"{base}/api/v1/health").status_code == 200:
                return process, base
        except httpx2.TransportError:
            time.sleep(0.1)
    process.kill()
    raise RuntimeError("the server did not start")


def token_client(base: str) -> httpx2.Client:
    with httpx2.Client(base_url=base) as login:
        login.post("/api/v1/auth/login", json={"username": "admin", "password": PASSWORD})
        csrf = login.cookies["vizmo_csrf"]
        made = login.post(
            "/api/v1/auth/tokens", json={"name": "bench"}, headers={"X-CSRF-Token": csrf}
        )
        token = made.json()["token"]
    return httpx2.Client(base_url=base, headers={"Authorization": f"Bearer {token}"}, timeout=120)


def percentiles(samples: list[float]) -> tuple[float, float]:
    ordered = sorted(samples)
    return statistics.median(ordered), ordered[int(0.95 * (len(ordered) - 1))]


def random_configs(rng: np.random.Generator, count: int) -> np.ndarray:
    position = rng.uniform([-7, -3.5, -7], [7, 3.5, 7], (count, 3))
    angles = rng.uniform(-np.pi, np.pi, (count, 3))
    return np.concatenate([position, angles], axis=1)


def collision_latency(client: httpx2.Client, workspace: str, folder: Path) -> None:
    rng = np.random.default_rng(1)
    demo = narrow()
    world = CollisionWorld(demo.environment)
    url = f"/api/v1/workspaces/{workspace}/compute/collision"
    for size, calls in ((1, 300), (1000, 30)):
        configs = random_configs(rng, size)
        body = {"env": "narrow.env", "robots": {"0": configs.tolist()}}
        client.post(url, json=body).raise_for_status()  # warm: load and build the world
        http, direct = [], []
        for _ in range(calls):
            start = time.perf_counter()
            response = client.post(url, json=body)
            http.append(time.perf_counter() - start)
            response.raise_for_status()
            start = time.perf_counter()
            check_batch(world, {0: configs})
            direct.append(time.perf_counter() - start)
        (h50, h95), (d50, d95) = percentiles(http), percentiles(direct)
        print(
            f"collision endpoint, {size:>4} configuration(s): median {h50 * 1e3:7.2f} ms, "
            f"p95 {h95 * 1e3:7.2f} ms | in-process check_batch median {d50 * 1e3:7.2f} ms, "
            f"p95 {d95 * 1e3:7.2f} ms | ratio {h50 / d50:5.2f}x"
        )


def big_roadmap(rng: np.random.Generator, nodes: int, edges: int) -> Roadmap:
    pairs = rng.integers(0, nodes, (edges, 2))
    pairs = pairs[pairs[:, 0] != pairs[:, 1]]
    pairs = np.unique(np.sort(pairs, axis=1), axis=0)[:edges]
    return Roadmap.from_arrays(np.arange(nodes), random_configs(rng, nodes), pairs)


def roadmap_bytes(client: httpx2.Client, workspace: str, folder: Path) -> None:
    rng = np.random.default_rng(2)
    roadmap = big_roadmap(rng, 100_000, 1_000_050)
    path = folder / "big.map"
    roadmap_format.write(roadmap, path, narrow().environment)
    with path.open("rb") as data:
        client.post(
            f"/api/v1/workspaces/{workspace}/files", files=[("files", ("big.map", data))]
        ).raise_for_status()
    url = f"/api/v1/workspaces/{workspace}/buffers/roadmap?env=narrow.env&map=big.map"
    start = time.perf_counter()
    response = client.get(url)
    cold = time.perf_counter() - start
    response.raise_for_status()
    warm = []
    for _ in range(5):
        start = time.perf_counter()
        client.get(url).raise_for_status()
        warm.append(time.perf_counter() - start)
    edges = roadmap.edge_count
    as_json = json.dumps(
        {
            "positions": np.round(roadmap.configs[:, :3], 6).tolist(),
            "edges": roadmap.undirected_edges().tolist(),
        }
    )
    print(
        f"roadmap buffer, {roadmap.node_count} nodes / {edges} edges: "
        f"{len(response.content) / edges:.2f} bytes/edge (budget 16) vs JSON "
        f"{len(as_json) / edges:.2f} bytes/edge ({len(as_json) / len(response.content):.1f}x "
        f"larger); served cold {cold:.2f} s (parse, FK, encode), warm median "
        f"{statistics.median(warm) * 1e3:.0f} ms; .map file {path.stat().st_size / edges:.1f} "
        "bytes/edge"
    )


def main() -> None:
    with tempfile.TemporaryDirectory() as scratch:
        folder = Path(scratch)
        process, base = start_server(folder / "data")
        try:
            with token_client(base) as client:
                workspace = client.post("/api/v1/workspaces", json={"name": "bench"}).json()["id"]
                files = write_demo(narrow(), folder / "demo")
                handles = [("files", (p.name, p.read_bytes())) for p in files]
                client.post(
                    f"/api/v1/workspaces/{workspace}/files", files=handles
                ).raise_for_status()
                collision_latency(client, workspace, folder)
                roadmap_bytes(client, workspace, folder)
        finally:
            process.terminate()
            process.wait(10)


if __name__ == "__main__":
    main()
