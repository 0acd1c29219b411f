"""Containment: bodies wholly inside closed bodies collide, though fcl sees no touching
triangles; open meshes contain nothing; the point-in-mesh test against trimesh's."""

from __future__ import annotations

import math
from typing import Any

import fcl
import numpy as np
import pytest
import trimesh

from vizmo.collision import CollisionWorld, check, check_batch
from vizmo.collision.containment import Solid, merged
from vizmo.collision.geometry import bvh_model
from vizmo.kinematics.forward import body_transforms
from vizmo.kinematics.rotations import matrix_to_quaternion
from vizmo.model import Body, Environment, Joint, Mesh, MultiBody, Transform


def mesh_of(shape: Any) -> Mesh:
    """A model mesh of a trimesh (``trimesh.util.concatenate`` is typed as any geometry)."""
    return Mesh(vertices=shape.vertices, faces=shape.faces)


def box_mesh(*extents: float) -> Mesh:
    return mesh_of(trimesh.creation.box(extents))


def open_box(*extents: float) -> Mesh:
    """A box without its top face: the same triangles fcl sees, minus two."""
    box = trimesh.creation.box(extents)
    keep = box.face_normals[:, 2] < 0.5
    return Mesh(vertices=box.vertices, faces=box.faces[keep])


def obstacle(mesh: str, position=(0.0, 0.0, 0.0), rotation=(0.0, 0.0, 0.0)) -> MultiBody:
    place = Transform(position=position, rotation=rotation)
    return MultiBody(kind="passive", bodies=[Body(mesh=mesh, transform=place)])


def rigid(mesh: str = "robot", base: str = "volumetric", motion: str = "rotational"):
    return MultiBody(kind="active", bodies=[Body(mesh=mesh, base_type=base, base_motion=motion)])


def world(multibodies: list[MultiBody], **meshes: Mesh) -> CollisionWorld:
    return CollisionWorld(Environment(multibodies=multibodies, meshes=meshes))


def test_robot_inside_a_wall_block_is_invalid_and_names_it() -> None:
    # A maze row: a 0.5 cube robot at the centre of the middle 1 x 1 x 1 block.
    blocks = [obstacle("wall", (x, 0.0, 0.0)) for x in (-1.0, 0.0, 1.0)]
    w = world(
        [rigid(base="planar", motion="translational"), *blocks],
        robot=box_mesh(0.5, 0.5, 0.5),
        wall=box_mesh(1, 1, 1),
    )
    inside = check(w, {0: [0.0, 0.0]})
    assert not inside.valid and inside.collisions == [("robot/0", "obstacle/1")]
    # Inside, touching two blocks across a seam, in the free row beside them.
    configs = [[0.0, 0.0], [0.1, 0.2], [0.5, 0.0], [0.0, 1.0]]
    named = check_batch(w, {0: configs})
    assert named.valid.tolist() == [False, False, False, True]
    assert named.collisions == [
        [("robot/0", "obstacle/1")],
        [("robot/0", "obstacle/1")],
        [("robot/0", "obstacle/1"), ("robot/0", "obstacle/2")],
        [],
    ]
    assert check_batch(w, {0: configs}, names=False).valid.tolist() == named.valid.tolist()


def test_open_mesh_has_no_inside() -> None:
    # Rule: only closed meshes contain. Inside an open box the robot touches nothing.
    w = world([rigid(), obstacle("cup")], robot=box_mesh(0.5, 0.5, 0.5), cup=open_box(2, 2, 2))
    assert check(w, {0: np.zeros(6)}).valid
    assert not check(w, {0: [0.8, 0, 0, 0, 0, 0]}).valid  # through the side: fcl
    closed = world([rigid(), obstacle("cup")], robot=box_mesh(0.5, 0.5, 0.5), cup=box_mesh(2, 2, 2))
    assert not check(closed, {0: np.zeros(6)}).valid


