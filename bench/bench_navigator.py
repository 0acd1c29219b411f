"""The navigator on a campus of real size: a synthetic OpenStreetMap extract (a grid of
streets with bends, of mixed classes, one-way and stairs among them; a building or a parking
lot in every other block; bus stops and a bus route), imported, routed on and drawn:

- the import (read and build) of the extract;
- routes by walk and bus, one and three alternatives, p50 over pairs of places, on a campus
  whose lookups (the ways at each junction, their lengths) are cached, as the server keeps
  it, and on a fresh copy (cold);
- a route made a scene (the campus' strips and prisms, the legs, the traveller), and drawn to
  a 1280x720 PNG by the renderer, each p50;
- the demo campus' figures beside them.

Run: ``.venv/bin/python bench/bench_navigator.py [--grid G] [--runs N]``
"""

from __future__ import annotations

import argparse
import random
import statistics
import time
from collections.abc import Callable
from typing import TypeVar

from vizmo.api.settings import SOURCE_FRONTEND
from vizmo.navigator.campus import Campus, Mode
from vizmo.navigator.demo_campus import demo_campus
from vizmo.navigator.importing import build_campus, parse_map
from vizmo.navigator.routing import Route, RouteRequest, plan_routes
from vizmo.navigator.scene import route_scene
from vizmo.render import Renderer, View, scene_job

T = TypeVar("T")
DEGREES = 0.0005
"""A block's side, in degrees (about 50 m)."""
CLASSES = [
    'k="highway" v="footway"',
    'k="highway" v="residential"/><tag k="maxspeed" v="30"',
    'k="highway" v="tertiary"/><tag k="oneway" v="yes"',
    'k="highway" v="steps"',
    'k="highway" v="path"',
]


def extract(grid: int, seed: int = 7) -> bytes:
    """An .osm extract of a grid x grid street grid, every street with 8 bends."""
    rng = random.Random(seed)
    nodes: list[str] = []
    ways: list[str] = []
    bus: list[int] = []

    def node(lon: float, lat: float, tags: str = "") -> int:
        nodes.append(f'<node id="{len(nodes) + 1}" lon="{lon:.7f}" lat="{lat:.7f}">{tags}</node>')
        return len(nodes)

    def way(refs: list[int], tags: str) -> int:
        nds = "".join(f'<nd ref="{r}"/>' for r in refs)
        ways.append(f'<way id="{len(ways) + 1}">{nds}{tags}</way>')
        return len(ways)

    corner = [[node(j * DEGREES, 30 + i * DEGREES) for j in range(grid)] for i in range(grid)]
    for i in range(grid):
        for j in range(grid):
            for di, dj in ((0, 1), (1, 0)):
                if i + di >= grid or j + dj >= grid:
                    continue
                a, b = corner[i][j], corner[i + di][j + dj]
                bends = [
                    node(
                        (j + dj * t / 9) * DEGREES + rng.uniform(-1e-5, 1e-5),
                        30 + (i + di * t / 9) * DEGREES,
                    )
                    for t in range(1, 9)
                ]
                kind = rng.choice(CLASSES)
                made = way([a, *bends, b], f'<tag {kind}/><tag k="name" v="Street {i}-{j}"/>')
                if i == 0 and di == 0:
                    bus.append(made)
    for i in range(0, grid - 1, 2):
        for j in range(0, grid - 1, 2):
            x, y = (j + 0.3) * DEGREES, 30 + (i + 0.3) * DEGREES
            ring = [
                node(x + dx * DEGREES, y + dy * DEGREES)
                for dx, dy in ((0, 0), (0.4, 0), (0.4, 0.4), (0, 0.4))
            ]
            if (i + j) % 4:
                tags = f'<tag k="building" v="yes"/><tag k="name" v="Hall {i}-{j}"/>'
                tags += '<tag k="building:levels" v="3"/>'
            else:
                tags = '<tag k="amenity" v="parking"/>'
            way([*ring, ring[0]], tags)
    for j in range(0, grid, 3):
        stop = '<tag k="highway" v="bus_stop"/>' + f'<tag k="name" v="Stop {j}"/>'
        node((j + 0.2) * DEGREES, 30 - 0.0001, stop)
    members = "".join(f'<member type="way" ref="{w}" role=""/>' for w in bus)
    route = f'<relation id="1">{members}<tag k="type" v="route"/><tag k="route" v="bus"/>'
    route += '<tag k="ref" v="1"/></relation>'
    body = "\n".join([*nodes, *ways, route])
    return f'<?xml version="1.0" encoding="UTF-8"?>\n<osm version="0.6">\n{body}\n</osm>\n'.encode()


