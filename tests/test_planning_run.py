"""Planner runs by request: chunked solving with progress, several queries on one roadmap,
continuing a roadmap, our Lazy PRM, every planner of the catalog, and the output files."""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np
import pytest

from tests.test_planning import ACROSS, assert_valid, gap_problem, queries
from vizmo.collision import CollisionWorld, check_batch, check_edges
from vizmo.demo.scenes import arm, maze, narrow
from vizmo.formats import path as path_format
from vizmo.formats import roadmap as roadmap_format
from vizmo.model import Environment, Query, QuerySet, Roadmap
from vizmo.planning import lazy_prm
from vizmo.planning.request import PlanRequest, Progress
from vizmo.planning.results import preamble, query_path_file, write_results
from vizmo.planning.run import (
    PlanningError,
    PlanResult,
    find_planner,
    plan_request,
    planner_names,
    planner_specs,
)
from vizmo.planning.space import PlanningSpace

TWO_QUERIES = QuerySet(
    queries=[
        Query(waypoints={0: np.array([[-3.0, 0.0, 0.0], [3.0, 0.5, math.pi / 2]])}),
        Query(waypoints={0: np.array([[-3.0, -3.0, 0.0], [3.0, 3.0, 1.0]])}),
    ]
)


def run(
    environment: Environment,
    query_set: QuerySet,
    planner: str,
    *,
    time_limit: float = 5.0,
    seed: int = 3,
    **options: object,
) -> PlanResult:
    request = PlanRequest.model_validate(
        {"planner": planner, "time_limit": time_limit, "seed": seed, **options}
    )
    return plan_request(environment, query_set, request)


def rows_of(old: Roadmap, new: Roadmap) -> np.ndarray:
    """For each node of ``old`` the row of ``new`` holding the same configuration."""
    gap = np.abs(old.configs[:, None, :] - new.configs[None, :, :]).max(axis=2)
    assert np.all(gap.min(axis=1) < 1e-9), "a node of the old roadmap is missing"
    return np.asarray(gap.argmin(axis=1))


def assert_valid_path(environment: Environment, result: PlanResult) -> None:
    world = CollisionWorld(environment)
    assert result.path is not None
    frames = result.path.configs[0]
    assert check_batch(world, {0: frames}, names=False).valid.all()
    assert check_edges(world, {0: frames[:-1]}, {0: frames[1:]}).valid.all()


def edge_set(graph: Roadmap) -> set[tuple[int, int]]:
    return {(a, b) for a, b in graph.undirected_edges().tolist()}


# --- chunks and progress ---------------------------------------------------------------------


def test_progress_arrives_every_half_second_with_a_growing_roadmap() -> None:
    demo = maze()
    seen: list[tuple[float, Progress]] = []
    began = time.perf_counter()
    result = plan_request(
        demo.environment,
        demo.queries,
        PlanRequest(planner="PRMstar", time_limit=2.0, seed=3),
        progress=lambda p: seen.append((time.perf_counter() - began, p)),
        progress_every=0.5,
    )
    assert result.exact and 1.9 < result.time < 2.6
    times = [0.0] + [t for t, _ in seen]
    assert len(seen) >= 4 and max(np.diff(times)) < 0.6
    nodes = [p.nodes for _, p in seen]
    assert nodes == sorted(nodes) and nodes[-1] > nodes[0] > 0
    assert [p.collision_checks for _, p in seen] == sorted(p.collision_checks for _, p in seen)
    for _, p in seen:
        assert p.snapshot is not None and p.snapshot.node_count == p.nodes
        assert p.snapshot.edge_count == p.edges and p.snapshot.component_count == p.components
    assert seen[-1][1].elapsed <= result.time + 0.1


@pytest.mark.parametrize("planner", ["RRT", "RRTConnect", "KPIECE1"])
def test_chunked_solves_repeat_one_long_solve(planner: str) -> None:
    """OMPL keeps the planner's data between solve() calls: many short chunks (with a progress
    report between each) find the very tree and path one long solve does."""
    environment = gap_problem()
    request = PlanRequest(planner=planner, time_limit=5.0, seed=8, simplify=False)
    reports: list[Progress] = []
    chunked = plan_request(
        environment, ACROSS, request, progress=reports.append, progress_every=0.0005
    )
    whole = plan_request(environment, ACROSS, request)
    assert chunked.exact and whole.exact and len(reports) >= 2
    assert chunked.roadmap == whole.roadmap and chunked.path == whole.path


