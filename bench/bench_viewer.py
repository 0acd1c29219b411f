"""Opening a roadmap of 100k nodes and 1M edges in the viewer, in headless Debian Chromium
(WebGL through Mesa llvmpipe, no GPU), side by side with a bare three.js page drawing the same
buffer with the same primitives (points and one LineSegments): the floor.

Measured, medians of interleaved repetitions after one warm-up each (the server builds and
caches the buffers on the first request):
- bytes of binary buffers the app fetched, per edge (budget: at most 16);
- time from navigation start to the first frame of the scene (budget: under 2.5 s), ours and
  the bare page's, and their ratio;
- while orbiting the camera with the mouse, the time from a move to its frame on screen (the
  app draws a sample of the edges while the camera moves; the bare page draws all of them).

Run: ``.venv/bin/python bench/bench_viewer.py [--nodes 100000 --edges 1000000 --runs 5]``
"""

from __future__ import annotations

import argparse
import functools
import http.server
import shutil
import statistics
import sys
import tempfile
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from playwright.sync_api import Page  # noqa: E402

from tests.browser import ApiClient, chromium, log_in, wait_ready  # noqa: E402
from tests.servers import vizmo_serve  # noqa: E402
from vizmo.demo.scenes import narrow, write_demo  # noqa: E402
from vizmo.formats import roadmap as roadmap_format  # noqa: E402
from vizmo.model import Roadmap  # noqa: E402

PASSWORD = "bench-viewer-pw"
VIEW = {"width": 1280, "height": 720}
THREE = ROOT / "frontend" / "node_modules" / "three"
THREE_FILES = [
    "build/three.module.js",
    "build/three.core.js",
    "examples/jsm/controls/OrbitControls.js",
]

BARE_PAGE = """<!doctype html><html><head><link rel="icon" href="data:,">
<script type="importmap">{"imports": {"three": "./three.module.js"}}</script></head>
<body style="margin:0;overflow:hidden">
<script type="module">
import * as THREE from "three";
import { OrbitControls } from "./OrbitControls.js";
const buffer = await (await fetch("roadmap.bin")).arrayBuffer();
const [n, e] = new Uint32Array(buffer, 8, 2);
const positions = new Float32Array(buffer, 16, 3 * n);
const edges = new Uint32Array(buffer, 16 + 12 * n, 2 * e);
const renderer = new THREE.WebGLRenderer({ antialias: true });
renderer.setSize(innerWidth, innerHeight);
document.body.appendChild(renderer.domElement);
const scene = new THREE.Scene();
const position = new THREE.BufferAttribute(positions, 3);
const colors = new THREE.BufferAttribute(new Float32Array(3 * n).fill(0.5), 3);
const lines = new THREE.BufferGeometry();
lines.setAttribute("position", position);
lines.setAttribute("color", colors);
lines.setIndex(new THREE.BufferAttribute(edges, 1));
scene.add(new THREE.LineSegments(lines, new THREE.LineBasicMaterial({ vertexColors: true })));
const points = new THREE.BufferGeometry();
points.setAttribute("position", position);
points.setAttribute("color", colors);
const dots = new THREE.PointsMaterial({ vertexColors: true, size: 3, sizeAttenuation: false });
scene.add(new THREE.Points(points, dots));
const camera = new THREE.PerspectiveCamera(45, innerWidth / innerHeight, 0.1, 1000);
camera.up.set(0, 0, 1);
camera.position.set(20, -20, 16);
camera.lookAt(0, 0, 0);
const controls = new OrbitControls(camera, renderer.domElement);
const draw = () => renderer.render(scene, camera);
controls.addEventListener("change", () => requestAnimationFrame(draw));
renderer.render(scene, camera);
// Drawn once a pixel can be read back (as the app measures its own first frame).
const gl = renderer.getContext();
gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, new Uint8Array(4));
window.firstFrameMs = performance.now();
</script></body></html>"""


NEXT_FRAMES = "() => new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))"


def big_roadmap(nodes: int, edges: int, seed: int = 1) -> Roadmap:
    """PRM-like: uniform configurations of the narrow robot, each joined to its nearest
    neighbors until there are ``edges`` connected pairs, each pair listed once."""
    rng = np.random.default_rng(seed)
    configs = np.zeros((nodes, 6))
    configs[:, :3] = rng.uniform([-9, -4, -9], [9, 4, 9], (nodes, 3))
    configs[:, 3:] = rng.uniform(-np.pi, np.pi, (nodes, 3))
    k = int(np.ceil(2 * edges / nodes)) + 2
    _, found = cKDTree(configs[:, :3]).query(configs[:, :3], k=k + 1)
    near = np.asarray(found)[:, 1:].ravel()
    pairs = np.sort(np.stack([np.repeat(np.arange(nodes), k), near], 1), 1)
    pairs = np.unique(pairs, axis=0)
    pairs = pairs[rng.permutation(len(pairs))[:edges]]
    return Roadmap.from_arrays(np.arange(nodes), configs, pairs, env_file="narrow.env")