def test_robot_around_a_small_obstacle() -> None:
    w = world(
        [rigid(), obstacle("pebble", (3.0, 0.0, 0.0)), obstacle("pebble", (3.0, 1.1, 0.0))],
        robot=box_mesh(2, 2, 2),
        pebble=box_mesh(0.2, 0.2, 0.2),
    )
    # The robot encloses obstacle 0; then also touches obstacle 1 (named in obstacle order).
    configs = [[3.0, -0.5, 0, 0, 0, 0.3], [3.0, 0.1, 0, 0, 0, 0], [0.0, 0, 0, 0, 0, 0]]
    result = check_batch(w, {0: configs})
    assert result.valid.tolist() == [False, False, True]
    assert result.collisions == [
        [("robot/0", "obstacle/0")],
        [("robot/0", "obstacle/0"), ("robot/0", "obstacle/1")],
        [],
    ]
    assert check_batch(w, {0: configs}, names=False).valid.tolist() == [False, False, True]
    # An open robot mesh encloses nothing.
    hollow = world([rigid(), obstacle("pebble")], robot=open_box(2, 2, 2), pebble=box_mesh(1, 1, 1))
    assert check(hollow, {0: np.zeros(6)}).valid


def test_one_point_per_component() -> None:
    # One body of two apart cubes: the second lies in the wall while the first is outside it.
    pair = trimesh.util.concatenate(
        [trimesh.creation.box((0.4, 0.4, 0.4)).apply_translation((x, 0, 0)) for x in (-1, 1)]
    )
    w = world(
        [rigid(), obstacle("wall", (1.0, 0.0, 0.0))], robot=mesh_of(pair), wall=box_mesh(1, 1, 1)
    )
    assert check(w, {0: np.zeros(6)}).collisions == [("robot/0", "obstacle/0")]
    assert check(w, {0: [0, 3.0, 0, 0, 0, 0]}).valid


def test_a_cavity_is_outside() -> None:
    inner = trimesh.creation.box((2, 2, 2))
    inner.invert()
    shell = mesh_of(trimesh.util.concatenate([trimesh.creation.box((4, 4, 4)), inner]))
    w = world([rigid(), obstacle("shell")], robot=box_mesh(0.5, 0.5, 0.5), shell=shell)
    assert check(w, {0: np.zeros(6)}).valid  # in the hollow
    assert not check(w, {0: [1.5, 0, 0, 0, 0, 0]}).valid  # in the material


def test_non_convex_obstacle() -> None:
    # An L of two unit-aligned boxes: the notch is outside, the arms are inside.
    arms = [trimesh.creation.box((3, 1, 1)), trimesh.creation.box((1, 3, 1))]
    arms[0].apply_translation((1, 0, 0))
    arms[1].apply_translation((0, 1, 0))
    ell = mesh_of(trimesh.boolean.union(arms))
    w = world(
        [rigid(motion="translational"), obstacle("ell")], robot=box_mesh(0.25, 0.25, 0.25), ell=ell
    )
    centred = w.environment.meshes["ell"].vertex_mean
    at = [
        [x - centred[0], y - centred[1], -centred[2]] for x, y in ((1.5, 0), (0, 1.5), (1.5, 1.5))
    ]
    assert check_batch(w, {0: at}).valid.tolist() == [False, False, True]


