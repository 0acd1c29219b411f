"""Validity truths on shapes with analytic answers, the thesis' narrow environment,
self-collision, several robots, moving obstacles, and batches against a raw fcl loop."""

from __future__ import annotations

import math

import fcl
import numpy as np
import pytest
import trimesh

from vizmo.collision import CollisionWorld, check, check_batch
from vizmo.collision.geometry import bvh_model
from vizmo.kinematics.forward import body_transforms
from vizmo.kinematics.rotations import matrix_to_quaternion
from vizmo.model import (
    Body,
    Boundary,
    Environment,
    Joint,
    Mesh,
    MultiBody,
    Transform,
)


def box_mesh(*extents: float) -> Mesh:
    box = trimesh.creation.box(extents)
    return Mesh(vertices=box.vertices, faces=box.faces)


def obstacle(mesh: str, position: tuple[float, ...], rotation=(0.0, 0.0, 0.0), kind="passive"):
    place = Transform(position=position, rotation=rotation)
    return MultiBody(kind=kind, bodies=[Body(mesh=mesh, transform=place)])


def rigid(mesh: str = "cube", base: str = "volumetric", motion: str = "rotational") -> MultiBody:
    return MultiBody(kind="active", bodies=[Body(mesh=mesh, base_type=base, base_motion=motion)])


def world(multibodies, boundary=None, **meshes: Mesh) -> CollisionWorld:
    meshes.setdefault("cube", box_mesh(1, 1, 1))
    env = Environment(boundary=boundary, multibodies=multibodies, meshes=meshes)
    return CollisionWorld(env)


def test_unit_boxes_at_known_separations() -> None:
    w = world([rigid(motion="translational"), obstacle("cube", (3.0, 0.0, 0.0))])
    # The faces meet at x = 2: apart, touching, overlapping.
    result = check_batch(w, {0: [[1.5, 0, 0], [2.0 - 1e-6, 0, 0], [2.0, 0.3, 0], [2.4, 0, 0]]})
    assert result.valid.tolist() == [True, True, False, False]
    assert result.collisions == [[], [], [("robot/0", "obstacle/0")], [("robot/0", "obstacle/0")]]


def test_rotated_box_reaches_by_its_half_diagonal() -> None:
    w = world([rigid(), obstacle("cube", (3.0, 0.0, 0.0))])
    reach = 2.5 - math.sqrt(0.5)  # a quarter-turned unit square reaches sqrt(2)/2
    turn = math.pi / 4
    configs = [[reach - 1e-6, 0, 0, 0, 0, turn], [reach + 1e-6, 0, 0, 0, 0, turn]]
    assert check_batch(w, {0: configs}).valid.tolist() == [True, False]


def narrow(boundary: Boundary) -> CollisionWorld:
    """The thesis' narrow passage: two parallel plates, a box robot between them."""
    plates = [obstacle("plate", (0.0, 0.0, -0.75)), obstacle("plate", (0.0, 0.0, 0.75))]
    return world([rigid(), *plates], boundary, plate=box_mesh(10, 10, 0.2))


def test_narrow_passage() -> None:
    w = narrow(Boundary(shape="box", ranges=[(-5, 5), (-5, 5), (-5, 5)]))
    # The plates' inner faces are at z = -0.65 and 0.65.
    assert check(w, {0: np.zeros(6)}).valid
    assert check(w, {0: [0, 0, 0.1, 0, 0, 0]}).valid
    moved = check(w, {0: [0, 0, 0.2, 0, 0, 0]})
    assert not moved.valid and moved.collisions == [("robot/0", "obstacle/1")]
    assert check(w, {0: [0, 0, -0.2, 0, 0, 0]}).collisions == [("robot/0", "obstacle/0")]
    # A quarter turn about x keeps the cube in; a turn of pi/4 makes it reach 0.707.
    assert check(w, {0: [0, 0, 0, math.pi / 2, 0, 0]}).valid
    assert not check(w, {0: [0, 0, 0, math.pi / 4, 0, 0]}).valid


