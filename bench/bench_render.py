"""The server-side renderer (vizmo.render) at 1280x720, in-process, Debian's Chromium:

- cold start (Chromium launched, its page on the render page) to the first PNG;
- warm pictures one after another, p50 and p95: the maze demo (the path of its planned
  run shown with ghosts: 57 wall blocks) and the narrow demo with its query markers;
- throughput with 4 callers at once, one page and two;
- all of it with WebGL by Mesa's llvmpipe (through ANGLE) and by SwiftShader, side by side.

design.md's budget: warm p50 under 200 ms, at least 6 PNG/s, cold start under 3 s.

Run: ``.venv/bin/python bench/bench_render.py [--runs N]``
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

from vizmo.api.settings import SOURCE_FRONTEND
from vizmo.demo.workspaces import demo_workspaces
from vizmo.formats import env, path, query
from vizmo.render import Renderer, RenderJob, View, scene_job
from vizmo.render.chromium import Backend


def jobs() -> dict[str, RenderJob]:
    """The maze with its planned path, and the narrow plates with their query."""
    out = {}
    by_name = {w.name: w for w in demo_workspaces()}
    view = View(1280, 720, camera="iso")
    with tempfile.TemporaryDirectory() as folder:
        for name in ("maze", "narrow"):
            workspace = by_name[name]
            for file, data in workspace.files.items():
                (Path(folder) / file).write_bytes(data)
            environment = env.read(Path(folder) / workspace.opens["env"])
            queries = query.read(Path(folder) / workspace.opens["query"], environment=environment)
            shown = None
            if name == "maze":
                shown = path.read(Path(folder) / workspace.opens["path"], environment)
            out[name] = scene_job(environment, path=shown, queries=queries, view=view)
    return out


def percentile(values: list[float], q: float) -> float:
    return float(np.percentile(values, q))


def measure(backend: Backend, work: dict[str, RenderJob], runs: int) -> dict[str, float]:
    began = time.perf_counter()
    figures: dict[str, float] = {}
    with Renderer(SOURCE_FRONTEND, backend=backend) as renderer:
        renderer.render(work["narrow"])
        figures["cold"] = time.perf_counter() - began
        for name, job in work.items():
            renderer.render(job)  # its buffers parsed once, as a repeated request is
            times = []
            for _ in range(runs):
                start = time.perf_counter()
                renderer.render(job)
                times.append((time.perf_counter() - start) * 1000)
            figures[f"{name} p50"] = statistics.median(times)
            figures[f"{name} p95"] = percentile(times, 95)
        figures["1 page PNG/s"] = throughput(renderer, work["maze"], runs)
    with Renderer(SOURCE_FRONTEND, backend=backend, pages=2) as two:
        two.render(work["maze"])
        figures["2 pages PNG/s"] = throughput(two, work["maze"], runs)
    return figures


def throughput(renderer: Renderer, job: RenderJob, runs: int) -> float:
    count = max(runs, 8)
    start = time.perf_counter()
    with ThreadPoolExecutor(4) as pool:
        list(pool.map(lambda _: renderer.render(job), range(count)))
    return count / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=15)
    runs = parser.parse_args().runs
    work = jobs()
    results = {backend: measure(backend, work, runs) for backend in Backend}
    llvm, swift = results[Backend.LLVMPIPE], results[Backend.SWIFTSHADER]
    print(f"1280x720, {runs} runs each; llvmpipe | swiftshader | swiftshader/llvmpipe")
    for key in llvm:
        unit = " s" if key == "cold" else (" ms" if "p5" in key or "p9" in key else "")
        ratio = swift[key] / llvm[key]
        print(f"  {key:14s} {llvm[key]:8.2f}{unit} | {swift[key]:8.2f}{unit} | {ratio:.2f}x")


if __name__ == "__main__":
    main()