def test_chunked_prm_solves_as_one_long_solve_does() -> None:
    environment = gap_problem()
    for seed in (1, 2):
        request = PlanRequest(planner="PRM", time_limit=5.0, seed=seed)
        chunked = plan_request(
            environment, ACROSS, request, progress=lambda p: None, progress_every=0.02
        )
        whole = plan_request(environment, ACROSS, request)
        assert chunked.exact and whole.exact
        assert_valid(environment, chunked, ACROSS)


def test_one_shot_planners_report_counts_while_they_solve() -> None:
    reports: list[Progress] = []
    result = plan_request(
        gap_problem(),
        ACROSS,
        # 2,000 samples take FMT ~0.1 s here, so reports every 0.01 s come several times
        # while it solves (with 200 an idle machine solved before the first report).
        PlanRequest(planner="FMT", time_limit=3.0, seed=2, params={"num_samples": 2000}),
        progress=reports.append,
        progress_every=0.01,
    )
    assert result.exact and len(reports) >= 2
    assert reports[-1].snapshot is not None and reports[-1].nodes == result.nodes
    assert all(p.snapshot is None for p in reports[:-1])
    assert reports[-2].collision_checks > 0


# --- queries ---------------------------------------------------------------------------------


@pytest.mark.parametrize("planner", ["PRM", "LazyPRM"])
def test_every_query_on_one_roadmap(planner: str) -> None:
    environment = gap_problem()
    result = run(environment, TWO_QUERIES, planner, query=None, simplify=False)
    assert result.request.query is None and result.solved and result.exact
    assert [q.index for q in result.queries] == [0, 1]
    assert all(q.solved and q.exact and q.path_length > 0 and q.time > 0 for q in result.queries)
    assert result.path_length == pytest.approx(sum(q.path_length for q in result.queries))
    labels = result.roadmap.connected_components()
    ends = []
    for outcome, path in zip(result.queries, result.paths, strict=True):
        assert path is not None and path.node_ids is not None
        ids = path.node_ids[0]
        on_nodes = ids[ids >= 0]
        assert len(on_nodes) >= 2  # the path's states are vertices of the one roadmap
        ends += [ids[0], ids[-1]]
        waypoints = TWO_QUERIES.queries[outcome.index].waypoints[0]
        assert np.allclose(path.configs[0][[0, -1]], waypoints[[0, -1]])
    assert len({labels[i] for i in ends}) == 1  # both queries' ends in one component
    assert result.path is result.paths[0]


def test_the_second_query_keeps_the_first_querys_roadmap() -> None:
    """Lazy PRM repeats with its seed: the roadmap of the first query alone is part of the
    roadmap of both."""
    environment = gap_problem()
    first = run(environment, TWO_QUERIES, "LazyPRM", query=0)
    both = run(environment, TWO_QUERIES, "LazyPRM", query=None)
    assert both.nodes > first.nodes
    rows = rows_of(first.roadmap, both.roadmap)
    assert np.array_equal(rows, np.arange(first.nodes))


def test_a_waypoint_query_passes_every_waypoint() -> None:
    environment = gap_problem()
    tour = queries([-3.0, 0.0, 0.0], [3.0, 3.0, 1.0], [-3.0, -3.0, 0.0])
    for planner in ("LazyPRM", "PRMstar"):
        result = run(environment, tour, planner, time_limit=0.5)
        assert result.exact and len(result.queries) == 1
        if planner == "LazyPRM":  # its roadmap keeps unchecked edges: check the path only
            assert_valid_path(environment, result)
        else:
            assert_valid(environment, result, tour)
        assert result.path is not None
        frames = result.path.configs[0]
        assert np.isclose(np.abs(frames - [3.0, 3.0, 1.0]).max(axis=1), 0).any()


def test_an_unsolved_segment_ends_its_query() -> None:
    environment = gap_problem()
    blocked = QuerySet(
        queries=[
            Query(waypoints={0: np.array([[-3.0, 0.0, 0.0], [3.0, 0.0, 0.0], [-3.0, 3.0, 0]])}),
        ]
    )
    result = run(environment, blocked, "LazyPRM", time_limit=0.001)
    (outcome,) = result.queries
    assert not outcome.solved and not outcome.exact and result.path is None


# --- continuing a roadmap --------------------------------------------------------------------