def test_narrow_passage_boundary() -> None:
    w = narrow(Boundary(shape="box", ranges=[(-5, 5), (-5, 5), (-5, 5)]))
    # Touching the boundary is inside; any part beyond it is outside.
    assert check(w, {0: [4.5, 0, 0, 0, 0, 0]}).valid
    out = check(w, {0: [4.6, 0, 0, 0, 0, 0]})
    assert not out.valid and out.collisions == [("robot/0", "boundary")]
    both = check(w, {0: [4.8, 0, 0.2, 0, 0, 0]})
    assert both.collisions == [("robot/0", "boundary"), ("robot/0", "obstacle/1")]
    # The geometry counts, not just the position: turned, the corners reach out.
    assert not check(w, {0: [4.4, 0, 0, 0, 0, math.pi / 4]}).valid


def test_sphere_boundary_tests_the_vertices() -> None:
    w = world([rigid()], Boundary(shape="sphere", center=[0.0, 0.0, 0.0], radius=5.0))
    turned = math.pi / 4
    # The box's world box pokes out of the sphere at x = 4.25 but no vertex does.
    assert check(w, {0: [4.25, 0, 0, 0, 0, turned]}).valid
    assert not check(w, {0: [4.35, 0, 0, 0, 0, turned]}).valid


def test_planar_boundary_bounds_x_and_y_only() -> None:
    w = world([rigid(base="planar")], Boundary(shape="box", ranges=[(-2, 2), (-2, 2)]))
    assert check(w, {0: [1.5, 1.5, 0.0]}).valid
    assert not check(w, {0: [1.6, 0.0, 0.0]}).valid
    assert check(w, {0: [0.0, 0.0, math.pi / 4]}).valid
    # z is not bounded: the box may stand above a 2D boundary.
    assert check(world([rigid()], w.environment.boundary), {0: [0, 0, 9.0, 0, 0, 0]}).valid


def test_internal_and_surface_obstacles_collide() -> None:
    w = world(
        [
            rigid(motion="translational"),
            obstacle("cube", (3.0, 0.0, 0.0), kind="internal"),
            obstacle("cube", (-3.0, 0.0, 0.0), kind="surface"),
        ]
    )
    assert check(w, {0: [2.5, 0, 0]}).collisions == [("robot/0", "obstacle/0")]
    assert check(w, {0: [-2.5, 0, 0]}).collisions == [("robot/0", "obstacle/1")]


def arm(adjacencies: list[tuple[int, int]] | None = None) -> MultiBody:
    """Three 1 x 0.1 x 0.1 links end to end, each spanning x in [0, 1] of its own frame."""
    joints = [
        Joint(parent=0, child=1, kind="revolute", to_dh=Transform(position=(1.0, 0, 0))),
        Joint(parent=1, child=2, kind="revolute", to_dh=Transform(position=(1.0, 0, 0))),
    ]
    bodies = [Body(mesh="link", recenter="none", base_type="fixed")]
    bodies += [Body(mesh="link", recenter="none", base_type="joint") for _ in range(2)]
    return MultiBody(kind="active", bodies=bodies, joints=joints, adjacencies=adjacencies or [])


def link_mesh() -> Mesh:
    link = trimesh.creation.box((1.0, 0.1, 0.1)).apply_translation((0.5, 0, 0))
    return Mesh(vertices=link.vertices, faces=link.faces)


def test_self_collision_of_a_folded_arm() -> None:
    w = world([arm()], link=link_mesh())
    # Straight, neighbouring links touch at the joints: adjacent, so ignored.
    assert check(w, {0: [0.0, 0.0]}).valid
    folded = [math.pi - 0.2, math.pi - 0.2]
    result = check(w, {0: folded})
    assert not result.valid and result.collisions == [("robot/0/0", "robot/0/2")]
    assert check(world([arm([(0, 2)])], link=link_mesh()), {0: folded}).valid
    no_self = CollisionWorld(w.environment, self_collision=False)
    assert check(no_self, {0: folded}).valid


