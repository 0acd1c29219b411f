"""Planner runs: an environment's queries solved by a planner of the catalog (OMPL's geometric
planners, or our Lazy PRM), with our collision code deciding what is valid, and the result as
our roadmap and path models.

Validity is ours throughout: a state is valid when :func:`vizmo.collision.check_batch` says
so, and a motion when every point our straight-line local planner puts on it is valid (the
points :func:`vizmo.collision.check_edges` checks). The roadmap's edges and the path's frames
therefore pass our own checks (:mod:`vizmo.planning.validity` answers them: single states
and motions by a :class:`vizmo.collision.single.StateChecker`, batches in one call).

**Chunks.** A run solves in chunks of OMPL's timed termination condition (C++, so no Python
runs inside a solve that could deadlock it: PRM looks for solutions in a thread of its own
that waits for the GIL the solving thread holds), each :data:`CHUNK_FRACTION` of
``progress_every`` long less what the last progress report took (the first counting from the
call, set-up included). OMPL planners keep their trees and roadmaps from one ``solve()`` to
the next, so the chunks add up to one long solve; between two, the planner's data is read
for a progress report. A planner that stops at its first solution stops there; an optimizing
one goes on until its time is up. Without a progress callback a segment is one ``solve()``.
Three planners cannot be chunked (:data:`ONE_SHOT`): FMT* and BFMT* plan once per problem (a
second ``solve()`` has no start state), and AORRTC crashes on a second ``solve()`` (OMPL
2.0.1); they solve in one call whose termination condition is a Python function (safe for
them: they run in the calling thread) that reports the elapsed time and the checks, without
reading the planner's data.

**Queries.** ``request.query`` picks one query of the set, or None all of them, on one
roadmap. Each pair of consecutive waypoints is one segment. The PRM family and Lazy PRM keep
their roadmap from segment to segment and query to query (``clearQuery``); the other planners
start afresh for each segment, and the roadmap holds all their graphs. Every solution path
is part of the roadmap too (BIT*'s data is never read, see :data:`NO_PLANNER_DATA`, so its
roadmap is its solution paths). A query stops after a segment without an exact solution
(the next would not start where it ends). An optimizing planner gets an equal share of the
time left for each segment left; the others may use all of it.

**Simplification** (``request.simplify``) runs OMPL's path simplifier and keeps its result
only when every point our local planner puts on it is valid (see :func:`_shorten`).

**Continuing a roadmap** (``roadmap=``). PRM and PRM* cannot be given a graph (the bindings
have no ``PRM(si, PlannerData)`` constructor, nor a way to add a milestone), so the nodes are
fed back as the sampler's first samples, in order, before the first solve: PRM adds each as
a milestone and joins it to its nearest neighbours as it did when it built the roadmap. The
old edges are checked once, in one batch, first (the invalid ones dropped), and PRM's checks
of them are then answered from that; the result holds every old node and valid edge, also
those PRM does not join again. Lazy PRM takes the graph as it is (its edges unchecked).
Other planners do not continue a roadmap.

Every OMPL object lives in one function's scope (:func:`_run_ompl`, :func:`_run_lazy`), so
none outlives the run (nanobind reports those at exit).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou
from pydantic import ValidationError

from vizmo.collision import BOUNDARY, CollisionWorld, check_batch
from vizmo.collision.local_planner import RESOLUTION
from vizmo.model import Environment, Path, QuerySet, Roadmap
from vizmo.model.arrays import FloatArray, IntArray
from vizmo.planning import lazy_prm, samplers
from vizmo.planning.catalog import (
    PLANNERS,
    CatalogError,
    PlannerSpec,
    create_planner,
    planner_spec,
    validate_params,
)
from vizmo.planning.request import ParamValue, PlanRequest, Progress
from vizmo.planning.space import PlanningSpace, SpaceError, State
from vizmo.planning.validity import MotionValidator, Validity

CHUNK_FRACTION = 0.8
"""A chunk's length as a fraction of ``progress_every``, less what the last report took
(reading the roadmap, which grows with it)."""
CHUNK_LEAST = 0.2
"""A chunk's least length as a fraction of ``progress_every``."""
SIMPLIFY_FRACTION = 0.1
"""Seconds of path simplification per run, as a fraction of the time limit (at least
:data:`SIMPLIFY_LEAST`, at most :data:`SIMPLIFY_LIMIT`), shared by the segments; not
counted in :attr:`PlanResult.time`. OMPL checks the time between its simplification steps,
so a step may run past it."""
SIMPLIFY_LEAST = 0.2
SIMPLIFY_LIMIT = 2.0
ONE_SHOT = frozenset({"FMT", "BFMT", "AORRTC"})
"""Planners that solve in one ``solve()`` call (see the module's docstring)."""
NO_PLANNER_DATA = frozenset({"BITstar"})
"""Planners whose data is not read: BIT*'s ``getPlannerData`` after a solve leaks the space
information (OMPL 2.0.1), so its roadmap holds only its solution paths."""
KEEPS_ROADMAP = frozenset({"PRM", "PRMstar", lazy_prm.NAME})
"""Planners that keep one roadmap across segments and queries, and continue one."""
_EARLY = 0.9
"""A chunk that ends before this fraction of its time was stopped by the planner itself."""
_LAZY_BATCH = 32
"""The fewest candidates Lazy PRM's sampler draws in one round."""


