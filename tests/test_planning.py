"""Planning with OMPL: state-space conversions, planner runs on small problems, errors."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest
import trimesh

from vizmo.collision import CollisionWorld, check_batch, check_edges, interpolate, segment_counts
from vizmo.demo.scenes import Demo, arm, narrow
from vizmo.model import (
    Body,
    Boundary,
    Environment,
    Mesh,
    MultiBody,
    Query,
    QuerySet,
    Transform,
)
from vizmo.planning.run import PlanningError, PlanResult, plan, planner_names
from vizmo.planning.space import ComponentKind, PlanningSpace


def box(*extents: float) -> Mesh:
    mesh = trimesh.creation.box(extents=extents)
    return Mesh(vertices=mesh.vertices, faces=mesh.faces)


def robot(base: str = "planar", motion: str = "rotational") -> MultiBody:
    return MultiBody(kind="active", bodies=[Body(mesh="cube", base_type=base, base_motion=motion)])


def wall(y: float) -> MultiBody:
    place = Transform(position=(0.0, y, 0.0))
    return MultiBody(kind="passive", bodies=[Body(mesh="wall", transform=place)])


def gap_problem(robots: int = 1) -> Environment:
    """Planar cubes (0.5) and a wall across x = 0 with a gap from y = 2 to 3.5."""
    return Environment(
        boundary=Boundary(shape="box", ranges=[(-5, 5), (-5, 5)]),
        multibodies=[*(robot() for _ in range(robots)), wall(0.0), wall(-4.0), wall(5.5)],
        meshes={"cube": box(0.5, 0.5, 0.5), "wall": box(1.0, 4.0, 1.0)},
    )


def queries(*waypoints: list[float], robot_index: int = 0) -> QuerySet:
    return QuerySet(queries=[Query(waypoints={robot_index: np.array(waypoints)})])


ACROSS = queries([-3.0, 0.0, 0.0], [3.0, 0.5, math.pi / 2])


def assert_valid(environment: Environment, result: PlanResult, query: QuerySet) -> None:
    """The roadmap's nodes and edges and the path's frames and steps pass our checks, and
    the path runs from the query's start to its last goal."""
    world = CollisionWorld(environment)
    for r, graph in result.roadmaps.items():
        assert check_batch(world, {r: graph.configs}, names=False).valid.all()
        pairs = graph.undirected_edges()
        edges = check_edges(world, {r: graph.configs[pairs[:, 0]]}, {r: graph.configs[pairs[:, 1]]})
        assert edges.valid.all()
    assert result.path is not None
    frames = result.path.configs
    assert check_batch(world, frames, names=False).valid.all()
    steps = check_edges(
        world, {r: q[:-1] for r, q in frames.items()}, {r: q[1:] for r, q in frames.items()}
    )
    assert steps.valid.all()
    for r, waypoints in query.queries[0].waypoints.items():
        assert np.allclose(frames[r][0], waypoints[0])
        assert np.allclose(frames[r][-1], waypoints[-1])


@pytest.mark.parametrize("planner", ["PRM", "rrtconnect"])
def test_planners_solve_the_gap(planner: str) -> None:
    environment = gap_problem()
    result = plan(environment, ACROSS, planner=planner, time_limit=5.0, seed=3)
    assert result.solved and result.exact
    assert result.nodes == result.roadmap.node_count >= 2
    assert result.edges == result.roadmap.edge_count >= 1
    assert result.connected_components >= 1
    assert result.roadmap.robot == 0 and np.array_equal(result.roadmap.ids, np.arange(result.nodes))
    assert result.path_length > 6.0 and result.collision_checks > 0 and result.time > 0
    assert_valid(environment, result, ACROSS)
    assert result.path is not None and result.path.node_ids is not None
    ids = result.path.node_ids[0]
    assert ids[0] >= 0 and ids[-1] >= 0  # start and goal are roadmap vertices
    on_nodes = ids >= 0
    assert np.allclose(result.path.configs[0][on_nodes], result.roadmap.configs[ids[on_nodes]])


def test_roadmap_weights_are_distances() -> None:
    result = plan(gap_problem(), ACROSS, planner="PRM", time_limit=5.0, seed=4)
    graph = result.roadmap
    a, b = graph.configs[graph.edges[:, 0]], graph.configs[graph.edges[:, 1]]
    # OMPL's SE(2) distance: the Euclidean one plus half the absolute yaw difference.
    turn = np.abs((b[:, 2] - a[:, 2] + math.pi) % (2 * math.pi) - math.pi)
    assert np.allclose(graph.weights, np.linalg.norm(b[:, :2] - a[:, :2], axis=1) + turn / 2)
    assert len(np.unique(np.sort(graph.edges, axis=1), axis=0)) == len(graph.edges)


