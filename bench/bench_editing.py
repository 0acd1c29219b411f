"""Editing, in-process (the domain and the collision world, no HTTP):

- a dragged obstacle's live check: the robots checked against a world with the obstacle put
  where the drag is (a world built for each check), beside the same check in the cached world
  of the saved environment (the floor); on the narrow and maze demos. At 30 checks a second a
  check has 33 ms;
- one edit of a roadmap of 100,000 nodes and 1,000,000 edges (add a node, add an edge, delete
  a node with its edges), by ``apply_edit`` (whole-array numpy), beside deleting the same node
  with a Python loop over the edges (the naive baseline);
- what a client's reload after such an edit costs the server: the scene document and the
  roadmap buffer of the edited map, beside building them for the saved map (the same work).

Run: ``.venv/bin/python bench/bench_editing.py [--runs N]``
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable

import numpy as np

from vizmo.collision import CollisionWorld, check_batch
from vizmo.demo.scenes import Demo, maze, narrow
from vizmo.editing import EdgeRow, PutEdges, PutNodes, RemoveNodes, apply_edit
from vizmo.model import Environment, Roadmap, Transform
from vizmo.scene import roadmap_buffer, scene_document


def median_ms(run: Callable[[], object], runs: int) -> float:
    times = []
    for _ in range(runs):
        began = time.perf_counter()
        run()
        times.append((time.perf_counter() - began) * 1000)
    return statistics.median(times)


def dragged(environment: Environment, index: int, dx: float) -> Environment:
    """The environment with multibody ``index`` moved by ``dx`` along x (one drag step)."""
    multibody = environment.multibodies[index]
    body = multibody.bodies[0]
    x, y, z = body.transform.position
    moved = body.model_copy(
        update={"transform": Transform(position=(x + dx, y, z), rotation=body.transform.rotation)}
    )
    bodies = list(environment.multibodies)
    bodies[index] = multibody.model_copy(update={"bodies": [moved, *multibody.bodies[1:]]})
    return environment.model_copy(update={"multibodies": bodies})


def live_check_of(demo: Demo, runs: int) -> tuple[float, float]:
    """(dragged, cached) median ms of one check of the query's start."""
    environment = demo.environment
    start = {r: w[:1] for r, w in demo.queries.queries[0].waypoints.items()}
    obstacle = next(i for i, m in enumerate(environment.multibodies) if not m.is_robot)
    cached = CollisionWorld(environment)
    floor = median_ms(lambda: check_batch(cached, start, names=True), runs)
    steps = iter(np.linspace(0.0, 0.5, runs * 2))

    def overlaid() -> None:
        world = CollisionWorld(dragged(environment, obstacle, float(next(steps))))
        check_batch(world, start, names=True)

    return median_ms(overlaid, runs), floor


def live_check(runs: int) -> None:
    print("live check of a dragged obstacle (robots at their query start), median ms")
    for demo in (narrow(), maze()):
        drag, floor = live_check_of(demo, runs)
        triangles = sum(len(m.faces) for m in demo.environment.meshes.values())
        print(
            f"  {demo.name:7s} ({triangles} triangles): dragged {drag:.2f} ms, "
            f"cached {floor:.2f} ms, ratio {drag / floor:.1f}x; {1000 / drag:.0f} checks/s"
        )


def big_roadmap() -> Roadmap:
    rng = np.random.default_rng(1)
    nodes, edges = 100_000, 1_000_000
    configs = rng.uniform(-8, 8, size=(nodes, 6))
    pairs = rng.integers(0, nodes, size=(edges // 2, 2))
    pairs = pairs[pairs[:, 0] != pairs[:, 1]]
    both = np.concatenate([pairs, pairs[:, ::-1]])
    return Roadmap.from_arrays(np.arange(nodes), configs, both)


def naive_remove(roadmap: Roadmap, node: int) -> None:
    """Deleting a node's edges one edge at a time in Python (what the arrays avoid)."""
    kept = [(int(u), int(v)) for u, v in roadmap.edges.tolist() if node not in (u, v)]
    np.array(kept)


def roadmap_edits(runs: int) -> None:
    roadmap = big_roadmap()
    size = f"{roadmap.node_count:,} nodes, {len(roadmap.edges):,} edge rows"
    print(f"one edit of a roadmap of {size}, median ms")
    add = median_ms(lambda: apply_edit(roadmap, PutNodes(configs=[[0.0] * 6])), runs)
    edge = PutEdges(edges=[EdgeRow(source=0, target=99_999)])
    join = median_ms(lambda: apply_edit(roadmap, edge), runs)
    remove = median_ms(lambda: apply_edit(roadmap, RemoveNodes(ids=[5])), runs)
    naive = median_ms(lambda: naive_remove(roadmap, 5), max(2, runs // 3))
    print(f"  add a node {add:.1f}, add an edge {join:.1f}, delete a node {remove:.1f}")
    print(
        f"  delete a node: arrays {remove:.1f} ms, Python loop {naive:.0f} ms, "
        f"{naive / remove:.0f}x faster"
    )

    environment = narrow().environment
    edited = apply_edit(roadmap, PutNodes(configs=[[0.0] * 6]))[0]

    def reload(of: Roadmap) -> None:
        scene_document(environment, roadmap=of)
        roadmap_buffer(environment, of)

    saved = median_ms(lambda: reload(roadmap), max(2, runs // 3))
    after = median_ms(lambda: reload(edited), max(2, runs // 3))
    print(
        f"  a client's reload after the edit (document + roadmap buffer): {after:.0f} ms,"
        f" {after / saved:.2f}x the saved map's {saved:.0f} ms"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=15)
    runs = parser.parse_args().runs
    live_check(runs)
    roadmap_edits(runs)


if __name__ == "__main__":
    main()
