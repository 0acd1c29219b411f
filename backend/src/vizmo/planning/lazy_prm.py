"""Lazy PRM (Bohlin & Kavraki 2000), ours: the OMPL 2.0.1 wheel does not bind OMPL's LazyPRM.

The roadmap's nodes are valid samples, but its edges are not checked when they are added:
each new node is joined to its ``max_nearest_neighbors`` nearest earlier nodes (within
``range``), as OMPL's PRM joins a new milestone. A query then looks for the shortest path
over the edges not known to be invalid (Dijkstra, :mod:`scipy.sparse.csgraph`), checks the
unchecked edges of that path only, all in one batch, drops those found invalid and looks
again, until a path is valid throughout or the time is up. When the start and the goal are
not connected, the roadmap grows by ``samples_per_batch`` more nodes.

Everything is numpy over *reals* (:mod:`vizmo.planning.space`); distances are OMPL's
(:func:`ompl_distance`), so lengths compare with the OMPL planners'. The collision checks
come from the caller: a source of valid nodes and an edge check, so the same code serves
our collision world and any sampler. No OMPL object is made here.

The roadmap keeps the edges never checked (a later query may find them invalid); an edge
found invalid leaves it. In the :class:`~vizmo.model.Roadmap` it gives, ``planner_ids`` marks
the edges that our straight-line local planner checked (:data:`CHECKED`, 0, local planner 0)
and those not checked (:data:`UNCHECKED`, -1: no local planner ran on them).
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np
import scipy.sparse
import scipy.sparse.csgraph
import scipy.spatial

from vizmo.collision.boxes import BoolArray
from vizmo.collision.local_planner import wrap_angle
from vizmo.model.arrays import FloatArray, IntArray
from vizmo.planning.catalog import ParamSpec, PlannerSpec, check_values
from vizmo.planning.request import ParamValue
from vizmo.planning.space import ComponentKind, PlanningSpace

NAME = "LazyPRM"
CHECKED = 0
"""``planner_ids`` of an edge that our straight-line local planner checked (and passed)."""
UNCHECKED = -1
"""``planner_ids`` of an edge not checked yet."""
_SE2_YAW_WEIGHT = 0.5
"""OMPL's SE(2) space weighs its SO(2) part by 0.5 (and SE(3) its SO(3) part by 1)."""

LAZY_PRM_SPEC = PlannerSpec(
    name=NAME,
    description="Lazy PRM (Bohlin & Kavraki 2000), in numpy: a roadmap of valid samples "
    "joined to their nearest neighbours without checking the edges; a query checks only "
    "the edges of its shortest path, drops the invalid ones and searches again, growing the "
    "roadmap while start and goal are apart. Stops at the first valid path.",
    optimizing=False,
    uses_sampler=True,
    needs_projection=False,
    params=[
        ParamSpec(
            name="max_nearest_neighbors",
            type="int",
            default=10,
            minimum=1,
            maximum=1000,
            step=1,
            description="Nearest earlier nodes each new node is joined to (unchecked).",
        ),
        ParamSpec(
            name="range",
            type="float",
            default=0.0,
            minimum=0.0,
            maximum=10000.0,
            step=1.0,
            description="Longest edge (OMPL distance); 0 picks 20 % of the space's largest "
            "extent, as OMPL's LazyPRM does.",
        ),
        ParamSpec(
            name="samples_per_batch",
            type="int",
            default=100,
            minimum=1,
            maximum=1_000_000,
            step=1,
            description="Valid nodes added each time the roadmap grows (start and goal apart).",
        ),
    ],
    notes=[
        "Ours, not OMPL's (the wheel does not bind LazyPRM): it runs in this process's "
        "Python and numpy, with the same collision checks as the OMPL planners.",
        "planner_ids of its roadmap edges: 0 checked by the straight-line local planner, "
        "-1 never checked.",
    ],
)


def validate_lazy_params(params: Mapping[str, object]) -> dict[str, ParamValue]:
    """The parameters coerced and range-checked (:class:`~vizmo.planning.catalog.CatalogError`
    for a wrong one)."""
    return check_values(NAME, LAZY_PRM_SPEC.params, params)