class PlanningError(ValueError):
    """The problem cannot be planned as given: an unknown planner or parameter, a robot
    without a query, a start or goal out of bounds or in collision, a planner that cannot
    plan on the space."""


@dataclass(frozen=True)
class QueryOutcome:
    """What one query of the run gave."""

    index: int
    """The query's index in the query set."""
    solved: bool
    """Every segment has a solution (the last one possibly approximate)."""
    exact: bool
    """Every segment reaches its goal."""
    path_length: float
    """OMPL length (sum of distances) of the solution as the planner found it; 0 without."""
    simplified_length: float
    """The same after simplification (equal to ``path_length`` without it)."""
    time: float
    """Seconds the planner spent on this query's segments."""


@dataclass(frozen=True)
class PlanResult:
    request: PlanRequest
    """What was asked (planner name as given; parameters as validated, defaults left out)."""
    solved: bool
    """Every query solved (see :attr:`QueryOutcome.solved`)."""
    exact: bool
    """Every query exact."""
    time: float
    """Seconds of planning: setting up, solving every segment, growing the roadmap (not the
    checks of a roadmap given to continue, nor simplification)."""
    roadmap: Roadmap
    """The planner's graph for the first robot: one node per vertex (ids 0..N-1), each
    undirected edge once with its OMPL distance as weight. Lazy PRM marks its checked edges
    in ``planner_ids`` (see :mod:`vizmo.planning.lazy_prm`)."""
    roadmaps: dict[int, Roadmap]
    """The same graph for every robot (robot index -> its configurations in the nodes)."""
    paths: list[Path | None]
    """Per query (in the order of :attr:`queries`) its solution through the waypoints,
    simplified when asked, split into our local planner's steps; None for a query without a
    solution. Node ids name the roadmap vertices it passes through."""
    queries: list[QueryOutcome]
    nodes: int
    edges: int
    connected_components: int
    path_length: float
    """Summed over the queries (one query: its length)."""
    simplified_length: float
    """Summed over the queries."""
    collision_checks: int
    """Configurations checked for collision: states, and the points of motions."""
    simplify_time: float = 0.0
    """Seconds spent simplifying paths."""
    notes: list[str] = field(default_factory=list)
    """Remarks on the run (e.g. a sampler that the planner does not use)."""

    @property
    def path(self) -> Path | None:
        """The first query's path."""
        return self.paths[0] if self.paths else None


# --- planners and requests ------------------------------------------------------------------


def planner_names() -> dict[str, str]:
    """Every planner a run takes: lower-case name -> name (the catalog's and Lazy PRM)."""
    return {name.lower(): name for name in [*PLANNERS, lazy_prm.NAME]}


def planner_specs() -> list[PlannerSpec]:
    """The catalog's planners, then Lazy PRM (ours)."""
    return [*PLANNERS.values(), lazy_prm.LAZY_PRM_SPEC]


def find_planner(name: str) -> PlannerSpec:
    """The planner called ``name`` in any case, Lazy PRM included
    (:class:`~vizmo.planning.catalog.CatalogError` for an unknown one)."""
    if name.strip().lower() == lazy_prm.NAME.lower():
        return lazy_prm.LAZY_PRM_SPEC
    try:
        return planner_spec(name)
    except CatalogError:
        raise CatalogError(
            f"unknown planner {name!r}: expected one of {sorted(planner_names().values())}"
        ) from None


def check_params(spec: PlannerSpec, params: Mapping[str, object]) -> dict[str, ParamValue]:
    """The planner's parameters coerced to their types and checked
    (:class:`~vizmo.planning.catalog.CatalogError` for a wrong one); Lazy PRM's too."""
    if spec is lazy_prm.LAZY_PRM_SPEC:
        return lazy_prm.validate_lazy_params(dict(params))
    return validate_params(spec, params)


# --- validity --------------------------------------------------------------------------------


class _Seeded(ob.ValidStateSampler):  # type: ignore[misc]
    """A valid-state sampler that hands out given states first (a continued roadmap's
    nodes, in order), then those of the sampler it wraps."""

    def __init__(self, si: Any, inner: Any, seeds: list[FloatArray], space: PlanningSpace):
        super().__init__(si)
        self._inner, self._seeds, self._space = inner, seeds, space

    def sample(self, state: State) -> bool:
        if self._seeds:
            self._space.write(state, self._seeds.pop())
            return True
        return bool(self._inner.sample(state))

    def sampleNear(self, state: State, near: State, distance: float) -> bool:  # noqa: N802
        return bool(self._inner.sampleNear(state, near, distance))


# --- queries and waypoints -------------------------------------------------------------------


