"""One planner run: an environment's query solved by an OMPL geometric planner, with our
collision code deciding what is valid, and the result as our roadmap and path models.

Validity is ours throughout: a state is valid when :func:`vizmo.collision.check_batch` says
so, and a motion when every point our straight-line local planner puts on it is valid (the
points :func:`vizmo.collision.check_edges` checks). The roadmap's edges and the path's frames
therefore pass our own checks. A check costs far more per call than per configuration, so a
motion's points go in one call, and the planners that ask for valid samples (PRM) get them
from a sampler that checks a batch at a time.

Every OMPL object lives in one function's scope (:func:`_run`), so none outlives the run
(nanobind reports those at exit). PRM looks for a solution in a thread of its own, where a
Python termination condition deadlocks (the thread waits for the GIL that the solving thread
holds), so every solve stops on OMPL's timed condition.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from vizmo.collision import BOUNDARY, CollisionWorld, check_batch
from vizmo.collision.boxes import BoolArray
from vizmo.collision.local_planner import RESOLUTION
from vizmo.model import Environment, Path, QuerySet, Roadmap
from vizmo.model.arrays import FloatArray, IntArray
from vizmo.planning.space import PlanningSpace, SpaceError, State


class PlanningError(ValueError):
    """The problem cannot be planned as given: an unknown planner, a robot without a query,
    a start or goal out of bounds or in collision."""


@dataclass(frozen=True)
class PlanResult:
    solved: bool
    """Every segment of the query has a solution (the last one possibly approximate)."""
    exact: bool
    """Every segment reaches its goal."""
    time: float
    """Seconds the planner ran: setting up, solving the segments, growing the roadmap."""
    roadmap: Roadmap
    """The planner's graph for the first robot: one node per vertex (ids 0..N-1), each
    undirected edge once with its OMPL distance as weight."""
    roadmaps: dict[int, Roadmap]
    """The same graph for every robot (robot index -> its configurations in the nodes)."""
    path: Path | None
    """The solution through the waypoints, split into our local planner's steps; its node
    ids name the roadmap vertices it passes through."""
    nodes: int
    edges: int
    connected_components: int
    path_length: float
    """The OMPL length (sum of distances) of the solution, 0 without one."""
    collision_checks: int
    """Configurations checked for collision: states, and the points of motions."""


def planner_names() -> dict[str, str]:
    """The geometric planners of the bindings: lower-case name -> OMPL name."""
    return {
        name.lower(): name
        for name in dir(og)
        if isinstance(getattr(og, name), type) and issubclass(getattr(og, name), ob.Planner)
    }


def _planner_factory(name: str) -> Any:
    names = planner_names()
    if name.lower() not in names:
        raise PlanningError(f"unknown planner {name!r}: expected one of {sorted(names.values())}")
    return getattr(og, names[name.lower()])


class _Validity:
    """Our collision checks of OMPL states and straight-line motions, counted."""

    def __init__(self, space: PlanningSpace, world: CollisionWorld, resolution: float) -> None:
        self.space, self.world, self.resolution = space, world, resolution
        self.checks = 0

    def valid(self, reals: FloatArray) -> BoolArray:
        """(N,) whether the rows of (N, R) reals are valid."""
        self.checks += len(reals)
        return check_batch(self.world, self.space.to_configs(reals), names=False).valid

    def state(self, state: State) -> bool:
        return bool(self.valid(self.space.read(state)[None])[0])

    def motion(self, start: State, goal: State) -> bool:
        """Whether every point after ``start`` on the motion is valid (the planners call
        this from a valid start), all checked in one call."""
        a, b = self.space.read(start)[None], self.space.read(goal)[None]
        steps = int(self.space.steps(a, b, self.resolution)[0])
        t = np.arange(1, steps + 1) / steps
        return bool(self.valid(self.space.interpolate(a, b, t)).all())

    def frames(self, states: FloatArray) -> tuple[FloatArray, IntArray]:
        """(F, R) the points of the motions between consecutive rows of (K, R) reals, both
        ends included, and for each point the row it stands on (-1 between)."""
        a, b = states[:-1], states[1:]
        steps = self.space.steps(a, b, self.resolution)
        owner = np.repeat(np.arange(len(steps)), steps)
        k = np.arange(len(owner)) - np.repeat(np.cumsum(steps) - steps, steps)
        points = self.space.interpolate(a[owner], b[owner], k / steps[owner])
        rows = np.append(np.where(k == 0, owner, -1), len(states) - 1)
        return np.concatenate([points, states[-1:]]), rows.astype(np.int64)


class _MotionValidator(ob.MotionValidator):  # type: ignore[misc]
    """OMPL's motion checks answered by :meth:`_Validity.motion`."""

    def __init__(self, si: Any, validity: _Validity) -> None:
        super().__init__(si)
        self._validity = validity

    def checkMotion(self, s1: State, s2: State) -> bool:  # noqa: N802 (OMPL's name)
        return self._validity.motion(s1, s2)