@dataclass(frozen=True)
class LazyParams:
    max_nearest_neighbors: int
    max_distance: float
    """The longest edge (already resolved from ``range``)."""
    samples_per_batch: int

    @classmethod
    def of(cls, space: PlanningSpace, values: dict[str, ParamValue]) -> LazyParams:
        """``values`` validated (see :func:`validate_lazy_params`) with defaults filled in;
        a ``range`` of 0 becomes 20 % of the space's largest extent."""
        merged = {p.name: p.default for p in LAZY_PRM_SPEC.params} | values
        distance = float(merged["range"])
        if distance <= 0:
            distance = 0.2 * maximum_extent(space)
        return cls(
            max_nearest_neighbors=int(merged["max_nearest_neighbors"]),
            max_distance=distance,
            samples_per_batch=int(merged["samples_per_batch"]),
        )


def maximum_extent(space: PlanningSpace) -> float:
    """OMPL's ``getMaximumExtent`` of the space: the components' extents, summed."""
    total = 0.0
    for c in space.components:
        span = np.array(c.upper) - np.array(c.lower)
        total += float(np.linalg.norm(span))
        if c.kind is ComponentKind.SE2:
            total += _SE2_YAW_WEIGHT * np.pi
        elif c.kind is ComponentKind.SE3:
            total += np.pi / 2
    return total


def ompl_distance(space: PlanningSpace, a: FloatArray, b: FloatArray) -> FloatArray:
    """OMPL's distance between rows of reals (broadcast: (..., R) with (..., R)): per
    component the Euclidean distance of its vector part, plus half the yaw difference for
    SE(2) and the angle ``acos |q1 . q2|`` for SE(3); the components summed (weight 1)."""
    total = np.zeros(np.broadcast_shapes(a.shape, b.shape)[:-1])
    for c in space.components:
        total += np.linalg.norm(a[..., c.vector] - b[..., c.vector], axis=-1)
        if c.kind is ComponentKind.SE2:
            yaw = c.offset + 2
            total += _SE2_YAW_WEIGHT * np.abs(wrap_angle(a[..., yaw] - b[..., yaw]))
        elif c.kind is ComponentKind.SE3:
            q = slice(c.offset + 3, c.offset + 7)
            dot = np.abs(np.sum(a[..., q] * b[..., q], axis=-1))
            total += np.arccos(np.clip(dot, 0.0, 1.0))
    return total


NodeSource = Callable[[int, float], FloatArray]
"""``(count, deadline) -> (n, R)`` reals of up to ``count`` new valid nodes (fewer when the
deadline passes)."""
EdgeCheck = Callable[[FloatArray, FloatArray], BoolArray]
"""``(a, b) -> (E,)`` whether the straight-line edges between the rows of (E, R) reals are
valid (every local-planner point)."""