def _waypoints(environment: Environment, queries: QuerySet, query: int) -> dict[int, FloatArray]:
    """Every robot's (W, D) waypoints of the chosen query, checked for shape."""
    if not 0 <= query < len(queries.queries):
        raise PlanningError(f"no query {query}: the set has {len(queries.queries)}")
    given = queries.queries[query].waypoints
    robots = range(len(environment.robots))
    missing = [r for r in robots if r not in given]
    if missing:
        raise PlanningError(f"robot {missing[0]} has no configurations in query {query}")
    extra = sorted(set(given) - set(robots))
    if extra:
        raise PlanningError(f"query {query} names robot {extra[0]}, which does not exist")
    counts = {len(given[r]) for r in robots}
    if len(counts) > 1:
        raise PlanningError(f"the robots of query {query} have different waypoint counts")
    if counts.pop() < 2:
        raise PlanningError(f"query {query} has no goal: it needs 2 or more configurations")
    return {r: given[r] for r in robots}


def _describe(index: int) -> str:
    return f"{'start' if index == 0 else 'goal'} configuration {index}"


def _check_waypoints(
    world: CollisionWorld, space: PlanningSpace, waypoints: dict[int, FloatArray], query: int
) -> None:
    """Raise a :class:`PlanningError` naming the first waypoint that is not plannable."""
    of = "" if query == 0 else f" of query {query}"
    for r, configs in waypoints.items():
        size = space.layouts[r].size
        if configs.shape[1] != size:
            raise PlanningError(
                f"robot {r} has {size} degrees of freedom, its waypoints{of} {configs.shape[1]}"
            )
    for c in space.components:
        bounded = list(c.columns[: len(c.lower)])
        values = waypoints[c.robot][:, bounded]
        outside = (values < np.array(c.lower)) | (values > np.array(c.upper))
        for i, j in zip(*np.nonzero(outside), strict=True):
            dof = space.layouts[c.robot].dofs[bounded[j]]
            raise PlanningError(
                f"{_describe(int(i))}{of} of robot {c.robot} is out of bounds: {dof.name} = "
                f"{values[i, j]:g} is not in [{c.lower[j]:g}, {c.upper[j]:g}]"
            )
    result = check_batch(world, waypoints)
    assert result.collisions is not None
    for i, pairs in enumerate(result.collisions):
        if pairs:
            part, other = pairs[0]
            robot = part.split("/")[1]
            what = "leaves the boundary" if other == BOUNDARY else f"collides with {other}"
            where = "" if part == f"robot/{robot}" else f" ({part})"
            raise PlanningError(f"{_describe(i)}{of} of robot {robot}{where} {what}")


# --- graphs ----------------------------------------------------------------------------------


Graph = tuple[FloatArray, IntArray, FloatArray]
"""(N, R) reals of vertices, (E, 2) undirected edges between their rows, (E,) weights."""


def _empty_graph(space: PlanningSpace) -> Graph:
    return np.zeros((0, space.real_count)), np.zeros((0, 2), np.int64), np.zeros(0)


def _read_graph(space: PlanningSpace, planner: Any) -> Graph:
    """The planner's graph, read out before the planner drops (and frees) its states; each
    undirected edge once, weighted by its OMPL distance."""
    si = planner.getSpaceInformation()
    data = ob.PlannerData(si)
    planner.getPlannerData(data)
    count = data.numVertices()
    states = [data.getVertex(i).getState() for i in range(count)]
    pairs = [
        (i, j)
        for i in range(count)
        for j in data.getEdges(i)
        if i < j or not data.edgeExists(j, i)  # PRM lists each edge both ways
    ]
    weights = [si.distance(states[i], states[j]) for i, j in pairs]
    reals = np.array([space.read(s) for s in states]).reshape(count, space.real_count)
    return reals, np.array(pairs, np.int64).reshape(-1, 2), np.array(weights, np.float64)


def _chain(space: PlanningSpace, states: FloatArray) -> Graph:
    """A solution path as a graph: its states, each joined to the next (valid motions)."""
    pairs = np.column_stack([np.arange(len(states) - 1), np.arange(1, len(states))])
    return states, pairs, lazy_prm.ompl_distance(space, states[:-1], states[1:])


def _merge(graphs: list[Graph]) -> Graph:
    """One graph of several, a vertex that several hold (a waypoint) becoming one node, in
    order of first appearance; no edge twice, no edge from a node to itself."""
    offsets = np.cumsum([0] + [len(g[0]) for g in graphs])
    values = np.concatenate([g[0] for g in graphs])
    pairs = np.concatenate([g[1] + o for g, o in zip(graphs, offsets, strict=False)])
    weights = np.concatenate([g[2] for g in graphs])
    if len(values) == 0:
        return values, pairs.reshape(0, 2), weights
    _, first, inverse = np.unique(values, axis=0, return_index=True, return_inverse=True)
    order = np.argsort(first)
    rank = np.empty(len(first), np.int64)
    rank[order] = np.arange(len(first))
    edges = np.sort(rank[inverse.reshape(-1)][pairs], axis=1)
    edges, keep = np.unique(edges, axis=0, return_index=True)
    loops = edges[:, 0] == edges[:, 1]
    return values[first[order]], edges[~loops], weights[keep][~loops]