def test_same_seed_repeats() -> None:
    environment = gap_problem()
    first, second = (
        plan(environment, ACROSS, planner="RRTConnect", time_limit=5.0, seed=11) for _ in range(2)
    )
    assert first.roadmap == second.roadmap
    assert first.path == second.path
    assert first.collision_checks == second.collision_checks


def test_waypoints_reuse_the_prm_roadmap() -> None:
    environment = gap_problem()
    tour = queries([-3.0, 0.0, 0.0], [3.0, 3.0, 1.0], [-3.0, -3.0, 0.0])
    result = plan(environment, tour, planner="PRM", time_limit=5.0, seed=5)
    assert result.exact
    assert_valid(environment, result, tour)
    assert result.path is not None
    frames = result.path.configs[0]
    assert np.isclose(np.linalg.norm(frames - [3.0, 3.0, 1.0], axis=1), 0).any()
    assert result.connected_components == result.roadmap.component_count


def test_waypoints_keep_every_tree_of_rrt_connect() -> None:
    environment = gap_problem()
    tour = queries([-3.0, 0.0, 0.0], [3.0, 3.0, 1.0], [-3.0, -3.0, 0.0])
    result = plan(environment, tour, planner="RRTConnect", time_limit=5.0, seed=5)
    assert result.exact
    assert_valid(environment, result, tour)
    assert result.connected_components == 1  # the two trees share the middle waypoint


def test_milestones_grow_the_roadmap_after_solving() -> None:
    result = plan(gap_problem(), ACROSS, planner="PRM", time_limit=5.0, seed=6, milestones=40)
    assert result.exact and result.nodes >= 40


def test_several_robots_plan_together() -> None:
    environment = gap_problem(robots=2)
    both = QuerySet(
        queries=[
            Query(
                waypoints={
                    0: np.array([[-3.0, 2.0, 0.0], [-3.0, -2.0, 0.0]]),
                    1: np.array([[3.0, -2.0, 0.0], [3.0, 2.0, 1.0]]),
                }
            )
        ]
    )
    result = plan(environment, both, planner="RRTConnect", time_limit=5.0, seed=2)
    assert result.exact and set(result.roadmaps) == {0, 1}
    assert result.roadmaps[1].robot == 1 and result.roadmaps[1].node_count == result.nodes
    assert_valid(environment, result, both)


def test_kpiece_plans_on_a_compound_space() -> None:
    demo = arm()
    result = plan(demo.environment, demo.queries, planner="KPIECE1", time_limit=5.0, seed=1)
    assert result.exact
    assert_valid(demo.environment, result, demo.queries)


def test_planner_names_are_the_bound_planners() -> None:
    names = planner_names()
    assert names["prm"] == "PRM" and names["rrtconnect"] == "RRTConnect"
    assert "simplesetup" not in names and "pathgeometric" not in names


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"planner": "NoSuchPlanner"}, "unknown planner 'NoSuchPlanner'"),
        ({"seed": 0}, "seed 0 is out of range"),
        ({"query": 1}, "no query 1"),
    ],
)
def test_bad_arguments(change: dict[str, object], message: str) -> None:
    with pytest.raises(PlanningError, match=message):
        plan(gap_problem(), ACROSS, time_limit=0.1, **change)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("query", "message"),
    [
        (
            queries([0.0, 1.0, 0.0], [3.0, 0.0, 0.0]),
            "start configuration 0 of robot 0 collides with obstacle/0",
        ),
        (
            queries([-3.0, 0.0, 0.0], [0.0, -3.0, 0.0]),
            "goal configuration 1 of robot 0 collides with obstacle/1",
        ),
        (
            queries([-3.0, 0.0, 0.0], [4.9, 0.0, 0.0]),
            "goal configuration 1 of robot 0 leaves the boundary",
        ),
        (
            queries([-3.0, 0.0, 0.0], [7.0, 0.0, 0.0]),
            r"goal configuration 1 of robot 0 is out of bounds: x = 7 is not in \[-5, 5\]",
        ),
        (queries([-3.0, 0.0, 0.0]), "query 0 has no goal"),
        (queries([-3.0, 0.0], [3.0, 0.0]), "robot 0 has 3 degrees of freedom, its waypoints 2"),
        (queries([-3.0, 0.0, 0.0], [3.0, 0.0, 0.0], robot_index=1), "robot 0 has no config"),
    ],
)
def test_bad_queries(query: QuerySet, message: str) -> None:
    with pytest.raises(PlanningError, match=message):
        plan(gap_problem(), query, time_limit=0.1)


