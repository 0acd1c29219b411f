"""The per-state checker agrees exactly with ``check_batch(names=False)``: on the demos, on
generated scenes (rigid, planar, translational and articulated robots, several robots, moving
obstacles, box, 2D and sphere boundaries, closed and open meshes, bodies inside others), by
configuration and by pose."""

from __future__ import annotations

import math

import fcl
import numpy as np
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st

from vizmo.collision import CollisionWorld, check_batch
from vizmo.collision.single import HullSupport, StateChecker, euler_quaternion, pose_quaternion
from vizmo.demo.scenes import arm, maze, narrow
from vizmo.kinematics.forward import body_transforms
from vizmo.kinematics.rotations import (
    euler_to_matrix,
    euler_to_quaternion,
    matrix_to_quaternion,
    quaternion_to_euler,
)
from vizmo.model import (
    Body,
    Boundary,
    DHParams,
    Environment,
    Joint,
    Mesh,
    MultiBody,
    Transform,
)
from vizmo.model.dofs import DofKind, robot_layouts


def mesh_of(shape: trimesh.Trimesh) -> Mesh:
    return Mesh(vertices=shape.vertices, faces=shape.faces)


def box(*extents: float) -> Mesh:
    return mesh_of(trimesh.creation.box(extents))


def open_box(*extents: float) -> Mesh:
    """A box without its top: nothing is inside it."""
    shape = trimesh.creation.box(extents)
    keep = shape.face_normals[:, 2] < 0.5
    return Mesh(vertices=shape.vertices, faces=shape.faces[keep])


def random_configs(environment: Environment, rng: np.random.Generator, count: int):
    """Per robot (count, D) configurations: positions over the boundary's box and a fifth
    beyond, angles all round, joints over their limits."""
    out = {}
    box_ranges = (
        environment.boundary.position_ranges() if environment.boundary else [(-6.0, 6.0)] * 3
    )
    for r, layout in enumerate(robot_layouts(environment)):
        columns = []
        for dof in layout.dofs:
            if dof.kind is DofKind.POSITION:
                axis = "xyz".index(dof.name[-1]) if dof.name[-1] in "xyz" else 0
                lo, hi = box_ranges[axis] if axis < len(box_ranges) else (-6.0, 6.0)
                span = hi - lo
                columns.append(rng.uniform(lo - 0.2 * span, hi + 0.2 * span, count))
            elif math.isfinite(dof.lower) and math.isfinite(dof.upper):
                columns.append(rng.uniform(dof.lower, dof.upper, count))
            else:
                columns.append(rng.uniform(-math.pi, math.pi, count))
        out[r] = np.stack(columns, axis=1)
    return out