def test_robots_and_links_inside_each_other() -> None:
    robots = [rigid("small", motion="translational"), rigid("big", motion="translational")]
    w = world(robots, small=box_mesh(0.5, 0.5, 0.5), big=box_mesh(2, 2, 2))
    assert check(w, {0: [0.0, 0, 0], 1: [0.3, 0, 0]}).collisions == [("robot/0", "robot/1")]
    assert check(w, {0: [0.0, 0, 0], 1: [3.0, 0, 0]}).valid
    # Link 2 hangs off link 1 back at the base's centre unless joint 1 swings it out.
    joints = [
        Joint(parent=0, child=1, kind="revolute", to_dh=Transform(position=(5.0, 0, 0))),
        Joint(parent=1, child=2, kind="revolute", to_dh=Transform(position=(-5.0, 0, 0))),
    ]
    bodies = [Body(mesh="big", base_type="fixed")]
    bodies += [Body(mesh="small", base_type="joint") for _ in range(2)]
    arm = MultiBody(kind="active", bodies=bodies, joints=joints)
    w = world([arm], small=box_mesh(0.5, 0.5, 0.5), big=box_mesh(2, 2, 2))
    result = check_batch(w, {0: [[0.0, 1.0], [math.pi, 0.0]]})
    assert result.valid.tolist() == [False, True]
    assert result.collisions == [[("robot/0/0", "robot/0/2")], []]


def test_moving_obstacle_around_the_robot() -> None:
    moving = MultiBody(
        kind="passive",
        moving=True,
        bodies=[Body(mesh="big", base_type="volumetric", base_motion="translational")],
    )
    w = world(
        [rigid("small", motion="translational"), moving],
        small=box_mesh(0.5, 0.5, 0.5),
        big=box_mesh(2, 2, 2),
    )
    result = check_batch(w, {0: [[0.0, 0, 0], [0.0, 0, 0]]}, {0: [[0.2, 0, 0], [4.0, 0, 0]]})
    assert result.collisions == [[("robot/0", "obstacle/0")], []]


def scene(rng: np.random.Generator) -> CollisionWorld:
    """Large blocks the robot fits in, pebbles that fit in the robot, and spheres."""
    multibodies = [rigid()]
    for mesh, count in (("block", 12), ("pebble", 25), ("ball", 6)):
        for _ in range(count):
            position = tuple(rng.uniform(-4, 4, 3))
            multibodies.append(obstacle(mesh, position, tuple(rng.uniform(-3, 3, 3))))
    ball = trimesh.creation.icosphere(subdivisions=2, radius=1.0)
    return world(
        multibodies,
        robot=box_mesh(0.8, 0.5, 0.4),
        block=box_mesh(2.0, 1.5, 1.5),
        pebble=box_mesh(0.2, 0.2, 0.2),
        ball=mesh_of(ball),
    )


def test_batch_agrees_with_fcl_and_trimesh_contains() -> None:
    rng = np.random.default_rng(3)
    w = scene(rng)
    env = w.environment
    # Random poses, half of them about an obstacle's centre.
    centres = np.array([m.bodies[0].transform.position for m in env.obstacles])
    positions = rng.uniform(-4.5, 4.5, (2000, 3))
    positions[::2] = centres[rng.integers(len(centres), size=1000)] + rng.normal(0, 0.2, (1000, 3))
    configs = np.c_[positions, rng.uniform(-3, 3, (2000, 3))]
    result = check_batch(w, {0: configs})
    poses = body_transforms(env.robots[0], configs)[:, 0]
    robot_mesh = env.meshes["robot"]
    robot = fcl.CollisionObject(bvh_model(robot_mesh.vertices, robot_mesh.faces))
    robot_shape = trimesh.Trimesh(robot_mesh.vertices, robot_mesh.faces)
    shapes, others = [], []
    for m in env.obstacles:
        mesh = env.meshes[m.bodies[0].mesh]
        matrix = body_transforms(
            MultiBody(
                kind="active",
                bodies=[Body(mesh="c", base_type="fixed", transform=m.bodies[0].transform)],
            ),
            np.zeros((1, 0)),
        )[0, 0]
        local = mesh.vertices - mesh.vertex_mean
        shapes.append(trimesh.Trimesh(local, mesh.faces).apply_transform(matrix))
        others.append(
            fcl.CollisionObject(
                bvh_model(local, mesh.faces), fcl.Transform(matrix[:3, :3], matrix[:3, 3])
            )
        )
    # trimesh (embree rays) on one vertex: the robot's in each obstacle, each obstacle's in
    # the robot (brought into the robot's frame).
    first = poses[:, :3, :3] @ robot_mesh.vertices[0] + poses[:, :3, 3]
    inverse = np.linalg.inv(poses)
    within = np.array(
        [
            shape.contains(first)
            | robot_shape.contains(inverse[:, :3, :3] @ shape.vertices[0] + inverse[:, :3, 3])
            for shape in shapes
        ]
    ).T
    quaternions = matrix_to_quaternion(poses[:, :3, :3])
    expected, contained = [], 0
    for row, (pose, q) in enumerate(zip(poses, quaternions, strict=True)):
        robot.setTransform(fcl.Transform(q, pose[:3, 3]))
        touching = [fcl.collide(robot, other) > 0 for other in others]
        contained += int(np.sum(within[row] & ~np.array(touching)))
        hits = np.flatnonzero(within[row] | touching)
        expected.append([("robot/0", f"obstacle/{k}") for k in hits])
    assert contained > 200
    assert result.collisions == expected
    assert result.valid.tolist() == [not e for e in expected]
    assert check_batch(w, {0: configs}, names=False).valid.tolist() == result.valid.tolist()


