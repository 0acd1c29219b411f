"""Valid-state samplers on a small planar problem: every sample is valid, each strategy puts
its samples where it should (near obstacles, in passages, away from obstacles), a seed
repeats them, and OMPL can use them. Also the sampler catalog and the batched draws."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

import jsonschema
import numpy as np
import pytest
import trimesh
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from vizmo.collision import CollisionWorld, check_batch
from vizmo.collision.boxes import BoolArray
from vizmo.demo.scenes import arm, narrow
from vizmo.kinematics.rotations import quaternion_angle
from vizmo.model import Body, Boundary, Environment, Mesh, MultiBody, Transform
from vizmo.model.arrays import FloatArray
from vizmo.planning.catalog import CatalogError
from vizmo.planning.samplers import (
    SAMPLERS,
    BatchSampler,
    Checker,
    ClearanceChecker,
    gaussian_near,
    sampler_allocator,
    sampler_schema,
    sampler_spec,
    uniform_near,
    validate_sampler_params,
    world_clearance,
)
from vizmo.planning.space import ComponentKind, PlanningSpace

COUNT = 200
PARAMS: dict[str, dict[str, Any]] = {"bridge_test": {"stddev": 0.08}}
"""A wider bridge than the default: far fewer checks per sample in this scene."""


def box(*extents: float) -> Mesh:
    mesh = trimesh.creation.box(extents=extents)
    return Mesh(vertices=mesh.vertices, faces=mesh.faces)


def obstacle(mesh: str, x: float, y: float) -> MultiBody:
    place = Transform(position=(x, y, 0.0))
    return MultiBody(kind="passive", bodies=[Body(mesh=mesh, transform=place)])


def rooms() -> Environment:
    """A walled 10 x 10 room split in three by walls at x = -2 and x = 2, each with two slits
    0.6 wide (at y = -2 and y = 2); a planar 0.4 x 0.2 robot that turns."""
    robot = MultiBody(
        kind="active", bodies=[Body(mesh="robot", base_type="planar", base_motion="rotational")]
    )
    border = [
        obstacle("wall_x", 0.0, 5.25),
        obstacle("wall_x", 0.0, -5.25),
        obstacle("wall_y", 5.25, 0.0),
        obstacle("wall_y", -5.25, 0.0),
    ]
    pieces = [("end", -3.65), ("middle", 0.0), ("end", 3.65)]
    walls = [obstacle(mesh, x, y) for x in (-2.0, 2.0) for mesh, y in pieces]
    return Environment(
        boundary=Boundary(shape="box", ranges=[(-5.5, 5.5), (-5.5, 5.5)]),
        multibodies=[robot, *border, *walls],
        meshes={
            "robot": box(0.4, 0.2, 0.2),
            "wall_x": box(11.5, 0.5, 1.0),
            "wall_y": box(0.5, 11.5, 1.0),
            "end": box(0.5, 2.7, 1.0),
            "middle": box(0.5, 3.4, 1.0),
        },
    )


class Counted:
    """The run's checker: our collision checks of states, counted, and their clearance."""

    def __init__(self, world: CollisionWorld, space: PlanningSpace) -> None:
        self.world, self.space = world, space
        self.checks = self.calls = 0
        self.measure = world_clearance(world, space)

    def valid(self, reals: FloatArray) -> BoolArray:
        self.checks += len(reals)
        self.calls += 1
        return check_batch(self.world, self.space.to_configs(reals), names=False).valid

    def clearance(self, reals: FloatArray) -> FloatArray:
        return self.measure(reals)


@dataclass
class Problem:
    world: CollisionWorld
    space: PlanningSpace
    si: Any

    def checker(self) -> Counted:
        return Counted(self.world, self.space)

    def draw(self, name: str, seed: int = 1, count: int = COUNT) -> FloatArray:
        """``count`` samples of sampler ``name`` as (count, R) reals."""
        allocate = sampler_allocator(
            name, PARAMS.get(name), self.space, self.checker(), np.random.default_rng(seed)
        )
        sampler = allocate(self.si)
        state = self.space.space.allocState()
        rows = []
        for _ in range(count):
            assert sampler.sample(state)
            rows.append(self.space.read(state))
        return np.array(rows)

    def valid(self, reals: FloatArray) -> BoolArray:
        configs = self.space.to_configs(reals)
        return check_batch(self.world, configs, names=False).valid

    def clearance(self, reals: FloatArray) -> FloatArray:
        return world_clearance(self.world, self.space)(reals)


@pytest.fixture(scope="module")
def problem() -> Iterator[Problem]:
    environment = rooms()
    world = CollisionWorld(environment)
    space = PlanningSpace(environment, world.scene_bounds())
    si = ob.SpaceInformation(space.space)
    yield Problem(world, space, si)


@pytest.fixture(scope="module")
def uniform_clearance(problem: Problem) -> float:
    return float(np.median(problem.clearance(problem.draw("uniform"))))