class _UniformSampler(ob.ValidStateSampler):  # type: ignore[misc]
    """Uniform valid states for the planners that ask for valid samples (PRM, PRM*,
    BKPIECE1), drawn and checked ``BATCH`` at a time: one collision call per batch instead
    of one per state."""

    BATCH = 64
    ATTEMPTS = 100
    """Batches drawn at most for one sample."""

    def __init__(self, si: Any, validity: _Validity, rng: np.random.Generator) -> None:
        super().__init__(si)
        self._validity, self._rng = validity, rng
        self._near = si.allocStateSampler()
        self._ready: list[FloatArray] = []

    def sample(self, state: State) -> bool:
        space = self._validity.space
        for _ in range(self.ATTEMPTS):
            if self._ready:
                space.write(state, self._ready.pop())
                return True
            drawn = space.sample_uniform(self._rng, self.BATCH)
            self._ready = list(drawn[self._validity.valid(drawn)][::-1])
        return False

    def sampleNear(self, state: State, near: State, distance: float) -> bool:  # noqa: N802
        for _ in range(self.ATTEMPTS):
            self._near.sampleUniformNear(state, near, distance)
            if self._validity.state(state):
                return True
        return False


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
    world: CollisionWorld, space: PlanningSpace, waypoints: dict[int, FloatArray]
) -> None:
    """Raise a :class:`PlanningError` naming the first waypoint that is not plannable."""
    for r, configs in waypoints.items():
        size = space.layouts[r].size
        if configs.shape[1] != size:
            raise PlanningError(
                f"robot {r} has {size} degrees of freedom, its waypoints {configs.shape[1]}"
            )
    for c in space.components:
        bounded = list(c.columns[: len(c.lower)])
        values = waypoints[c.robot][:, bounded]
        outside = (values < np.array(c.lower)) | (values > np.array(c.upper))
        for i, j in zip(*np.nonzero(outside), strict=True):
            dof = space.layouts[c.robot].dofs[bounded[j]]
            raise PlanningError(
                f"{_describe(int(i))} of robot {c.robot} is out of bounds: {dof.name} = "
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
            raise PlanningError(f"{_describe(i)} of robot {robot}{where} {what}")


Graph = tuple[FloatArray, IntArray, FloatArray]
"""(N, R) reals of vertices, (E, 2) undirected edges between their rows, (E,) weights."""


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


def _merge(graphs: list[Graph]) -> Graph:
    """One graph of several, a vertex that several hold (a waypoint) becoming one node, in
    order of first appearance; no edge twice, no edge from a node to itself."""
    offsets = np.cumsum([0] + [len(g[0]) for g in graphs])
    values = np.concatenate([g[0] for g in graphs])
    pairs = np.concatenate([g[1] + o for g, o in zip(graphs, offsets, strict=False)])
    weights = np.concatenate([g[2] for g in graphs])
    _, first, inverse = np.unique(values, axis=0, return_index=True, return_inverse=True)
    order = np.argsort(first)
    rank = np.empty(len(first), np.int64)
    rank[order] = np.arange(len(first))
    edges = np.sort(rank[inverse.reshape(-1)][pairs], axis=1)
    edges, keep = np.unique(edges, axis=0, return_index=True)
    loops = edges[:, 0] == edges[:, 1]
    return values[first[order]], edges[~loops], weights[keep][~loops]


@dataclass
class _Segments:
    """What solving the query's segments gave."""

    states: list[FloatArray]
    """Each solved segment's path as (K, R) reals."""
    length: float = 0.0
    solved: bool = True
    exact: bool = True


def _solve_segments(
    setup: Any, space: PlanningSpace, waypoints: list[State], deadline: float
) -> tuple[_Segments, list[Graph]]:
    """Solve each pair of consecutive waypoints in turn until one has no exact solution;
    also the graphs that a planner dropped between segments."""
    solver = setup.getPlanner()
    keeps_roadmap = isinstance(solver, og.PRM)
    status_type = ob.PlannerStatus.PlannerStatusType
    out = _Segments(states=[])
    dropped: list[Graph] = []
    for k in range(len(waypoints) - 1):
        if k:
            if keeps_roadmap:
                solver.clearQuery()
            else:
                dropped.append(_read_graph(space, solver))
                solver.clear()
            setup.getProblemDefinition().clearSolutionPaths()
        setup.setStartAndGoalStates(waypoints[k], waypoints[k + 1])
        left = max(deadline - time.perf_counter(), 0.0)
        status = setup.solve(ob.timedPlannerTerminationCondition(left)).getStatus()
        if status not in (status_type.EXACT_SOLUTION, status_type.APPROXIMATE_SOLUTION):
            out.solved = out.exact = False
            break
        solution = setup.getSolutionPath()
        out.length += solution.length()
        out.states.append(np.array([space.read(s) for s in solution.getStates()]))
        del solution  # a reference into the problem definition
        if status is not status_type.EXACT_SOLUTION:
            out.exact = False
            out.solved = k == len(waypoints) - 2
            break
    return out, dropped


def plan(
    environment: Environment,
    queries: QuerySet,
    *,
    planner: str = "PRM",
    time_limit: float = 5.0,
    seed: int | None = None,
    resolution: float = RESOLUTION,
    query: int = 0,
    milestones: int = 0,
) -> PlanResult:
    """Solve query ``query`` of ``queries`` for all robots of the environment (its meshes
    loaded) with an OMPL geometric planner, named case-insensitively (``PRM``,
    ``rrtconnect``...).

    Each pair of consecutive waypoints is one segment. PRM and PRM* keep their roadmap from
    segment to segment; the other planners start afresh for each, and the roadmap holds all
    their graphs. Planning stops after a segment without an exact solution, since the next
    would not start where it ends. ``time_limit`` bounds the whole run.

    ``milestones``: PRM and PRM* stop at their first solution; with this they go on growing
    the roadmap after the last segment until it has that many milestones (more of the free
    space to show or to reuse; the path stays the one found).

    ``resolution`` is our local planner's (a fraction of each component's extent, see
    :mod:`vizmo.collision.local_planner`). ``seed`` (1 to 2**32 - 1) seeds OMPL's random
    numbers and our samplers: runs repeat as far as the planner is deterministic (PRM looks
    for a solution in a thread of its own, so when a PRM run stops can vary).
    """
    factory = _planner_factory(planner)
    if seed is not None and not 0 < seed < 2**32:
        raise PlanningError(f"seed {seed} is out of range: OMPL takes 1 to 2**32 - 1")
    if resolution <= 0:
        raise PlanningError(f"resolution {resolution} must be positive")
    waypoints = _waypoints(environment, queries, query)
    world = CollisionWorld(environment)
    try:
        space = PlanningSpace(environment, world.scene_bounds())
    except SpaceError as error:
        raise PlanningError(str(error)) from None
    _check_waypoints(world, space, waypoints)
    validity = _Validity(space, world, resolution)
    began = time.perf_counter()
    try:
        segments, nodes, edges, weights = _run(
            factory,
            space,
            validity,
            waypoints=waypoints,
            deadline=began + time_limit,
            seed=seed,
            milestones=milestones,
        )
    except RuntimeError as error:  # OMPL's exceptions, e.g. a planner unfit for the space
        error.__traceback__ = None  # its frames hold the OMPL objects
        raise PlanningError(f"{planner}: {error}") from None
    spent = time.perf_counter() - began
    configs = space.to_configs(nodes)
    roadmaps = {
        r: Roadmap.from_arrays(np.arange(len(nodes)), q, edges, weights, robot=r)
        for r, q in configs.items()
    }
    path = _path(validity, space, nodes, segments.states) if segments.states else None
    first = roadmaps[0]
    return PlanResult(
        solved=segments.solved,
        exact=segments.exact,
        time=spent,
        roadmap=first,
        roadmaps=roadmaps,
        path=path,
        nodes=first.node_count,
        edges=first.edge_count,
        connected_components=first.component_count,
        path_length=segments.length,
        collision_checks=validity.checks,
    )


def _run(
    factory: Any,
    space: PlanningSpace,
    validity: _Validity,
    *,
    waypoints: dict[int, FloatArray],
    deadline: float,
    seed: int | None,
    milestones: int,
) -> tuple[_Segments, FloatArray, IntArray, FloatArray]:
    """The OMPL part of :func:`plan`: every OMPL object is made and dropped here."""
    ou.setLogLevel(ou.LOG_NONE)  # setSeed complains once any RNG exists, yet reseeds
    if seed is not None:
        ou.RNG.setSeed(seed)
    ou.setLogLevel(ou.LOG_WARN)
    rng = np.random.default_rng(seed)
    si = ob.SpaceInformation(space.space)
    si.setStateValidityChecker(validity.state)
    motion_validator = _MotionValidator(si, validity)
    si.setMotionValidator(motion_validator)
    samplers: list[_UniformSampler] = []

    def allocate_sampler(owner: Any) -> _UniformSampler:
        samplers.append(_UniformSampler(owner, validity, rng))
        return samplers[-1]

    si.setValidStateSamplerAllocator(allocate_sampler)
    si.setup()
    setup = og.SimpleSetup(si)
    solver = factory(si)
    setup.setPlanner(solver)
    states = space.new_states(space.to_reals(waypoints))
    setup.setStartAndGoalStates(states[0], states[1])
    setup.setup()
    segments, graphs = _solve_segments(setup, space, states, deadline)
    if isinstance(solver, og.PRM) and solver.milestoneCount() < milestones:
        # growRoadmap runs in this thread alone, so a Python condition cannot deadlock it
        # as it does PRM's solve (whose solution thread would wait for the GIL).
        def done() -> bool:
            return solver.milestoneCount() >= milestones or time.perf_counter() > deadline

        solver.growRoadmapPtc(ob.PlannerTerminationCondition(done))
    nodes, edges, weights = _merge([*graphs, _read_graph(space, solver)])
    return segments, nodes, edges, weights


def _path(
    validity: _Validity, space: PlanningSpace, nodes: FloatArray, segments: list[FloatArray]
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
