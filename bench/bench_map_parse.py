"""Reading a PRM-sized ``.map`` (100k nodes, 1M directed edges) into arrays: our reader vs a
plain line-by-line Python parser, and our writer.

The map is PRM-like: a 3-DOF planar rotational robot (x y theta), each undirected edge listed
both ways, no intermediates, written by our writer into a temporary folder. Both readers
produce the same arrays (ids, configs with theta in radians, edges as node rows, weights);
the benchmark checks that they agree. Medians of interleaved repetitions.

Run: ``.venv/bin/python bench/bench_map_parse.py``
"""

from __future__ import annotations

import math
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

from vizmo.formats import roadmap
from vizmo.model import (
    BaseMotion,
    BaseType,
    Body,
    Boundary,
    BoundaryShape,
    Environment,
    MultiBody,
    MultiBodyKind,
    Roadmap,
)

NODES = 100_000
PAIRS = 500_000
REPEATS = 5


def environment() -> Environment:
    robot = Body(mesh="robot.g", base_type=BaseType.PLANAR, base_motion=BaseMotion.ROTATIONAL)
    return Environment(
        boundary=Boundary(shape=BoundaryShape.BOX, ranges=[(-10.0, 10.0), (-10.0, 10.0)]),
        multibodies=[MultiBody(kind=MultiBodyKind.ACTIVE, bodies=[robot])],
    )


def prm(seed: int = 1) -> Roadmap:
    """Random nodes, each joined to nodes a little further in id order, both ways."""
    rng = np.random.default_rng(seed)
    configs = np.column_stack(
        [rng.uniform(-10, 10, (NODES, 2)), rng.uniform(-math.pi, math.pi, NODES)]
    )
    first = rng.integers(0, NODES, 2 * PAIRS)
    second = (first + rng.integers(1, 40, 2 * PAIRS)) % NODES
    pairs = np.unique(np.sort(np.column_stack([first, second]), axis=1), axis=0)
    pairs = pairs[rng.permutation(len(pairs))[:PAIRS]]
    edges = np.concatenate([pairs, pairs[:, ::-1]])
    edges = edges[np.argsort(edges[:, 0], kind="stable")]
    weights = np.linalg.norm(configs[edges[:, 0], :2] - configs[edges[:, 1], :2], axis=1)
    return Roadmap.from_arrays(
        ids=np.arange(NODES), configs=configs, edges=edges, weights=weights, env_file="prm.env"
    )


def baseline(path: Path) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """What one would write first: split each vertex line and walk its fields."""
    ids: list[int] = []
    configs: list[list[float]] = []
    sources: list[int] = []
    targets: list[int] = []
    weights: list[float] = []
    with open(path, encoding="utf-8") as handle:
        for line in handle:
            if line.startswith("#####GRAPHSTART"):
                break
        next(handle)
        for line in handle:
            if line.startswith("#####GRAPHSTOP"):
                break
            words = line.split()
            vid = int(words[0])
            ids.append(vid)
            configs.append([float(words[2]), float(words[3]), float(words[4]) * math.pi])
            at = 6
            for _ in range(int(words[5])):
                sources.append(vid)
                targets.append(int(words[at]))
                at += 2 + int(words[at + 1]) * 4
                weights.append(float(words[at]))
                at += 1
    row_of = {vid: row for row, vid in enumerate(ids)}
    edges = np.array([[row_of[s], row_of[t]] for s, t in zip(sources, targets, strict=True)])
    return np.array(ids), np.array(configs), edges, np.array(weights)


def main() -> None:
    env = environment()
    graph = prm()
    with tempfile.TemporaryDirectory(prefix="vizmo-bench-") as folder:
        path = Path(folder) / "prm.map"
        ours, theirs, writes = [], [], []
        for repeat in range(REPEATS):
            start = time.perf_counter()
            roadmap.write(graph, path, environment=env)
            writes.append(time.perf_counter() - start)
            start = time.perf_counter()
            read = roadmap.read(path, environment=env)
            ours.append(time.perf_counter() - start)
            if repeat < 3:
                start = time.perf_counter()
                ids, configs, edges, weights = baseline(path)
                theirs.append(time.perf_counter() - start)
        size = path.stat().st_size
    assert np.array_equal(read.edges, graph.edges) and np.array_equal(read.weights, graph.weights)
    assert np.allclose(read.configs, graph.configs, rtol=1e-15, atol=0)
    assert np.array_equal(ids, read.ids) and np.array_equal(edges, read.edges)
    assert np.array_equal(weights, read.weights)
    assert np.allclose(configs, read.configs, rtol=1e-15, atol=0)
    ours_s, theirs_s, write_s = (statistics.median(t) for t in (ours, theirs, writes))
    print(f"map: {NODES} nodes, {len(graph.edges)} directed edges, {size / 1e6:.1f} MB")
    print(f"ours (roadmap.read):       {ours_s:.3f} s  (median of {len(ours)})")
    print(f"baseline (line by line):   {theirs_s:.3f} s  (median of {len(theirs)})")
    print(f"ratio baseline/ours:       {theirs_s / ours_s:.1f}x")
    print(f"ours (roadmap.write):      {write_s:.3f} s  (median of {len(writes)})")


if __name__ == "__main__":
    main()