def test_several_robots() -> None:
    w = world([rigid(motion="translational"), rigid(motion="translational")])
    apart = {0: [0.0, 0, 0], 1: [2.0, 0, 0]}
    assert check(w, apart).valid
    result = check(w, {0: [0.0, 0, 0], 1: [0.5, 0, 0]})
    assert result.collisions == [("robot/0", "robot/1")]
    # A robot without configurations takes no part.
    assert check(w, {1: [0.0, 0, 0]}).valid
    with pytest.raises(ValueError, match="robot 2"):
        check(w, {2: [0.0, 0, 0]})
    with pytest.raises(ValueError, match="same number"):
        check_batch(w, {0: np.zeros((2, 3)), 1: np.zeros((3, 3))})


def test_moving_obstacles() -> None:
    moving = MultiBody(
        kind="passive",
        moving=True,
        bodies=[
            Body(
                mesh="cube",
                base_type="volumetric",
                base_motion="translational",
                transform=Transform(position=(5.0, 0, 0)),
            )
        ],
    )
    w = world([rigid(motion="translational"), obstacle("cube", (-5.0, 0, 0)), moving])
    # At rest it stands at its transform; posed, it moves.
    assert check(w, {0: [4.5, 0, 0]}).collisions == [("robot/0", "obstacle/1")]
    result = check_batch(w, {0: [[0.0, 0, 0], [0.0, 0, 0]]}, {1: [[0.5, 0, 0], [3.0, 0, 0]]})
    assert result.valid.tolist() == [False, True]
    assert result.collisions == [[("robot/0", "obstacle/1")], []]
    with pytest.raises(ValueError, match="obstacle 0"):
        check(w, {0: [0.0, 0, 0]}, {0: [0.0]})


def random_scene(rng: np.random.Generator) -> CollisionWorld:
    obstacles = [
        obstacle("cube", tuple(rng.uniform(-3, 3, 3)), tuple(rng.uniform(-3, 3, 3)))
        for _ in range(25)
    ]
    bar = box_mesh(1.5, 0.3, 0.2)
    return world([rigid("bar"), *obstacles], bar=bar)


def test_batch_agrees_with_a_raw_fcl_loop() -> None:
    rng = np.random.default_rng(11)
    w = random_scene(rng)
    env = w.environment
    configs = np.c_[rng.uniform(-3.5, 3.5, (3000, 3)), rng.uniform(-3, 3, (3000, 3))]
    result = check_batch(w, {0: configs})
    poses = body_transforms(env.robots[0], configs)[:, 0]
    robot = fcl.CollisionObject(bvh_model(env.meshes["bar"].vertices, env.meshes["bar"].faces))
    cube = bvh_model(env.meshes["cube"].vertices, env.meshes["cube"].faces)
    others = []
    for m in env.obstacles:
        t = m.bodies[0].transform
        matrix = body_transforms(
            MultiBody(kind="active", bodies=[Body(mesh="c", base_type="fixed", transform=t)]),
            np.zeros((1, 0)),
        )[0, 0]
        others.append(fcl.CollisionObject(cube, fcl.Transform(matrix[:3, :3], matrix[:3, 3])))
    quaternions = matrix_to_quaternion(poses[:, :3, :3])
    expected_valid, expected_names = [], []
    for q, t in zip(quaternions, poses[:, :3, 3], strict=True):
        robot.setTransform(fcl.Transform(q, t))
        hits = [k for k, o in enumerate(others) if fcl.collide(robot, o)]
        expected_valid.append(not hits)
        expected_names.append([("robot/0", f"obstacle/{k}") for k in hits])
    assert 0.2 < np.mean(expected_valid) < 0.9
    assert any(len(names) > 1 for names in expected_names)
    assert result.valid.tolist() == expected_valid
    assert result.collisions == expected_names
    assert check_batch(w, {0: configs}, names=False).collisions is None


def test_articulated_batch_matches_single_checks() -> None:
    rng = np.random.default_rng(5)
    w = world([arm(), obstacle("cube", (1.5, 1.0, 0.0))], link=link_mesh())
    configs = rng.uniform(-math.pi, math.pi, (300, 2))
    batch = check_batch(w, {0: configs})
    singles = [check(w, {0: q}) for q in configs]
    assert batch.valid.tolist() == [s.valid for s in singles]
    assert batch.collisions == [s.collisions for s in singles]
    kinds = {pair for s in singles for pair in s.collisions}
    assert ("robot/0/0", "robot/0/2") in kinds and ("robot/0/1", "obstacle/0") in kinds