class LazyRoadmap:
    """The growing graph: node reals, and edges with their weights and checked marks."""

    def __init__(self, space: PlanningSpace, params: LazyParams) -> None:
        self.space, self.params = space, params
        self._reals = np.zeros((0, space.real_count))
        self._count = 0
        self._index: dict[bytes, int] = {}
        self._u = np.zeros(0, np.int64)
        self._v = np.zeros(0, np.int64)
        self._weight = np.zeros(0)
        self._checked = np.zeros(0, bool)
        self._alive = np.zeros(0, bool)
        self._keys: dict[int, int] = {}
        self.edges_checked = 0
        """Edges the queries checked (valid or not)."""
        self._vector_columns = np.concatenate(
            [np.arange(c.vector.start, c.vector.stop) for c in space.components]
        )

    @property
    def node_count(self) -> int:
        return self._count

    @property
    def reals(self) -> FloatArray:
        return self._reals[: self._count]

    def node(self, reals: FloatArray) -> int:
        """The row of a node holding exactly these reals, added (and joined to its
        neighbours) if there is none."""
        found = self._index.get(np.asarray(reals, np.float64).tobytes())
        if found is not None:
            return found
        return int(self.add_nodes(np.asarray(reals, np.float64)[None])[0])

    def add_nodes(self, reals: FloatArray, *, connect: bool = True) -> IntArray:
        """Rows for new nodes (already valid), each joined by unchecked edges to its nearest
        earlier nodes; a row equal to an existing node's is that node."""
        rows = np.empty(len(reals), np.int64)
        fresh: list[int] = []
        for i, row in enumerate(reals):
            key = row.tobytes()
            if key in self._index:
                rows[i] = self._index[key]
                continue
            if self._count == len(self._reals):
                grown = np.zeros((max(64, 2 * len(self._reals)), self.space.real_count))
                grown[: self._count] = self._reals[: self._count]
                self._reals = grown
            self._reals[self._count] = row
            self._index[key] = self._count
            rows[i] = self._count
            fresh.append(self._count)
            self._count += 1
        if connect and fresh:
            self._connect(np.array(fresh, np.int64))
        return rows

    def _connect(self, new: IntArray) -> None:
        """Join each new node to its k nearest earlier nodes within the range (OMPL's
        order: a new node looks among the nodes added before it), exactly, with a k-d tree
        over the vector parts, whose Euclidean distance is at most the OMPL distance: the
        OMPL distances of each node's Euclidean nearest bound the radius that holds its k
        nearest, and the nodes within that radius are the candidates."""
        k, limit = self.params.max_nearest_neighbors, self.params.max_distance
        earlier = int(new[-1])
        if earlier == 0:
            return
        columns = self._vector_columns
        tree = scipy.spatial.cKDTree(self._reals[:earlier, columns])
        points = self._reals[new]
        ask = min(k + len(new), earlier)
        _, first = tree.query(points[:, columns], k=ask, distance_upper_bound=limit)
        first = np.asarray(first, np.int64).reshape(len(new), ask)
        usable = first < new[:, None]  # found, and added before the new node
        bound = np.full((len(new), ask), np.inf)
        rows, cols = np.nonzero(usable)
        bound[rows, cols] = ompl_distance(self.space, points[rows], self._reals[first[rows, cols]])
        bound.sort(axis=1)
        radius = np.minimum(bound[:, min(k, ask) - 1], limit)
        found = tree.query_ball_point(points[:, columns], r=radius * (1 + 1e-9) + 1e-12)
        counts = np.array([len(f) for f in found], np.int64)
        total = int(counts.sum())
        targets = np.fromiter(itertools.chain.from_iterable(found), np.int64, total)
        owners = np.repeat(np.arange(len(new)), counts)
        keep = targets < new[owners]
        owners, targets = owners[keep], targets[keep]
        distance = ompl_distance(self.space, points[owners], self._reals[targets])
        near = distance <= limit
        owners, targets, distance = owners[near], targets[near], distance[near]
        order = np.lexsort((distance, owners))
        owners, targets, distance = owners[order], targets[order], distance[order]
        starts = np.searchsorted(owners, owners, side="left")
        first_k = np.arange(len(owners)) - starts < k
        pairs = np.column_stack([new[owners[first_k]], targets[first_k]])
        self.add_edges(pairs, distance[first_k])

    def add_edges(
        self, pairs: IntArray, weights: FloatArray, checked: BoolArray | None = None
    ) -> None:
        """Edges between node rows (each pair once, whichever direction; a known pair keeps
        its marks; a pair found invalid before stays out)."""
        pairs = np.sort(np.asarray(pairs, np.int64).reshape(-1, 2), axis=1)
        marks = np.zeros(len(pairs), bool) if checked is None else np.asarray(checked, bool)
        loops = pairs[:, 0] == pairs[:, 1]
        keys = pairs[:, 0] * (1 << 32) + pairs[:, 1]
        _, first = np.unique(keys, return_index=True)
        chosen = [i for i in np.sort(first).tolist() if not loops[i] and keys[i] not in self._keys]
        if not chosen:
            return
        at = len(self._u)
        for offset, i in enumerate(chosen):
            self._keys[int(keys[i])] = at + offset
        pick = np.array(chosen, np.int64)
        self._u = np.concatenate([self._u, pairs[pick, 0]])
        self._v = np.concatenate([self._v, pairs[pick, 1]])
        self._weight = np.concatenate([self._weight, np.asarray(weights, np.float64)[pick]])
        self._checked = np.concatenate([self._checked, marks[pick]])
        self._alive = np.concatenate([self._alive, np.ones(len(pick), bool)])

    def graph(self) -> tuple[FloatArray, IntArray, FloatArray, BoolArray]:
        """(N, R) node reals, (E, 2) edges not found invalid (lower row first, sorted),
        (E,) weights, (E,) checked."""
        alive = np.flatnonzero(self._alive)
        alive = alive[np.lexsort((self._v[alive], self._u[alive]))]
        edges = np.column_stack([self._u[alive], self._v[alive]]).reshape(-1, 2)
        return self.reals.copy(), edges, self._weight[alive], self._checked[alive]

    @property
    def edge_count(self) -> int:
        return int(self._alive.sum())

    def shortest_path(self, start: int, goal: int) -> tuple[IntArray, IntArray] | None:
        """(nodes, edge indices) of the shortest path over the edges not found invalid, or
        None when the two are not connected."""
        if start == goal:
            return np.array([start], np.int64), np.zeros(0, np.int64)
        alive = np.flatnonzero(self._alive)
        n = self._count
        # csgraph reads a stored zero as an edge of weight 0, but keep weights positive
        weights = np.maximum(self._weight[alive], 1e-12)
        rows = np.concatenate([self._u[alive], self._v[alive]])
        cols = np.concatenate([self._v[alive], self._u[alive]])
        ids = np.concatenate([alive, alive])
        graph = scipy.sparse.csr_matrix(
            (np.concatenate([weights, weights]), (rows, cols)), shape=(n, n)
        )
        found, before = scipy.sparse.csgraph.dijkstra(
            graph, directed=True, indices=[start], return_predecessors=True
        )
        distances, parents = found[0], before[0]
        if not np.isfinite(distances[goal]):
            return None
        nodes = [goal]
        while nodes[-1] != start:
            nodes.append(int(parents[nodes[-1]]))
        path = np.array(nodes[::-1], np.int64)
        numbers = scipy.sparse.csr_matrix((ids + 1.0, (rows, cols)), shape=(n, n))
        edges = np.asarray(numbers[path[:-1], path[1:]]).ravel().astype(np.int64) - 1
        return path, edges

    def check(self, edges: IntArray, check: EdgeCheck) -> BoolArray:
        """Check the given edges (indices) that are not checked yet, in one batch; mark the
        valid ones checked and drop the invalid ones. Whether each given edge is valid."""
        todo = edges[~self._checked[edges]]
        if len(todo):
            valid = check(self._reals[self._u[todo]], self._reals[self._v[todo]])
            self.edges_checked += len(todo)
            self._checked[todo[valid]] = True
            self._alive[todo[~valid]] = False
        return np.asarray(self._alive[edges], bool)


def solve(
    roadmap: LazyRoadmap,
    start: int,
    goal: int,
    *,
    deadline: float,
    grow: NodeSource,
    check: EdgeCheck,
    tick: Callable[[], None] | None = None,
) -> IntArray | None:
    """The node rows of a valid path from ``start`` to ``goal`` on the roadmap, or None when
    the deadline passes first. ``tick`` runs after each round (to report progress)."""
    while True:
        found = roadmap.shortest_path(start, goal)
        if found is not None:
            nodes, edges = found
            if roadmap.check(edges, check).all():
                return nodes
        elif time.perf_counter() < deadline:
            batch = grow(roadmap.params.samples_per_batch, deadline)
            roadmap.add_nodes(batch)
        if tick is not None:
            tick()
        if time.perf_counter() >= deadline:
            return None