def _roadmap(
    space: PlanningSpace, graph: Graph, robot: int, planner_ids: IntArray | None = None
) -> Roadmap:
    nodes, edges, weights = graph
    configs = space.to_configs(nodes)[robot] if len(nodes) else np.zeros((0, 0))
    if not len(nodes):
        configs = np.zeros((0, space.layouts[robot].size))
    extra: dict[str, object] = {"robot": robot}
    if planner_ids is not None:
        extra["planner_ids"] = planner_ids
    return Roadmap.from_arrays(np.arange(len(nodes)), configs, edges, weights, **extra)


def _seed_graph(
    roadmap: Roadmap,
    environment: Environment,
    space: PlanningSpace,
    validity: Validity,
    *,
    check_motions: bool,
) -> Graph:
    """The given roadmap as a graph over reals, its invalid nodes (and their edges) left
    out, and with ``check_motions`` its invalid edges too (the valid ones remembered)."""
    if len(environment.robots) != 1:
        raise PlanningError("continuing a roadmap needs an environment with one robot")
    size = space.layouts[0].size
    if roadmap.robot != 0 or roadmap.dof_count != size:
        raise PlanningError(
            f"the roadmap is not one of robot 0 ({size} degrees of freedom): robot "
            f"{roadmap.robot}, {roadmap.dof_count}"
        )
    reals = space.to_reals({0: roadmap.configs})
    keep = validity.valid(reals) if len(reals) else np.zeros(0, bool)
    pairs = roadmap.undirected_edges()
    pairs = pairs[keep[pairs[:, 0]] & keep[pairs[:, 1]] & (pairs[:, 0] != pairs[:, 1])]
    if check_motions and len(pairs):
        fine = validity.edges(reals[pairs[:, 0]], reals[pairs[:, 1]])
        pairs = pairs[fine]
        validity.remember(reals[pairs[:, 0]], reals[pairs[:, 1]])
    row = np.cumsum(keep) - 1
    weights = lazy_prm.ompl_distance(space, reals[pairs[:, 0]], reals[pairs[:, 1]])
    return reals[keep], row[pairs].reshape(-1, 2), weights


# --- progress ----------------------------------------------------------------------------------


class _Reporter:
    """Progress reports, one when :meth:`due` unless forced; ``graph`` reads the roadmap as
    it stands (it is called between chunks only). The first is due counting from when the
    run was asked for (``called``: the set-up counts), each next from the last."""

    def __init__(
        self,
        callback: Callable[[Progress], None] | None,
        every: float,
        *,
        called: float,
        began: float,
        validity: Validity,
        space: PlanningSpace,
    ) -> None:
        self.callback, self.every, self.began = callback, every, began
        self.validity, self.space = validity, space
        self.last = called
        """When the last report was made."""
        self.cost = 0.0
        """Seconds the last report took."""
        self.counts = (0, 0, 0)
        self.snapshot_checks = -1
        """The checks made when the last report with a roadmap was made."""

    def _due_at(self) -> float:
        return self.last + self.every * CHUNK_FRACTION - self.cost

    @property
    def chunk(self) -> float:
        """Seconds to solve until the next report is due."""
        return max(self._due_at() - time.perf_counter(), self.every * CHUNK_LEAST)

    def due(self) -> bool:
        return self.callback is not None and time.perf_counter() >= self._due_at()

    def report(self, graph: Callable[[], Graph] | None, *, force: bool = False) -> None:
        """A report with the roadmap that ``graph`` reads (None: the counts of the last).
        A forced report with a roadmap is left out when the last one had a roadmap and no
        check was made since (nothing changed)."""
        if self.callback is None or not (force or self.due()):
            return
        if force and graph is not None and self.snapshot_checks == self.validity.checks:
            return
        began = time.perf_counter()
        snapshot = None
        if graph is not None:
            snapshot = _roadmap(self.space, graph(), 0)
            self.counts = (snapshot.node_count, snapshot.edge_count, snapshot.component_count)
            self.snapshot_checks = self.validity.checks
        now = time.perf_counter()
        nodes, edges, components = self.counts
        self.callback(
            Progress(
                elapsed=now - self.began,
                nodes=nodes,
                edges=edges,
                components=components,
                collision_checks=self.validity.checks,
                snapshot=snapshot,
            )
        )
        self.last = time.perf_counter()
        self.cost = self.last - began


# --- the runs ----------------------------------------------------------------------------------


@dataclass
class _Segments:
    """What solving one query's segments gave."""

    states: list[FloatArray] = field(default_factory=list)
    """Each solved segment's path as (K, R) reals."""
    solved: bool = True
    exact: bool = True
    time: float = 0.0
    stopped: bool = False
    """A segment had no exact solution: the query ends there."""

    def add(self, states: FloatArray | None, exact: bool, *, last: bool) -> None:
        """One more segment's result: its states (None without a solution) and whether it
        reaches its goal (an approximate solution counts as solved for the last segment)."""
        if states is not None:
            self.states.append(states)
        if not exact:
            self.exact = False
            self.solved = states is not None and last
            self.stopped = True