@pytest.mark.parametrize("planner", ["PRM", "LazyPRM"])
def test_continue_from_a_map_file(planner: str, tmp_path: Path) -> None:
    environment = gap_problem()
    first = plan_request(
        environment, ACROSS, PlanRequest(planner=planner, time_limit=2.0, seed=5), milestones=40
    )
    map_file = tmp_path / "first.map"
    write_results(
        first, environment, first.request, map_file=map_file, path_file=None, env_name="g"
    )
    old = roadmap_format.read(map_file, environment)
    other = queries([-3.0, -3.0, 0.0], [3.0, 3.0, 1.0])
    second = plan_request(
        environment, other, PlanRequest(planner=planner, time_limit=2.0, seed=6), roadmap=old
    )
    assert second.exact and second.nodes >= old.node_count
    rows = rows_of(old, second.roadmap)
    kept = edge_set(second.roadmap)
    world = CollisionWorld(environment)
    for a, b in old.undirected_edges():
        pair = (min(rows[a], rows[b]), max(rows[a], rows[b]))
        if pair not in kept:  # Lazy PRM drops an old edge it found invalid, nothing else
            assert planner == "LazyPRM"
            assert not check_edges(world, {0: old.configs[[a]]}, {0: old.configs[[b]]}).valid[0]
    if planner == "PRM":  # every edge checked
        assert_valid(environment, second, other)


def test_only_the_roadmap_planners_continue_a_roadmap() -> None:
    environment = gap_problem()
    old = run(environment, ACROSS, "LazyPRM").roadmap
    with pytest.raises(PlanningError, match="RRTConnect cannot continue a roadmap"):
        plan_request(environment, ACROSS, PlanRequest(planner="RRTConnect"), roadmap=old)


# --- Lazy PRM --------------------------------------------------------------------------------


def test_lazy_prm_solves_the_maze_with_a_valid_path() -> None:
    demo = maze()
    result = run(demo.environment, demo.queries, "lazyprm", seed=2)
    assert result.exact and result.request.planner == "lazyprm"
    assert find_planner("lazyprm") is lazy_prm.LAZY_PRM_SPEC and "lazyprm" in planner_names()
    assert_valid_path(demo.environment, result)
    world = CollisionWorld(demo.environment)
    graph = result.roadmap
    assert check_batch(world, {0: graph.configs}, names=False).valid.all()
    checked = graph.planner_ids == lazy_prm.CHECKED
    assert set(np.unique(graph.planner_ids)) <= {lazy_prm.CHECKED, lazy_prm.UNCHECKED}
    assert 0 < checked.sum() < len(checked)  # lazy: only some edges were checked
    a, b = graph.configs[graph.edges[checked, 0]], graph.configs[graph.edges[checked, 1]]
    assert check_edges(world, {0: a}, {0: b}).valid.all()
    assert result.simplified_length <= result.path_length


def test_lazy_prm_parameters_and_the_sampler() -> None:
    environment = gap_problem()
    result = run(
        environment,
        ACROSS,
        "LazyPRM",
        params={"max_nearest_neighbors": 4, "samples_per_batch": 30},
        sampler="gaussian",
        sampler_params={"stddev": 0.05},
    )
    assert result.exact and not result.notes
    degrees = np.bincount(result.roadmap.undirected_edges().ravel(), minlength=result.nodes)
    assert degrees.mean() <= 2 * 4
    with pytest.raises(PlanningError, match="samples_per_batch must be >= 1"):
        run(environment, ACROSS, "LazyPRM", params={"samples_per_batch": 0})


@pytest.mark.parametrize(
    "environment",
    [gap_problem(robots=2), arm().environment, narrow().environment],
    ids=["two-se2", "se3-joints", "se3"],
)
def test_ompl_distance_is_the_spaces(environment: Environment) -> None:
    space = PlanningSpace(environment, CollisionWorld(environment).scene_bounds())
    rng = np.random.default_rng(4)
    a, b = space.sample_uniform(rng, 20), space.sample_uniform(rng, 20)
    states_a, states_b = space.new_states(a), space.new_states(b)
    theirs = [space.space.distance(x, y) for x, y in zip(states_a, states_b, strict=True)]
    assert np.allclose(lazy_prm.ompl_distance(space, a, b), theirs)
    assert lazy_prm.maximum_extent(space) == pytest.approx(space.space.getMaximumExtent())


# --- every planner ---------------------------------------------------------------------------