def scene_files(roadmap: Roadmap, folder: Path) -> dict[str, bytes]:
    demo = narrow()
    written = write_demo(demo, folder)
    files = {p.name: p.read_bytes() for p in written if p.suffix in {".env", ".g"}}
    files["big.map"] = roadmap_format.dumps(roadmap, demo.environment).encode()
    return files


class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, format: str, *args: object) -> None:
        pass


@contextmanager
def static_server(folder: Path) -> Iterator[str]:
    handler = functools.partial(_QuietHandler, directory=str(folder))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{server.server_address[1]}"
    finally:
        server.shutdown()


def orbit_frames(page: Page, steps: int = 12) -> list[float]:
    """Milliseconds from each mouse move of a drag (orbiting the camera) to the frame after
    the one it caused: the time to draw and show a frame."""
    box = page.locator("canvas").first.bounding_box()
    assert box is not None
    x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    page.mouse.move(x, y)
    page.mouse.down()
    times: list[float] = []
    for i in range(steps):
        started = time.perf_counter()
        page.mouse.move(x + 8 * (i + 1), y + 3 * (i % 3))
        page.evaluate(NEXT_FRAMES)
        times.append(1000 * (time.perf_counter() - started))
    page.mouse.up()
    return times[2:]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--nodes", type=int, default=100_000)
    parser.add_argument("--edges", type=int, default=1_000_000)
    parser.add_argument("--runs", type=int, default=5)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        roadmap = big_roadmap(args.nodes, args.edges)
        files = scene_files(roadmap, folder / "files")
        print(f"roadmap: {roadmap.node_count} nodes, {roadmap.edge_count} edges", flush=True)
        with vizmo_serve(folder, PASSWORD) as served, chromium() as browser:
            api = ApiClient(served.url, "admin", PASSWORD)
            workspace = api.create("bench", files)
            scene = api.scene(workspace, env="narrow.env", map="big.map")
            bare = folder / "bare"
            bare.mkdir()
            for name in THREE_FILES:
                shutil.copy(THREE / name, bare / Path(name).name)
            roadmap_url = scene["buffers"]["roadmap"]
            (bare / "roadmap.bin").write_bytes(
                api.client.get(roadmap_url.removeprefix("/api/v1")).content
            )
            (bare / "index.html").write_text(BARE_PAGE)
            context = browser.new_context(viewport=VIEW)  # type: ignore[arg-type]
            page = context.new_page()
            log_in(page, served.url, "admin", PASSWORD)
            ours_url = f"{served.url}/workspaces/{workspace}?env=narrow.env&map=big.map"
            with static_server(bare) as bare_url:
                ours: list[float] = []
                floor: list[float] = []
                byte_counts: list[int] = []
                for run in range(args.runs + 1):
                    page.goto(ours_url)
                    report = wait_ready(page)
                    page.goto(f"{bare_url}/index.html")
                    page.wait_for_function(
                        "() => window.firstFrameMs !== undefined", timeout=60_000
                    )
                    bare_ms = page.evaluate("() => window.firstFrameMs")
                    if run == 0:
                        continue  # warm-up: the server builds and caches the buffers
                    ours.append(report["firstFrameMs"])
                    floor.append(bare_ms)
                    byte_counts.append(report["bufferBytes"])
                page.goto(ours_url)
                wait_ready(page)
                ours_orbit = orbit_frames(page)
                page.goto(f"{bare_url}/index.html")
                page.wait_for_function("() => window.firstFrameMs !== undefined", timeout=60_000)
                bare_orbit = orbit_frames(page)
            context.close()
            api.close()
    edges = roadmap.edge_count
    median_ours, median_bare = statistics.median(ours), statistics.median(floor)
    print(f"bytes fetched: {byte_counts[0]:,} = {byte_counts[0] / edges:.2f} B/edge (budget 16)")
    roadmap_only = 16 + 16 * roadmap.node_count + 8 * edges
    print(f"  of which the roadmap buffer: {roadmap_only / edges:.2f} B/edge")
    print(
        f"first frame: ours {median_ours:.0f} ms, bare three.js {median_bare:.0f} ms, "
        f"ratio {median_ours / median_bare:.2f}x (budget 2500 ms; runs: ours "
        + ", ".join(f"{v:.0f}" for v in ours)
        + "; bare "
        + ", ".join(f"{v:.0f}" for v in floor)
        + ")"
    )
    print(
        f"orbiting, ms from a mouse move to its frame on screen: ours "
        f"{statistics.median(ours_orbit):.0f} (a sample of the edges while moving), bare "
        f"{statistics.median(bare_orbit):.0f} (every edge); ratio "
        f"{statistics.median(ours_orbit) / statistics.median(bare_orbit):.2f}x"
    )


if __name__ == "__main__":
    main()