@dataclass
class _Job:
    """Everything a run needs besides the OMPL objects."""

    spec: PlannerSpec
    params: dict[str, ParamValue]
    request: PlanRequest
    space: PlanningSpace
    validity: Validity
    queries: list[dict[int, FloatArray]]
    seed: Graph | None
    reporter: _Reporter
    deadline: float
    milestones: int

    def segment_count(self) -> int:
        return sum(len(w[0]) - 1 for w in self.queries)

    def last(self, query: int) -> int:
        """The index of the query's last segment."""
        return len(self.queries[query][0]) - 2

    def segments(self) -> Iterator[tuple[int, int, FloatArray, FloatArray]]:
        """(query, segment, start reals, goal reals) in order."""
        for q, waypoints in enumerate(self.queries):
            reals = self.space.to_reals(waypoints)
            for k in range(len(reals) - 1):
                yield q, k, reals[k], reals[k + 1]

    def segment_deadline(self, left_segments: int) -> float:
        """When the next segment must end: an optimizing planner gets its share of the
        time left, the others all of it."""
        now = time.perf_counter()
        if self.spec.optimizing and left_segments > 1:
            return now + max(self.deadline - now, 0.0) / left_segments
        return self.deadline


@dataclass
class _Outcome:
    """A run's raw result (reals), before it becomes models."""

    queries: list[_Segments]
    graph: Graph
    planner_ids: IntArray | None = None
    simplified: list[list[FloatArray]] = field(default_factory=list)
    simplify_time: float = 0.0
    grazing: int = 0
    """Segments whose solution, as the planner gave it, has points of our local planner
    that are not valid (checked before simplifying)."""


def _setup_rng(seed: int | None) -> np.random.Generator:
    ou.setLogLevel(ou.LOG_NONE)  # setSeed complains once any RNG exists, yet reseeds
    if seed is not None:
        ou.RNG.setSeed(seed)
    ou.setLogLevel(ou.LOG_WARN)
    return np.random.default_rng(seed)


def _allocator(job: _Job, rng: np.random.Generator) -> samplers.SamplerAllocator:
    """The request's sampler (checked already), drawing from ``rng``."""
    return samplers.sampler_allocator(
        job.request.sampler,
        dict(job.request.sampler_params),
        job.space,
        job.validity,
        rng,
        clearance=samplers.world_clearance(job.validity.world, job.space),
    )


def _space_information(
    job: _Job, allocator: samplers.SamplerAllocator, seeds: list[FloatArray]
) -> tuple[Any, list[Any]]:
    """The space information with our checks and the request's sampler (handing out the
    ``seeds`` first), and the Python objects OMPL uses, to keep alive while it does."""
    space, validity = job.space, job.validity
    si = ob.SpaceInformation(space.space)
    si.setStateValidityChecker(validity.state)
    made: list[Any] = []

    def allocate_sampler(owner: Any) -> Any:
        sampler = allocator(owner)
        if seeds:
            made.append(_Seeded(owner, sampler, seeds, space))
            return made[-1]
        return sampler

    si.setValidStateSamplerAllocator(allocate_sampler)
    validator = MotionValidator(si, validity)
    si.setMotionValidator(validator)
    si.setup()
    return si, [validator, allocate_sampler, made, allocator]


def _simplify(si: Any, validity: Validity, outcome: _Outcome, budget: float, enabled: bool) -> None:
    """Each solved segment's states shortened within ``budget`` seconds in all (each
    segment its share); unchanged without ``enabled``. See :func:`_shorten`."""
    began = time.perf_counter()
    count = sum(len(q.states) for q in outcome.queries)
    outcome.simplified = []
    done = 0
    for query in outcome.queries:
        shortened = []
        for states in query.states:
            if not validity.valid(validity.frames(states)[0]).all():
                outcome.grazing += 1  # a planner's own shortcuts (AORRTC simplifies)
            if not enabled or len(states) < 3:
                shortened.append(states)
                continue
            share = max(budget - (time.perf_counter() - began), 0.0) / max(count - done, 1)
            shortened.append(_shorten(si, validity, states, max(share, 1e-3)))
            done += 1
        outcome.simplified.append(shortened)
    outcome.simplify_time = time.perf_counter() - began


def _shorten(si: Any, validity: Validity, states: FloatArray, seconds: float) -> FloatArray:
    """A path's states after OMPL's simplifier, if every point our local planner puts on
    the result is valid; else after the vertex shortcuts alone (which join existing states
    only, each new motion checked); else as they were.

    OMPL's ``simplify`` also shortcuts to states it puts on a segment and subdivides the
    path for smoothing, and it does not check those new pieces point by point: they lie on
    motions that were valid at the checking resolution, but our local planner's points on
    a piece are not those of the motion it lies on, and may graze an obstacle."""
    space = validity.space
    stop = ob.timedPlannerTerminationCondition(seconds)
    for full in (True, False):
        path = og.PathGeometric(si, space.new_states(states))
        simplifier = og.PathSimplifier(si)
        if full:
            simplifier.simplify(path, stop, False)
        else:
            simplifier.reduceVertices(path)
            simplifier.collapseCloseVertices(path)
        shorter = np.array([space.read(s) for s in path.getStates()])
        del path
        if validity.valid(validity.frames(shorter)[0]).all():
            return shorter
    return states