@pytest.mark.parametrize("name", sorted(SAMPLERS))
def test_samples_are_valid_and_where_the_strategy_puts_them(
    name: str, problem: Problem, uniform_clearance: float
) -> None:
    samples = problem.draw(name)
    assert samples.shape == (COUNT, problem.space.real_count)
    assert problem.valid(samples).all()
    assert len(np.unique(samples, axis=0)) == COUNT
    median = float(np.median(problem.clearance(samples)))
    if name in ("obstacle_based", "gaussian", "bridge_test"):
        assert median < 0.4 * uniform_clearance
    elif name == "max_clearance":
        assert median > 1.4 * uniform_clearance
    else:
        assert 0.3 < median < 0.8  # the open rooms' typical clearance


def test_obstacle_based_samples_touch_the_obstacles(problem: Problem) -> None:
    distance = problem.clearance(problem.draw("obstacle_based", count=50))
    assert np.quantile(distance, 0.9) < 0.05


@pytest.mark.parametrize("name", sorted(SAMPLERS))
def test_a_seed_repeats_the_samples(name: str, problem: Problem) -> None:
    first = problem.draw(name, seed=5, count=20)
    assert np.array_equal(first, problem.draw(name, seed=5, count=20))
    assert not np.array_equal(first, problem.draw(name, seed=6, count=20))


def test_draws_are_checked_in_batches_and_counted(problem: Problem) -> None:
    checker = problem.checker()
    sampler = sampler_allocator(None, {}, problem.space, checker, np.random.default_rng(2))(
        problem.si
    )
    state = problem.space.space.allocState()
    for _ in range(COUNT):
        assert sampler.sample(state)
    # about half the room is free for the robot: ~2 candidates per sample, 64 per call
    assert COUNT < checker.checks < 3 * COUNT
    assert checker.calls <= checker.checks / BatchSampler.BATCH + 1


def test_ompl_allocates_our_samplers(problem: Problem) -> None:
    checker = problem.checker()
    si = ob.SpaceInformation(problem.space.space)
    si.setStateValidityChecker(lambda s: bool(checker.valid(problem.space.read(s)[None])[0]))
    allocate = sampler_allocator(
        "gaussian", {"stddev": "0.03"}, problem.space, checker, np.random.default_rng(3)
    )
    si.setValidStateSamplerAllocator(allocate)
    si.setup()
    sampler = si.allocValidStateSampler()
    state = problem.space.space.allocState()
    assert sampler.sample(state)
    assert problem.valid(problem.space.read(state)[None]).all()
    assert len(allocate.samplers) == 1 and checker.checks > 0


@pytest.mark.parametrize("name", sorted(SAMPLERS))
def test_samples_near_a_state(name: str, problem: Problem) -> None:
    space = problem.space
    sampler = sampler_allocator(
        name, PARAMS.get(name), space, problem.checker(), np.random.default_rng(4)
    )(problem.si)
    near = space.new_states(np.array([[1.5, 1.0, 0.3]]))[0]
    state = space.space.allocState()
    rows = []
    for _ in range(10):
        assert sampler.sampleNear(state, near, 0.6)
        rows.append(space.read(state))
    samples = np.array(rows)
    assert problem.valid(samples).all()
    if name in ("uniform", "obstacle_based", "max_clearance"):  # candidates within the box
        assert np.all(np.abs(samples[:, :2] - [1.5, 1.0]) <= 0.6 + 1e-9)


class Nothing:
    """A checker for which nothing is valid."""

    def __init__(self) -> None:
        self.checks = 0

    def valid(self, reals: FloatArray) -> BoolArray:
        self.checks += len(reals)
        return np.zeros(len(reals), bool)


def test_a_sampler_gives_up(problem: Problem) -> None:
    checker = Nothing()
    sampler = sampler_allocator("uniform", {}, problem.space, checker, np.random.default_rng(0))(
        problem.si
    )
    state = problem.space.space.allocState()
    assert not sampler.sample(state)
    assert checker.checks <= BatchSampler.ATTEMPTS * BatchSampler.MAX_BATCH
    assert not sampler.sampleNear(state, state, 0.1)