def solid_cases() -> list[tuple[str, trimesh.Trimesh]]:
    torus = trimesh.creation.torus(1.0, 0.3)
    overlapping = trimesh.util.concatenate(
        [
            trimesh.creation.box((2, 1, 1)),
            trimesh.creation.box((1, 2, 1.2)).apply_translation((-0.3, 0.5, 0)),
        ]
    )
    assert isinstance(overlapping, trimesh.Trimesh)
    flipped = trimesh.creation.icosphere(2)
    faces = flipped.faces.copy()
    faces[0] = faces[0][::-1]
    rotated = trimesh.creation.box((1, 2, 3))
    rotated.apply_transform(
        trimesh.transformations.random_rotation_matrix(np.array([0.1, 0.5, 0.9]))
    )
    return [
        ("torus", torus),
        ("rotated box", rotated),
        ("inconsistent winding", trimesh.Trimesh(flipped.vertices, faces)),
        ("overlapping parts", overlapping),
    ]


@pytest.mark.parametrize(("name", "shape"), solid_cases())
def test_point_in_mesh_matches_trimesh(name: str, shape: trimesh.Trimesh) -> None:
    rng = np.random.default_rng(4)
    points = rng.uniform(-1.6, 1.6, (20_000, 3))
    solid = Solid.of(merged(shape.vertices, shape.faces))
    assert solid is not None
    if name == "overlapping parts":  # the union, where even-odd would say outside
        parts = shape.split(only_watertight=True)
        expected = np.any([part.contains(points) for part in parts], axis=0)
    else:
        expected = trimesh.Trimesh(shape.vertices, shape.faces).contains(points)
    assert np.array_equal(solid.contains(points), expected)


def test_rays_through_edges_and_vertices() -> None:
    # A staircase of unit-aligned boxes and a lattice of points on its edges' lines: every
    # point strictly inside is in, every point outside the closed solid is out.
    steps = [
        trimesh.creation.box((1, 1, 1)).apply_translation((k * 0.5, 0, k * 0.5)) for k in range(3)
    ]
    union = trimesh.boolean.union(steps)
    solid = Solid.of(merged(union.vertices, union.faces))
    assert solid is not None
    axis = np.arange(-1.0, 2.01, 0.125)
    points = np.stack(np.meshgrid(axis, axis, axis), axis=-1).reshape(-1, 3)
    reach = np.array([np.abs(points - (k * 0.5, 0, k * 0.5)).max(axis=1) for k in range(3)])
    found = solid.contains(points)
    assert found[np.any(reach < 0.5, axis=0)].all()
    assert not found[np.all(reach > 0.5, axis=0)].any()
    assert Solid.of(merged(open_box(1, 1, 1).vertices, open_box(1, 1, 1).faces)) is None