def _solution(setup: Any, space: PlanningSpace) -> FloatArray:
    solution = setup.getSolutionPath()  # a reference into the problem definition
    states = np.array([space.read(s) for s in solution.getStates()])
    del solution
    return states


def _solve_ompl_segment(
    setup: Any, planner: Any, job: _Job, deadline: float, graph: Callable[[], Graph]
) -> tuple[bool, bool]:
    """Solve the problem definition's current start and goal until ``deadline`` (in
    chunks, see the module's docstring): (solved, exact)."""
    pdef = setup.getProblemDefinition()
    reporter = job.reporter
    if job.spec.name in ONE_SHOT:

        def stop() -> bool:
            reporter.report(None)  # counts only: the planner's data is not read mid-solve
            return time.perf_counter() >= deadline

        if reporter.callback is None:
            setup.solve(ob.timedPlannerTerminationCondition(max(deadline - time.perf_counter(), 0)))
        else:
            setup.solve(ob.PlannerTerminationCondition(stop))
        reporter.report(graph, force=True)
        return bool(pdef.hasSolution()), bool(pdef.hasExactSolution())
    while True:
        left = deadline - time.perf_counter()
        if left <= 0:
            break
        chunk = min(reporter.chunk, left) if reporter.callback is not None else left
        began = time.perf_counter()
        setup.solve(ob.timedPlannerTerminationCondition(chunk))
        early = time.perf_counter() - began < _EARLY * chunk
        reporter.report(graph)
        if pdef.hasExactSolution() and (early or not job.spec.optimizing):
            break
        if early and not pdef.hasExactSolution():
            break  # the planner gave up (it has nothing more to try)
    return bool(pdef.hasSolution()), bool(pdef.hasExactSolution())


def _grow_prm(
    planner: Any, job: _Job, graph: Callable[[], Graph], done: Callable[[], bool]
) -> None:
    """Grow a PRM's roadmap until ``done`` or the deadline, in chunks with reports.
    ``growRoadmap`` runs in this thread alone, so a Python condition cannot deadlock it."""
    reporter = job.reporter
    while not done() and time.perf_counter() < job.deadline:
        end = min(time.perf_counter() + reporter.chunk, job.deadline)

        def stop(end: float = end) -> bool:
            return done() or time.perf_counter() >= end

        planner.growRoadmapPtc(ob.PlannerTerminationCondition(stop))
        reporter.report(graph)


def _run_ompl(job: _Job) -> _Outcome:
    """An OMPL planner's run: every OMPL object is made and dropped here."""
    space, validity = job.space, job.validity
    rng = _setup_rng(job.request.seed)
    seeds = [] if job.seed is None else list(job.seed[0][::-1])
    si, keep_alive = _space_information(job, _allocator(job, rng), seeds)
    setup = og.SimpleSetup(si)
    try:
        planner = create_planner(job.spec.name, si, job.params)
    except RuntimeError as error:  # OMPL's exceptions
        error.__traceback__ = None
        raise PlanningError(f"{job.spec.name}: {error}") from None
    setup.setPlanner(planner)
    keeps = job.spec.name in KEEPS_ROADMAP
    dropped: list[Graph] = [] if job.seed is None else [job.seed]
    readable = job.spec.name not in NO_PLANNER_DATA

    def graph() -> Graph:
        own = [_read_graph(space, planner)] if readable else []
        return _merge([_empty_graph(space), *dropped, *own])

    outcomes: list[_Segments] = []
    left = job.segment_count()
    used = False
    for q, k, a, b in job.segments():
        if k == 0:
            outcomes.append(_Segments())
        current = outcomes[-1]
        left -= 1
        if current.stopped:
            continue
        if used:
            if keeps:
                planner.clearQuery()
            else:
                if readable:
                    dropped.append(_read_graph(space, planner))
                planner.clear()
            setup.getProblemDefinition().clearSolutionPaths()
        ends = space.new_states(np.stack([a, b]))
        setup.setStartAndGoalStates(ends[0], ends[1])
        if not used:
            setup.setup()
            if seeds:
                _grow_prm(planner, job, graph, lambda: not seeds)
            used = True
        began = time.perf_counter()
        deadline = job.segment_deadline(left + 1)
        solved, exact = _solve_ompl_segment(setup, planner, job, deadline, graph)
        current.time += time.perf_counter() - began
        states = _solution(setup, space) if solved else None
        current.add(states, exact, last=k == job.last(q))
        if states is not None:
            dropped.append(_chain(space, states))
    if job.milestones and isinstance(planner, og.PRM):
        target = job.milestones
        _grow_prm(planner, job, graph, lambda: planner.milestoneCount() >= target)
    final = graph()
    job.reporter.report(lambda: final, force=True)
    outcome = _Outcome(queries=outcomes, graph=final)
    _simplify(si, validity, outcome, _simplify_budget(job.request), job.request.simplify)
    del keep_alive
    return outcome


def _simplify_budget(request: PlanRequest) -> float:
    fraction = SIMPLIFY_FRACTION * request.time_limit
    return min(max(fraction, SIMPLIFY_LEAST), SIMPLIFY_LIMIT)