def random_configs(
    space: PlanningSpace, rng: np.random.Generator, count: int
) -> dict[int, np.ndarray]:
    """Configurations with angles inside their canonical ranges (ry within +-pi/2)."""
    out = {}
    for r, layout in enumerate(space.layouts):
        lower = np.maximum(layout.lower, -4.0)
        upper = np.minimum(layout.upper, 4.0)
        q = lower + rng.random((count, layout.size)) * (upper - lower)
        for c in space.components:
            if c.robot == r and c.kind is ComponentKind.SE3:
                q[:, c.columns[4]] *= 0.49  # ry away from the gimbal lock
        out[r] = q
    return out


@pytest.mark.parametrize("build", [narrow, arm])
def test_volumetric_conversions_round_trip(build: Callable[[], Demo]) -> None:
    environment = build().environment
    space = PlanningSpace(environment)
    rng = np.random.default_rng(0)
    configs = random_configs(space, rng, 50)
    reals = space.to_reals(configs)
    assert reals.shape == (50, space.real_count)
    back = space.to_configs(reals)
    assert np.allclose(back[0], configs[0], atol=1e-9)
    states = space.new_states(reals[:3])
    assert np.allclose([space.read(s) for s in states], reals[:3])
    assert np.allclose(space.state_configs(states[1])[0], configs[0][1], atol=1e-9)


def test_se3_reals_are_xyz_then_quaternion_xyzw() -> None:
    space = PlanningSpace(narrow().environment)
    (component,) = space.components
    assert component.kind is ComponentKind.SE3 and space.space.getName().startswith("SE3")
    reals = space.to_reals({0: [1.0, 2.0, 3.0, 0.0, 0.0, math.pi / 2]})[0]
    half = math.sqrt(0.5)
    assert np.allclose(reals, [1.0, 2.0, 3.0, 0.0, 0.0, half, half])


def test_planar_and_joint_components() -> None:
    environment = gap_problem(robots=2)
    space = PlanningSpace(environment)
    assert [c.kind for c in space.components] == [ComponentKind.SE2, ComponentKind.SE2]
    assert space.space.isCompound() and space.real_count == 6
    reals = space.to_reals({0: [1.0, 2.0, 3.5], 1: [-1.0, -2.0, -0.5]})
    assert np.allclose(reals, [[1.0, 2.0, 3.5 - 2 * math.pi, -1.0, -2.0, -0.5]])
    back = space.to_configs(reals)
    assert np.allclose(back[0], [[1.0, 2.0, 3.5 - 2 * math.pi]]) and np.allclose(
        back[1], [[-1, -2, -0.5]]
    )
    (base, joints) = PlanningSpace(arm().environment).components
    assert base.kind is ComponentKind.SE3 and joints.kind is ComponentKind.REAL_VECTOR
    assert joints.columns == (6, 7, 8) and joints.lower == (-math.pi * 0.75,) * 3


def test_translational_base_takes_the_scene_box_without_a_boundary() -> None:
    environment = Environment(
        multibodies=[robot("volumetric", "translational"), wall(0.0)],
        meshes={"cube": box(0.5, 0.5, 0.5), "wall": box(1.0, 4.0, 1.0)},
    )
    world = CollisionWorld(environment)
    (component,) = PlanningSpace(environment, world.scene_bounds()).components
    assert component.kind is ComponentKind.REAL_VECTOR
    assert np.allclose(component.lower, [-0.5, -2.0, -0.5], atol=1e-6)


@pytest.mark.parametrize("build", [narrow, arm])
def test_steps_and_interpolation_are_the_local_planners(build: Callable[[], Demo]) -> None:
    environment = build().environment
    world = CollisionWorld(environment)
    space = PlanningSpace(environment, world.scene_bounds())
    rng = np.random.default_rng(1)
    a, b = random_configs(space, rng, 40), random_configs(space, rng, 40)
    ra, rb = space.to_reals(a), space.to_reals(b)
    assert np.array_equal(space.steps(ra, rb, 0.01), segment_counts(world, a, b, 0.01))
    t = rng.random(40)
    ours = space.to_configs(space.interpolate(ra, rb, t))[0]
    theirs = interpolate(space.layouts[0], a[0], b[0], t)
    assert np.allclose(space.to_reals({0: ours}), space.to_reals({0: theirs}), atol=1e-9)


def test_uniform_samples_stay_in_bounds() -> None:
    space = PlanningSpace(arm().environment)
    reals = space.sample_uniform(np.random.default_rng(2), 500)
    base, joints = space.components
    assert np.all((reals[:, base.vector] >= base.lower) & (reals[:, base.vector] <= base.upper))
    assert np.allclose(np.linalg.norm(reals[:, base.offset + 3 : base.offset + 7], axis=1), 1.0)
    assert np.all(np.abs(reals[:, joints.reals]) <= 0.75 * math.pi)