def test_prm_grows_its_roadmap_on_our_samples(problem: Problem, uniform_clearance: float) -> None:
    ou.setLogLevel(ou.LOG_ERROR)
    space, checker = problem.space, problem.checker()
    setup = og.SimpleSetup(space.space)
    si = setup.getSpaceInformation()
    setup.setStateValidityChecker(lambda s: bool(checker.valid(space.read(s)[None])[0]))
    allocate = sampler_allocator("obstacle_based", {}, space, checker, np.random.default_rng(5))
    si.setValidStateSamplerAllocator(allocate)
    planner = og.PRM(si)
    setup.setPlanner(planner)
    start, goal = space.new_states(np.array([[-4.0, -4.0, 0.0], [4.0, 4.0, 1.0]]))
    setup.setStartAndGoalStates(start, goal)
    setup.setup()
    # growRoadmap runs in this thread alone, so a Python condition is safe (unlike in solve)
    planner.growRoadmapPtc(ob.PlannerTerminationCondition(lambda: planner.milestoneCount() >= 12))
    data = ob.PlannerData(si)
    planner.getPlannerData(data)
    milestones = np.array(
        [space.read(data.getVertex(i).getState()) for i in range(data.numVertices())]
    )
    ou.setLogLevel(ou.LOG_WARN)
    assert len(allocate.samplers) == 1 and len(milestones) == 12
    assert problem.valid(milestones).all()
    assert np.median(problem.clearance(milestones)) < 0.4 * uniform_clearance


def test_gaussian_offsets_on_se3_and_joints() -> None:
    rng = np.random.default_rng(7)
    for demo in (narrow(), arm()):
        world = CollisionWorld(demo.environment)
        space = PlanningSpace(demo.environment, world.scene_bounds())
        centres = space.sample_uniform(rng, 4000)
        moved = gaussian_near(space, rng, centres, 0.01)
        for c in space.components:
            offset = np.linalg.norm(moved[:, c.vector] - centres[:, c.vector], axis=1)
            assert np.sqrt(np.mean(offset**2)) == pytest.approx(0.01 * c.extent, rel=0.1)
            assert np.all(moved[:, c.vector] >= np.array(c.lower))
            assert np.all(moved[:, c.vector] <= np.array(c.upper))
            if c.kind is ComponentKind.SE3:
                q = moved[:, c.offset + 3 : c.offset + 7]
                assert np.allclose(np.linalg.norm(q, axis=1), 1.0)
                p = centres[:, c.offset + 3 : c.offset + 7]
                angle = quaternion_angle(q[:, [3, 0, 1, 2]], p[:, [3, 0, 1, 2]])
                assert np.sqrt(np.mean(angle**2)) == pytest.approx(0.01 * np.pi, rel=0.1)


def test_uniform_near_stays_near() -> None:
    rng = np.random.default_rng(8)
    space = PlanningSpace(narrow().environment)
    centre = space.sample_uniform(rng, 1)[0]
    near = uniform_near(space, rng, centre, 0.3, 500)
    assert np.all(np.abs(near[:, :3] - centre[:3]) <= 0.3 + 1e-12)
    turn = quaternion_angle(near[:, [6, 3, 4, 5]], centre[[6, 3, 4, 5]])
    assert np.all(turn <= 0.3 + 1e-9) and turn.max() > 0.2


def test_max_clearance_needs_a_clearance(problem: Problem) -> None:
    rng = np.random.default_rng(0)
    with pytest.raises(CatalogError, match="max_clearance needs a clearance function"):
        sampler_allocator("max_clearance", {}, problem.space, Nothing(), rng)
    measure = world_clearance(problem.world, problem.space)
    allocate = sampler_allocator(
        "max_clearance", {"attempts": 2}, problem.space, Nothing(), rng, clearance=measure
    )
    assert allocate.spec.name == "max_clearance"
    assert isinstance(problem.checker(), ClearanceChecker)
    assert isinstance(Nothing(), Checker) and not isinstance(Nothing(), ClearanceChecker)


def test_the_sampler_catalog() -> None:
    assert set(SAMPLERS) == {
        "uniform",
        "obstacle_based",
        "gaussian",
        "bridge_test",
        "max_clearance",
    }
    assert sampler_spec(None).name == "uniform"
    assert sampler_spec("Bridge_Test").name == "bridge_test"
    with pytest.raises(CatalogError, match=r"unknown sampler 'medial': expected one of \["):
        sampler_spec("medial")
    for spec in SAMPLERS.values():
        schema = sampler_schema(spec)
        jsonschema.Draft202012Validator.check_schema(schema)
        jsonschema.validate({p.name: p.default for p in spec.params}, schema)
        assert spec.description
    gaussian = sampler_spec("gaussian")
    assert validate_sampler_params(gaussian, {"stddev": "0.1"}) == {"stddev": 0.1}
    with pytest.raises(
        CatalogError, match=r"gaussian has no parameter 'attempts': expected one of \['stddev'\]"
    ):
        validate_sampler_params(gaussian, {"attempts": 3})
    with pytest.raises(CatalogError, match="stddev must be > 0, got 0"):
        validate_sampler_params(gaussian, {"stddev": 0})
    with pytest.raises(CatalogError, match="uniform has no parameter 'x': it takes none"):
        space = PlanningSpace(rooms())
        sampler_allocator("uniform", {"x": 1}, space, Nothing(), np.random.default_rng())
    with pytest.raises(CatalogError, match="attempts must be >= 1, got 0"):
        validate_sampler_params(sampler_spec("max_clearance"), {"attempts": "0"})
