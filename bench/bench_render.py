"""The server-side renderer (vizmo.render) at 1280x720, in-process, Debian's Chromium:

- cold start (Chromium launched, its page on the render page) to the first PNG;
- warm pictures one after another, p50 and p95, of the maze demo (its planned path shown with
  ghosts: 57 wall blocks) and the narrow demo with its query markers: each a scene the page
  must load (the two taken in turn), and another view (a frame further) of the scene the page
  drew last, which it draws without loading it again;
- throughput with 4 callers at once, one page and two, of scenes taken in turn;
- a route of the demo campus to a PNG (planned, made a scene and drawn, as
  ``POST /navigator/routes/image`` does), p50 and p95; and its movie at 960x540, time per
  frame, with and without 4x multisampling;
- the pictures with WebGL by Mesa's llvmpipe (through ANGLE) and by SwiftShader, side by side.

design.md's budget: warm p50 under 200 ms, at least 6 PNG/s, cold start under 3 s; the
issue's: a route to a PNG at p50 under 1 s.

Run: ``.venv/bin/python bench/bench_render.py [--runs N]``
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import tempfile
import time
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

from vizmo.api.settings import SOURCE_FRONTEND
from vizmo.demo.workspaces import demo_workspaces
from vizmo.formats import env, path, query
from vizmo.navigator.campus import Mode
from vizmo.navigator.demo_campus import demo_campus
from vizmo.navigator.routing import RouteRequest, plan_routes
from vizmo.navigator.scene import route_scene
from vizmo.render import Renderer, RenderJob, View, scene_job
from vizmo.render.chromium import Backend
from vizmo.render.job import Movie

MOVIE_FRAMES = 100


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


def timed(
    runs: int, draw: Callable[[int], object], before: Callable[[], object] | None = None
) -> list[float]:
    """Milliseconds of each of ``runs`` calls of ``draw(k)``, ``before`` called untimed first."""
    times = []
    for k in range(runs):
        if before is not None:
            before()
        start = time.perf_counter()
        draw(k)
        times.append((time.perf_counter() - start) * 1000)
    return times


def quantiles(figures: dict[str, float], name: str, times: list[float]) -> None:
    figures[f"{name} p50"] = statistics.median(times)
    figures[f"{name} p95"] = float(np.percentile(times, 95))


def another_frame(job: RenderJob, k: int) -> RenderJob:
    return dataclasses.replace(job, view=dataclasses.replace(job.view, frame=k))


def drawing(renderer: Renderer, job: RenderJob, *, frames: bool = False) -> Callable[..., bytes]:
    """A call that draws ``job``; with ``frames``, the run's number k at path frame k + 1."""
    if frames:
        return lambda k: renderer.render(another_frame(job, k + 1))
    return lambda *_: renderer.render(job)


def measure(backend: Backend, work: dict[str, RenderJob], runs: int) -> dict[str, float]:
    began = time.perf_counter()
    figures: dict[str, float] = {}
    maze, narrow = work["maze"], work["narrow"]
    with Renderer(SOURCE_FRONTEND, backend=backend) as renderer:
        renderer.render(narrow)
        figures["cold"] = time.perf_counter() - began
        renderer.render(maze)  # its shaders compiled once, as in a warm server
        for name, job, other in (("maze", maze, narrow), ("narrow", narrow, maze)):
            # A scene to load: the page drew the other one last.
            times = timed(runs, drawing(renderer, job), drawing(renderer, other))
            quantiles(figures, f"{name} new", times)
        for name, job in work.items():
            renderer.render(job)
            times = timed(runs, drawing(renderer, job, frames=True))
            quantiles(figures, f"{name} view", times)
        figures["1 page PNG/s"] = throughput(renderer, work, runs)
    with Renderer(SOURCE_FRONTEND, backend=backend, pages=2) as two:
        two.render(maze)
        figures["2 pages PNG/s"] = throughput(two, work, runs)
    return figures


def throughput(renderer: Renderer, work: dict[str, RenderJob], runs: int) -> float:
    """Pictures a second for 4 callers at once, asking for the two scenes in turn."""
    count = max(runs, 8)
    asked = [list(work.values())[k % 2] for k in range(count)]
    start = time.perf_counter()
    with ThreadPoolExecutor(4) as pool:
        list(pool.map(renderer.render, asked))
    return count / (time.perf_counter() - start)


def route_figures(runs: int) -> dict[str, float]:
    """A route to a PNG as the image route makes it (from the planned routes on), and the
    route's movie per frame."""
    campus = demo_campus()
    places = [p.id for p in campus.places]
    pairs = [(a, b) for a in places for b in places if a != b]
    modes = frozenset({Mode.WALK, Mode.BUS})
    view = View(1280, 720, "top", roadmap=False, grid=False)

    def route_png(k: int) -> bytes:
        start, goal = pairs[k % len(pairs)]
        route = plan_routes(campus, RouteRequest(start=start, goal=goal, modes=modes))[0]
        environment, shown = route_scene(campus, route, start)
        return renderer.render(scene_job(environment, path=shown, view=view))

    figures: dict[str, float] = {}
    with Renderer(SOURCE_FRONTEND, timeout=600) as renderer:
        route_png(len(pairs) - 1)
        quantiles(figures, "route PNG", timed(runs, route_png))
        route = plan_routes(campus, RouteRequest(start="library", goal="stadium", modes=modes))[0]
        environment, shown = route_scene(campus, route, "library", frames=MOVIE_FRAMES)
        movie_view = View(960, 540, "iso", roadmap=False, ghosts=False, grid=False)
        for antialias in (False, True):
            movie = Movie("mp4", 25, tuple(range(MOVIE_FRAMES)), antialias=antialias)
            job = scene_job(environment, path=shown, view=movie_view, movie=movie)
            renderer.render(job)
            times = timed(max(3, runs // 5), drawing(renderer, job))
            figures[f"movie {'4x' if antialias else 'no'} AA ms/frame"] = (
                statistics.median(times) / MOVIE_FRAMES
            )
    return figures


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
        print(f"  {key:16s} {llvm[key]:8.2f}{unit} | {swift[key]:8.2f}{unit} | {ratio:.2f}x")
    print("the demo campus on llvmpipe (routes by walk and bus, between places in turn):")
    for key, value in route_figures(runs).items():
        print(f"  {key:24s} {value:8.2f}{' ms' if 'p5' in key or 'p9' in key else ''}")


if __name__ == "__main__":
    main()
