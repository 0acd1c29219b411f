"""Straight-line edges: ``check_edges`` (rounds along the edges, each edge stopping at its first
invalid point) vs checking every point of every edge (the way before the early exit).

The scene of ``bench_collision.py`` (a 6-DOF rigid robot among 40 obstacles). Nodes are 4,000
valid random configurations. Two roadmaps of 20,000 edges each: random pairs of nodes (long,
mostly invalid edges) and each node to its 5 nearest nodes in (x, y, z, rx, ry, rz) (short,
mostly valid ones, as PRM makes). Both ways give the same results (asserted). Edges per second
from medians of interleaved repetitions; the speed-up is the median of the per-repetition
ratios, steadier than a ratio of medians when the machine's speed drifts. Also the points
each way checks.

Run: ``.venv/bin/python bench/bench_edges.py``
"""

from __future__ import annotations

import statistics
import time
from unittest import mock

import numpy as np
import scipy.spatial
from bench_collision import scene

from vizmo.collision import (
    CollisionWorld,
    EdgeValidity,
    check_batch,
    check_edges,
    interpolate,
    local_planner,
    segment_counts,
)
from vizmo.model import dof_layout

NODES = 4000
EDGES = 20_000
NEIGHBOURS = 5
REPEATS = 5


def every_point(world: CollisionWorld, starts: np.ndarray, goals: np.ndarray) -> np.ndarray:
    """The first invalid parameter of each edge (NaN if valid), checking all its points in
    batches of whole edges, as ``check_edges`` did before the early exit."""
    layout = dof_layout(world.environment.robots[0], world.environment.boundary)
    steps = segment_counts(world, {0: starts}, {0: goals})
    first = np.full(len(steps), np.nan)
    start = 0
    while start < len(steps):
        points = np.cumsum(steps[start:] + 1)
        stop = start + max(1, int(np.searchsorted(points, local_planner.POINTS_PER_BATCH, "right")))
        n = steps[start:stop]
        edge = np.repeat(np.arange(start, stop), n + 1)
        k = np.arange(len(edge)) - np.repeat(np.cumsum(n + 1) - (n + 1), n + 1)
        t = k / steps[edge]
        configs = interpolate(layout, starts[edge], goals[edge], t)
        bad = ~check_batch(world, {0: configs}, names=False).valid
        hit, at = np.unique(edge[bad], return_index=True)
        first[hit] = t[np.flatnonzero(bad)[at]]
        start = stop
    return first


def roadmaps(world: CollisionWorld, rng: np.random.Generator) -> dict[str, np.ndarray]:
    """(E, 2) node pairs of each roadmap, and the nodes under "nodes"."""
    nodes = np.zeros((0, 6))
    while len(nodes) < NODES:
        configs = np.c_[
            rng.uniform([-8.5, -8.5, -1.5], [8.5, 8.5, 1.5], (NODES, 3)),
            rng.uniform(-np.pi, np.pi, (NODES, 3)),
        ]
        nodes = np.concatenate(
            [nodes, configs[check_batch(world, {0: configs}, names=False).valid]]
        )
    nodes = nodes[:NODES]
    pairs = rng.integers(NODES, size=(EDGES, 2))
    pairs = pairs[pairs[:, 0] != pairs[:, 1]]
    nearest = np.asarray(scipy.spatial.cKDTree(nodes).query(nodes, NEIGHBOURS + 1)[1])
    near = np.c_[np.repeat(np.arange(NODES), NEIGHBOURS), nearest[:, 1:].ravel()]
    return {"nodes": nodes, "random pairs": pairs, "nearest neighbours": near}


def main() -> None:
    rng = np.random.default_rng(7)
    world = CollisionWorld(scene(rng))
    maps = roadmaps(world, rng)
    nodes = maps.pop("nodes")
    for name, pairs in maps.items():
        starts, goals = nodes[pairs[:, 0]], nodes[pairs[:, 1]]
        steps = segment_counts(world, {0: starts}, {0: goals})
        result: EdgeValidity | None = None
        first = np.zeros(0)
        times: dict[str, list[float]] = {"every point": [], "check_edges": []}
        for _ in range(REPEATS):
            begin = time.perf_counter()
            first = every_point(world, starts, goals)
            times["every point"].append(time.perf_counter() - begin)
            begin = time.perf_counter()
            result = check_edges(world, {0: starts}, {0: goals})
            times["check_edges"].append(time.perf_counter() - begin)
        assert result is not None
        assert np.array_equal(result.first_invalid, first, equal_nan=True)
        with mock.patch.object(local_planner, "check_batch", wraps=check_batch) as spy:
            check_edges(world, {0: starts}, {0: goals})
        checked = sum(len(call.args[1][0]) for call in spy.call_args_list)
        valid = result.valid
        fewest = int((steps[valid] + 1).sum() + (first[~valid] * steps[~valid] + 1).round().sum())
        print(
            f"{name}: {len(pairs)} edges, {valid.mean():.0%} valid, "
            f"{int((steps + 1).sum())} points in all, check_edges checked {checked} "
            f"(the fewest possible {fewest})"
        )
        medians = {way: statistics.median(runs) for way, runs in times.items()}
        for way, median in medians.items():
            print(f"  {way:12s} {median:7.2f} s  {len(pairs) / median:9.0f} edges/s")
        ratios = [
            every / early
            for every, early in zip(times["every point"], times["check_edges"], strict=True)
        ]
        print(f"  speed-up {statistics.median(ratios):.2f}x")


if __name__ == "__main__":
    main()