def assert_agree(environment: Environment, configs: dict[int, np.ndarray]) -> np.ndarray:
    world = CollisionWorld(environment)
    expected = check_batch(world, configs, names=False).valid
    checker = StateChecker(world)
    got = checker.valid_many(configs)
    wrong = np.flatnonzero(got != expected)
    assert len(wrong) == 0, (
        f"{len(wrong)} disagree, first {wrong[0]}: expected {expected[wrong[0]]}"
    )
    for i in range(0, len(expected), max(1, len(expected) // 50)):
        assert checker.valid({r: q[i] for r, q in configs.items()}) == expected[i]
    return expected


@pytest.mark.parametrize("demo", [narrow, arm, maze], ids=["narrow", "arm", "maze"])
def test_demos_agree_with_check_batch(demo) -> None:
    environment = demo().environment
    valid = assert_agree(environment, random_configs(environment, np.random.default_rng(3), 4000))
    assert 0.05 < valid.mean() < 0.95


def rigid(mesh: str, base: str = "volumetric", motion: str = "rotational") -> MultiBody:
    return MultiBody(kind="active", bodies=[Body(mesh=mesh, base_type=base, base_motion=motion)])


def placed(mesh: str, position, rotation=(0.0, 0.0, 0.0), moving: bool = False) -> MultiBody:
    place = Transform(position=tuple(position), rotation=tuple(rotation))
    if moving:
        body = Body(mesh=mesh, transform=place, base_type="volumetric", base_motion="rotational")
        return MultiBody(kind="passive", bodies=[body], moving=True)
    return MultiBody(kind="passive", bodies=[Body(mesh=mesh, transform=place)])


def chain(links: int) -> MultiBody:
    """A free base with a chain of revolute box links."""
    bodies = [Body(mesh="base", base_type="volumetric", base_motion="rotational")]
    bodies += [Body(mesh="link", base_type="joint") for _ in range(links)]
    joints = [
        Joint(
            parent=i,
            child=i + 1,
            kind="revolute",
            limits=[(-2.5, 2.5)],
            to_dh=Transform(position=(0.4, 0.0, 0.0)),
            dh=DHParams(alpha=math.pi / 2 if i % 2 == 0 else 0.0),
            to_child=Transform(position=(0.4, 0.0, 0.0)),
        )
        for i in range(links)
    ]
    return MultiBody(kind="active", bodies=bodies, joints=joints)


MESHES = {
    "small": box(0.4, 0.3, 0.2),
    "cube": box(1.0, 1.0, 1.0),
    "ball": mesh_of(trimesh.creation.icosphere(subdivisions=1, radius=0.6)),
    "big": box(3.0, 3.0, 3.0),
    "hollow": open_box(2.5, 2.5, 2.5),
    "wall": box(6.0, 0.3, 4.0),
    "speck": mesh_of(trimesh.creation.icosphere(subdivisions=0, radius=0.1)),
    "base": box(0.5, 0.5, 0.5),
    "link": box(0.8, 0.15, 0.15),
    "pair": Mesh(  # two separate boxes: two components
        vertices=np.concatenate(
            [
                trimesh.creation.box((0.5, 0.5, 0.5)).vertices,
                trimesh.creation.box((0.3, 0.3, 0.3)).vertices + (1.0, 0.0, 0.0),
            ]
        ),
        faces=np.concatenate(
            [trimesh.creation.box((0.5, 0.5, 0.5)).faces, trimesh.creation.box().faces + 8]
        ),
    ),
}

ROBOTS = {
    "rigid": lambda: rigid("small"),
    "pair": lambda: rigid("pair"),
    "ball": lambda: rigid("ball"),
    "big": lambda: rigid("big"),
    "planar": lambda: rigid("small", "planar", "rotational"),
    "slider": lambda: rigid("cube", "planar", "translational"),
    "floater": lambda: rigid("small", "volumetric", "translational"),
    "chain": lambda: chain(3),
}


@st.composite
def scenes(draw: st.DrawFn) -> tuple[Environment, int]:
    robot_names = draw(st.lists(st.sampled_from(sorted(ROBOTS)), min_size=1, max_size=3))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    obstacles = []
    for _ in range(draw(st.integers(0, 6))):
        mesh = draw(st.sampled_from(["cube", "ball", "big", "hollow", "wall", "speck"]))
        obstacles.append(placed(mesh, rng.uniform(-4, 4, 3), rng.uniform(-math.pi, math.pi, 3)))
    for _ in range(draw(st.integers(0, 12))):  # small enough to lie inside a robot
        obstacles.append(placed("speck", rng.uniform(-3, 3, 3)))
    if draw(st.booleans()):
        obstacles.append(placed("ball", rng.uniform(-3, 3, 3), moving=True))
    boundary = draw(
        st.sampled_from(
            [
                None,
                Boundary(shape="box", ranges=[(-5, 5), (-5, 5), (-5, 5)]),
                Boundary(shape="box", ranges=[(-5, 5), (-4, 4)]),
                Boundary(shape="sphere", center=[0.0, 0.0, 0.0], radius=5.0),
                Boundary(shape="sphere", center=[0.5, -0.5], radius=4.5),
            ]
        )
    )
    environment = Environment(
        boundary=boundary,
        multibodies=[*(ROBOTS[name]() for name in robot_names), *obstacles],
        meshes=MESHES,
    )
    return environment, draw(st.integers(0, 2**32 - 1))


@settings(max_examples=40, deadline=None)
@given(scenes())
def test_generated_scenes_agree_with_check_batch(scene: tuple[Environment, int]) -> None:
    environment, seed = scene
    assert_agree(environment, random_configs(environment, np.random.default_rng(seed), 250))


def test_containment_cases_are_decided_like_check_batch() -> None:
    """Poses where fcl finds no contact but a body lies inside another: the robot inside a
    closed obstacle, an obstacle inside the robot, a robot inside another robot, and the same
    next to open meshes (which contain nothing)."""
    environment = Environment(
        boundary=None,
        multibodies=[
            rigid("big"),
            rigid("small"),
            placed("big", (6.0, 0.0, 0.0)),
            placed("speck", (-6.0, 0.0, 0.0)),
            placed("hollow", (0.0, 6.0, 0.0)),
        ],
        meshes=MESHES,
    )
    far = [0.0, -20.0, 0.0, 0.0, 0.0, 0.0]
    cases = {
        "small in obstacle": ([0.0, -9.0, 0.0, 0, 0, 0], [6.2, 0.1, 0.3, 0.3, 0.2, 0.1]),
        "speck in robot": ([-6.3, 0.2, 0.1, 0.5, 0.1, 0.0], far),
        "small in robot": ([0.0, 9.0, 0.0, 0, 0, 0], [0.2, 9.1, 0.1, 1.0, 0.5, 0.0]),
        "small in open box": ([0.0, -9.0, 0.0, 0, 0, 0], [0.1, 6.0, 0.1, 0.2, 0.0, 0.0]),
        "free": ([0.0, -9.0, 0.0, 0, 0, 0], [0.0, -12.0, 0.0, 0, 0, 0]),
    }
    configs = {
        0: np.array([big for big, _ in cases.values()]),
        1: np.array([small for _, small in cases.values()]),
    }
    world = CollisionWorld(environment)
    expected = check_batch(world, configs, names=False).valid
    assert expected.tolist() == [False, False, False, True, True]
    checker = StateChecker(world)
    assert checker.valid_many(configs).tolist() == expected.tolist()
    robot_only = {0: configs[0]}
    assert (
        checker.valid_many(robot_only).tolist()
        == check_batch(world, robot_only, names=False).valid.tolist()
    )
    small_only = {1: configs[1]}
    assert checker.valid_many(small_only).tolist() == [False, True, True, True, True]
    assert check_batch(world, small_only, names=False).valid.tolist() == [
        False,
        True,
        True,
        True,
        True,
    ]
    # fcl alone finds the contained ones apart: containment is what decides them.
    transforms = body_transforms(environment.robots[1], configs[1][:1])[0, 0]
    small = world.robots[1].objects[0]
    small.setTransform(fcl.Transform(transforms[:3, :3], transforms[:3, 3]))
    assert not fcl.collide(
        small, world.static.merged, fcl.CollisionRequest(), fcl.CollisionResult()
    )


def test_dense_containment_sweep() -> None:
    """A robot swept through and around a closed obstacle and a closed robot around small
    obstacles, on a fine grid of positions: cells with and without triangles, many times."""
    environment = Environment(
        boundary=Boundary(shape="box", ranges=[(-4, 4), (-4, 4), (-4, 4)]),
        multibodies=[rigid("pair"), placed("big", (0.5, 0.0, 0.0)), placed("speck", (-2.5, 1, 0))],
        meshes=MESHES,
    )
    rng = np.random.default_rng(11)
    count = 3000
    configs = {
        0: np.concatenate(
            [rng.uniform(-3.2, 3.2, (count, 3)), rng.uniform(-math.pi, math.pi, (count, 3))],
            axis=1,
        )
    }
    valid = assert_agree(environment, configs)
    assert 0.2 < valid.mean() < 0.9


def test_pose_check_matches_the_configuration() -> None:
    environment = narrow().environment
    world = CollisionWorld(environment)
    checker = StateChecker(world)
    check = checker.pose_check(0)
    assert check is not None
    rng = np.random.default_rng(5)
    configs = random_configs(environment, rng, 2000)[0]
    quaternions = euler_to_quaternion(configs[:, 3:])
    expected = check_batch(world, {0: configs}, names=False).valid
    got = [
        check(tuple(q[:3]), tuple(w))
        for q, w in zip(configs.tolist(), quaternions.tolist(), strict=True)
    ]
    assert got == expected.tolist()
    by_pose = [
        checker.valid_pose(0, q[:3], w)
        for q, w in zip(configs[:50].tolist(), quaternions[:50].tolist(), strict=True)
    ]
    assert by_pose == expected[:50].tolist()


def test_valid_pose_of_a_robot_without_the_fast_path() -> None:
    """Among moving obstacles a rigid robot goes the general way; by pose it still answers."""
    environment = Environment(
        boundary=None,
        multibodies=[rigid("small"), placed("ball", (0.0, 0.0, 0.0), moving=True)],
        meshes=MESHES,
    )
    world = CollisionWorld(environment)
    checker = StateChecker(world)
    assert checker.pose_check(0) is None
    turn = euler_to_quaternion(np.array([0.3, -0.2, 1.0])).tolist()
    assert checker.valid_pose(0, (0.2, 0.0, 0.0), turn) is False
    assert checker.valid_pose(0, (3.0, 0.0, 0.0), turn) is True
    angles = quaternion_to_euler(np.array(turn))
    config = np.r_[3.0, 0.0, 0.0, angles]
    assert checker.valid({0: config}) is True


def test_rotation_helpers_match_the_vectorized_ones() -> None:
    rng = np.random.default_rng(2)
    angles = rng.uniform(-math.pi, math.pi, (200, 3))
    quaternions = euler_to_quaternion(angles)
    ours = np.array([euler_quaternion(*a) for a in angles.tolist()])
    assert np.allclose(ours, quaternions, atol=1e-14)
    matrices = euler_to_matrix(angles)
    poses = [tuple(np.c_[m, np.zeros(3)].ravel().tolist()) for m in matrices]
    shepperd = np.array([pose_quaternion(p) for p in poses])
    assert np.allclose(shepperd, matrix_to_quaternion(matrices), atol=1e-14)


def test_bad_input_is_refused() -> None:
    checker = StateChecker(CollisionWorld(narrow().environment))
    with pytest.raises(ValueError, match="does not exist"):
        checker.valid({3: np.zeros(6)})
    with pytest.raises(ValueError, match="must be"):
        checker.valid({0: np.zeros(5)})
    with pytest.raises(ValueError, match="must be"):
        checker.valid_many({0: np.zeros(6)})
    arm_checker = StateChecker(CollisionWorld(arm().environment))
    with pytest.raises(ValueError, match="not one rigid body"):
        arm_checker.valid_pose(0, (0, 0, 0), (1, 0, 0, 0))


def test_hull_support_bounds_hold_the_support() -> None:
    rng = np.random.default_rng(4)
    hull = rng.normal(size=(60, 3)) * (0.6, 0.4, 0.15) + (0.2, 0.1, 0.0)
    support = HullSupport(hull)
    directions = rng.normal(size=(20_000, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    directions[:6] = np.vstack([np.eye(3), -np.eye(3)])  # face centres and cell edges
    exact = (directions @ hull.T).max(axis=1)
    cells = [support.cell(*d) for d in directions.tolist()]
    upper, lower = np.array(support.upper)[cells], np.array(support.lower)[cells]
    assert np.all(lower <= exact + 1e-12) and np.all(exact <= upper + 1e-12)
    assert np.median(upper - lower) < 0.1  # and tight enough to spare the vertex test