def timed(runs: int, call: Callable[[int], T]) -> tuple[float, T]:
    """The median seconds of ``runs`` calls of ``call(k)``, and the last one's result."""
    times, result = [], None
    for k in range(runs):
        start = time.perf_counter()
        result = call(k)
        times.append(time.perf_counter() - start)
    assert result is not None
    return statistics.median(times), result


def campus_figures(campus: Campus, renderer: Renderer, runs: int) -> dict[str, float]:
    rng = random.Random(1)
    ids = [p.id for p in campus.places]
    pairs = [tuple(rng.sample(ids, 2)) for _ in range(runs)]
    modes = frozenset({Mode.WALK, Mode.BUS})

    def routed(k: int, alternatives: int = 1, on: Campus = campus) -> list[Route]:
        start, goal = pairs[k]
        return plan_routes(on, RouteRequest(start, goal, modes, alternatives=alternatives))

    figures = {"ways": float(len(campus.ways)), "places": float(len(campus.places))}
    # A copy has none of the campus' cached lookups (the ways at each junction, their
    # lengths): its first route builds them, as a route per request without them would.
    figures["cold route ms"] = timed(runs, lambda k: routed(k, on=campus.model_copy()))[0] * 1000
    figures["route ms"] = timed(runs, routed)[0] * 1000
    figures["3 routes ms"] = timed(runs, lambda k: routed(k, 3))[0] * 1000
    found = [routed(k) for k in range(runs)]
    usable = [(k, r[0]) for k, r in enumerate(found) if r]
    view = View(1280, 720, "top", roadmap=False, grid=False)
    seconds, scene = timed(
        len(usable), lambda k: route_scene(campus, usable[k][1], pairs[usable[k][0]][0])
    )
    figures["scene ms"] = seconds * 1000
    environment, path = scene
    job = scene_job(environment, path=path, view=view)
    figures["scene MB"] = sum(len(b) for b in job.blobs.values()) / 1e6
    renderer.render(job)  # its shaders compiled once

    def drawn(k: int) -> bytes:
        environment, path = route_scene(campus, usable[k][1], pairs[usable[k][0]][0])
        return renderer.render(scene_job(environment, path=path, view=view))

    figures["route PNG ms"] = timed(len(usable), drawn)[0] * 1000
    return figures


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grid", type=int, default=71, help="streets a side (71: 10k ways)")
    parser.add_argument("--runs", type=int, default=9)
    args = parser.parse_args()
    data = extract(args.grid)
    seconds, imported = timed(3, lambda _: build_campus(parse_map(data, "grid.osm"), "grid"))
    print(f"extract: {len(data) / 1e6:.1f} MB, imported in {seconds:.2f} s (median of 3)")
    with Renderer(SOURCE_FRONTEND, timeout=300) as renderer:
        results = {
            "synthetic": campus_figures(imported.campus, renderer, args.runs),
            "demo": campus_figures(demo_campus(), renderer, args.runs),
        }
    print(f"{'':14s} {'synthetic':>10s} {'demo':>10s}")
    for key in results["synthetic"]:
        print(f"  {key:12s} {results['synthetic'][key]:10.1f} {results['demo'][key]:10.1f}")


if __name__ == "__main__":
    main()