@pytest.mark.parametrize("name", [spec.name for spec in planner_specs()])
def test_every_planner_runs_on_a_small_se2_problem(name: str) -> None:
    environment = gap_problem()
    reports: list[Progress] = []
    request = PlanRequest(planner=name, time_limit=0.5, seed=3)
    result = plan_request(environment, ACROSS, request, progress=reports.append)
    assert result.time < 1.5 and reports
    assert result.nodes == result.roadmap.node_count
    if result.exact:
        assert result.path_length > 0 and result.simplified_length > 0
        assert_valid_path(environment, result)


@pytest.mark.parametrize(
    "name", [spec.name for spec in planner_specs() if not spec.compound_spaces]
)
def test_planners_that_refuse_compound_spaces_say_so(name: str) -> None:
    demo = arm()
    with pytest.raises(PlanningError, match=f"{name} does not plan on compound state spaces"):
        run(demo.environment, demo.queries, name, time_limit=0.5)


def test_a_sampler_without_effect_is_noted() -> None:
    environment = gap_problem()
    rrt = run(environment, ACROSS, "RRTConnect", sampler="gaussian")
    assert rrt.exact and "has no effect" in rrt.notes[0]
    prm = run(environment, ACROSS, "PRM", sampler="obstacle_based")
    assert prm.exact and not prm.notes


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"planner": "SBL"}, "unknown planner 'SBL'"),
        ({"planner": "PRM", "params": {"range": 1}}, "PRM has no parameter 'range'"),
        ({"planner": "RRT", "params": {"goal_bias": 2}}, "goal_bias must be <= 1"),
        ({"sampler": "nope"}, "unknown sampler 'nope'"),
        ({"sampler": "gaussian", "sampler_params": {"stddev": 0}}, "stddev must be > 0"),
        ({"query": 3}, "no query 3"),
    ],
)
def test_bad_requests(options: dict[str, object], message: str) -> None:
    with pytest.raises(PlanningError, match=message):
        plan_request(
            gap_problem(), ACROSS, PlanRequest.model_validate({"time_limit": 0.1, **options})
        )


# --- output files ----------------------------------------------------------------------------


def test_results_files_carry_the_preamble_and_read_back(tmp_path: Path) -> None:
    environment = gap_problem()
    request = PlanRequest(planner="LazyPRM", time_limit=2.0, seed=4, query=None)
    result = plan_request(environment, TWO_QUERIES, request)
    map_file, path_file = tmp_path / "run.map", tmp_path / "out" / "run.path"
    path_file.parent.mkdir()
    written = write_results(
        result, environment, request, map_file=map_file, path_file=path_file, env_name="gap.env"
    )
    assert written == [map_file, path_file, tmp_path / "out" / "run.1.path"]
    assert query_path_file(path_file, 1) == written[2]
    notes = preamble(result, request)
    assert "planner: LazyPRM" in notes and "seed: 4" in notes and "query: all" in notes
    text = map_file.read_text()
    assert text.startswith("# Planned by vizmo plan\n# planner: LazyPRM\n")
    graph = roadmap_format.read(map_file, environment)
    assert graph.env_file == "gap.env"
    expected = result.roadmap
    for name in ("ids", "edges", "weights", "intermediate_offsets"):
        assert np.array_equal(getattr(graph, name), getattr(expected, name)), name
    # angles go through the file's units: equal to the last bit or two
    assert np.allclose(graph.configs, expected.configs, rtol=0, atol=1e-12)
    # without the comments, the same file: the reader skipped exactly them
    assert roadmap_format.dumps(graph, environment) == "".join(
        line + "\n" for line in text.splitlines() if not line.startswith("# ")
    )
    for target, path in zip(written[1:], result.paths, strict=True):
        assert path is not None
        path_text = target.read_text()
        assert path_text.rstrip().endswith(notes[-1])
        back = path_format.read(target, environment)
        assert np.allclose(back.configs[0], path.configs[0], rtol=0, atol=1e-12)
        assert path_format.dumps(back, environment, comments=notes) == path_text


def test_comments_in_legacy_maps_and_bad_comments() -> None:
    graph = run(gap_problem(), ACROSS, "LazyPRM").roadmap
    text = roadmap_format.dumps(graph, variant="legacy", comments=["planner: LazyPRM"])
    assert text.splitlines()[1] == "# planner: LazyPRM"
    back = roadmap_format.loads(text)
    assert np.array_equal(back.edges, graph.edges) and np.allclose(back.configs, graph.configs)
    with pytest.raises(ValueError, match="one line"):
        roadmap_format.dumps(graph, comments=["two\nlines"])