def _run_lazy(job: _Job) -> _Outcome:
    """A Lazy PRM run (ours); OMPL serves only its samplers and the path simplifier, made
    and dropped here."""
    space, validity = job.space, job.validity
    rng = _setup_rng(job.request.seed)
    allocator = _allocator(job, rng)
    si, keep_alive = _space_information(job, allocator, [])
    roadmap = lazy_prm.LazyRoadmap(space, lazy_prm.LazyParams.of(space, job.params))
    if job.seed is not None:
        nodes, edges, weights = job.seed
        roadmap.add_nodes(nodes, connect=False)
        roadmap.add_edges(edges, weights)
    strategy = allocator.strategy

    def draw(count: int) -> FloatArray:
        return space.sample_uniform(rng, count)

    def grow(count: int, deadline: float) -> FloatArray:
        """Up to ``count`` valid nodes of the sampler's strategy (batched checks), until
        the deadline or the next progress report is due."""
        end = min(deadline, time.perf_counter() + job.reporter.chunk)
        found: list[FloatArray] = []
        total = 0
        while total < count and time.perf_counter() < end:
            batch = strategy.propose(draw, max(count - total, _LAZY_BATCH))
            found.append(batch)
            total += len(batch)
        return np.concatenate([np.zeros((0, space.real_count)), *found])[:count]

    def graph() -> Graph:
        nodes, edges, weights, _ = roadmap.graph()
        return nodes, edges, weights

    def tick() -> None:
        job.reporter.report(graph)

    outcomes: list[_Segments] = []
    left = job.segment_count()
    for _, k, a, b in job.segments():
        if k == 0:
            outcomes.append(_Segments())
        current = outcomes[-1]
        left -= 1
        if current.stopped:
            continue
        began = time.perf_counter()
        start, goal = roadmap.node(a), roadmap.node(b)
        found = lazy_prm.solve(
            roadmap,
            start,
            goal,
            deadline=job.segment_deadline(left + 1),
            grow=grow,
            check=validity.edges,
            tick=tick,
        )
        current.time += time.perf_counter() - began
        current.add(None if found is None else roadmap.reals[found], found is not None, last=False)
    job.reporter.report(graph, force=True)
    nodes, edges, weights, checked = roadmap.graph()
    ids = np.where(checked, lazy_prm.CHECKED, lazy_prm.UNCHECKED).astype(np.int64)
    outcome = _Outcome(queries=outcomes, graph=(nodes, edges, weights), planner_ids=ids)
    _simplify(si, validity, outcome, _simplify_budget(job.request), job.request.simplify)
    del keep_alive
    return outcome


def _path(
    validity: Validity, space: PlanningSpace, nodes: FloatArray, segments: list[FloatArray]
) -> Path:
    """The segments' states joined (each next segment starts where the last ended), split
    into local-planner steps; node ids where a state is a roadmap vertex."""
    states = np.concatenate([segments[0], *(s[1:] for s in segments[1:])])
    index = {row.tobytes(): i for i, row in enumerate(nodes)}
    state_nodes = np.array([index.get(row.tobytes(), -1) for row in states], np.int64)
    frames, rows = validity.frames(states)
    ids = np.where(rows >= 0, state_nodes[np.maximum(rows, 0)], -1)
    configs = space.to_configs(frames)
    return Path(configs=configs, node_ids={r: ids for r in configs})


def _length(space: PlanningSpace, segments: list[FloatArray]) -> float:
    return float(sum(lazy_prm.ompl_distance(space, s[:-1], s[1:]).sum() for s in segments))


def plan_request(
    environment: Environment,
    queries: QuerySet,
    request: PlanRequest,
    *,
    roadmap: Roadmap | None = None,
    progress: Callable[[Progress], None] | None = None,
    progress_every: float = 0.5,
    milestones: int = 0,
) -> PlanResult:
    """Run ``request`` on the environment (its meshes loaded) and its query set.

    ``roadmap``: a roadmap of the (single) robot to continue from (PRM, PRM*, Lazy PRM).
    ``progress`` is called at least every ``progress_every`` seconds while the planner
    runs, with the roadmap so far (its counts only while FMT*, BFMT* or AORRTC solve).
    ``milestones``: PRM and PRM* stop at their first solution; with this they go on growing
    the roadmap afterwards until it has that many milestones (within the time limit).

    A sampler given to a planner that draws no valid samples has no effect; the result's
    notes say so. ``seed`` seeds OMPL's random numbers and our samplers: runs repeat as far
    as the planner is deterministic (PRM's solution thread makes when it stops vary).
    Raises :class:`PlanningError` for anything about the request or the problem (unknown
    planner or parameter included).
    """
    called = time.perf_counter()
    if not progress_every > 0:
        raise PlanningError(f"progress_every must be positive, got {progress_every}")
    try:
        spec = find_planner(request.planner)
        params = check_params(spec, request.params)
        sampler = samplers.sampler_spec(request.sampler)
        samplers.validate_sampler_params(sampler, dict(request.sampler_params))
    except CatalogError as error:
        raise PlanningError(str(error)) from None
    notes = []
    if request.sampler is not None and not spec.uses_sampler:
        notes.append(
            f"the sampler {request.sampler!r} has no effect: {spec.name} draws no valid "
            "samples (only PRM, PRM*, BKPIECE1 and LazyPRM do)"
        )
    if roadmap is not None and spec.name not in KEEPS_ROADMAP:
        raise PlanningError(
            f"{spec.name} cannot continue a roadmap: only {', '.join(sorted(KEEPS_ROADMAP))} do"
        )
    indices = [request.query] if request.query is not None else list(range(len(queries.queries)))
    if not indices:
        raise PlanningError("the query set holds no query")
    waypoints = [_waypoints(environment, queries, i) for i in indices]
    world = CollisionWorld(environment)
    try:
        space = PlanningSpace(environment, world.scene_bounds())
    except SpaceError as error:
        raise PlanningError(str(error)) from None
    if not spec.compound_spaces and len(space.components) > 1:
        raise PlanningError(
            f"{spec.name} does not plan on compound state spaces (several robots, or a base "
            "with joints): OMPL's informed sampling supports only real vector, SE(2) and "
            "SE(3) spaces"
        )
    for index, given in zip(indices, waypoints, strict=True):
        _check_waypoints(world, space, given, index)
    validity = Validity(space, world, request.resolution)
    seed = None
    if roadmap is not None:
        lazy = spec is lazy_prm.LAZY_PRM_SPEC
        seed = _seed_graph(roadmap, environment, space, validity, check_motions=not lazy)
    began = time.perf_counter()
    job = _Job(
        spec=spec,
        params=params,
        request=request,
        space=space,
        validity=validity,
        queries=waypoints,
        seed=seed,
        reporter=_Reporter(
            progress,
            progress_every,
            called=called,
            began=began,
            validity=validity,
            space=space,
        ),
        deadline=began + request.time_limit,
        milestones=milestones,
    )
    try:
        outcome = _run_lazy(job) if spec is lazy_prm.LAZY_PRM_SPEC else _run_ompl(job)
    except RuntimeError as error:  # OMPL's exceptions, e.g. a planner unfit for the space
        error.__traceback__ = None  # its frames hold the OMPL objects
        raise PlanningError(f"{spec.name}: {error}") from None
    spent = time.perf_counter() - began - outcome.simplify_time
    if outcome.grazing:
        notes.append(
            f"{outcome.grazing} segment(s) of {spec.name}'s solution graze an obstacle "
            "between the states it checked (at our local planner's resolution)"
        )
    return _result(job, outcome, indices, spent, notes)


def _result(
    job: _Job, outcome: _Outcome, indices: list[int], spent: float, notes: list[str]
) -> PlanResult:
    space, validity = job.space, job.validity
    nodes = outcome.graph[0]
    roadmaps = {r: _roadmap(space, outcome.graph, r, outcome.planner_ids) for r in space.robots}
    paths: list[Path | None] = []
    outcomes = []
    for index, segments, simplified in zip(
        indices, outcome.queries, outcome.simplified, strict=True
    ):
        paths.append(_path(validity, space, nodes, simplified) if simplified else None)
        outcomes.append(
            QueryOutcome(
                index=index,
                solved=segments.solved and bool(segments.states),
                exact=segments.exact and bool(segments.states),
                path_length=_length(space, segments.states),
                simplified_length=_length(space, simplified),
                time=segments.time,
            )
        )
    first = roadmaps[0]
    return PlanResult(
        request=job.request.model_copy(update={"params": job.params}),
        solved=all(o.solved for o in outcomes),
        exact=all(o.exact for o in outcomes),
        time=spent,
        roadmap=first,
        roadmaps=roadmaps,
        paths=paths,
        queries=outcomes,
        nodes=first.node_count,
        edges=first.edge_count,
        connected_components=first.component_count,
        path_length=sum(o.path_length for o in outcomes),
        simplified_length=sum(o.simplified_length for o in outcomes),
        collision_checks=validity.checks,
        simplify_time=outcome.simplify_time,
        notes=notes,
    )


def plan(
    environment: Environment,
    queries: QuerySet,
    *,
    planner: str = "PRM",
    time_limit: float = 5.0,
    seed: int | None = None,
    resolution: float = RESOLUTION,
    query: int | None = 0,
    milestones: int = 0,
    simplify: bool = True,
    params: dict[str, ParamValue] | None = None,
) -> PlanResult:
    """:func:`plan_request` with the request's fields as arguments (checked, so a bad one is
    a :class:`PlanningError` too)."""
    if seed is not None and not 0 < seed < 2**32:
        raise PlanningError(f"seed {seed} is out of range: OMPL takes 1 to 2**32 - 1")
    try:
        request = PlanRequest(
            planner=planner,
            time_limit=time_limit,
            seed=seed,
            resolution=resolution,
            query=query,
            simplify=simplify,
            params=params or {},
        )
    except ValidationError as error:
        first = error.errors()[0]
        where = ".".join(str(part) for part in first["loc"])
        raise PlanningError(f"{where}: {first['msg']}") from None
    return plan_request(environment, queries, request, milestones=milestones)
