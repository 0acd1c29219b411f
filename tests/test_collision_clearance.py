"""Clearance on boxes at known distances."""

from __future__ import annotations

import math

import numpy as np
import trimesh

from vizmo.collision import CollisionWorld, clearance
from vizmo.model import Body, Environment, Mesh, MultiBody, Transform


def cube() -> Mesh:
    box = trimesh.creation.box((1, 1, 1))
    return Mesh(vertices=box.vertices, faces=box.faces)


def block(x: float, y: float = 0.0, **extra: object) -> MultiBody:
    place = Transform(position=(x, y, 0.0))
    return MultiBody(kind="passive", bodies=[Body(mesh="cube", transform=place)], **extra)


def robot() -> MultiBody:
    body = Body(mesh="cube", base_type="volumetric", base_motion="rotational")
    return MultiBody(kind="active", bodies=[body])


def test_distance_is_the_gap_and_points_lie_on_the_faces() -> None:
    env = Environment(multibodies=[robot(), block(3.0), block(-3.0)], meshes={"cube": cube()})
    w = CollisionWorld(env)
    configs = np.zeros((4, 6))
    configs[:, 0] = [0.5, -0.7, 2.0, 2.4]
    c = clearance(w, {0: configs})
    assert np.allclose(c.distance, [1.5, 1.3, 0.0, 0.0])
    assert c.pairs[:2] == [("robot/0", "obstacle/0"), ("robot/0", "obstacle/1")]
    assert np.allclose(c.points[0, :, 0], [1.0, 2.5])
    assert np.allclose(c.points[1, :, 0], [-1.2, -2.5])
    assert np.allclose(np.linalg.norm(c.points[:2, 0] - c.points[:2, 1], axis=1), c.distance[:2])


def test_rotated_robot_distance() -> None:
    env = Environment(multibodies=[robot(), block(3.0)], meshes={"cube": cube()})
    turned = [0.0, 0, 0, 0, 0, math.pi / 4]
    c = clearance(CollisionWorld(env), {0: turned})
    assert math.isclose(float(c.distance[0]), 2.5 - math.sqrt(0.5), rel_tol=1e-9)
    assert math.isclose(float(c.points[0, 0, 0]), math.sqrt(0.5), rel_tol=1e-9)


def test_moving_obstacles_and_nothing_to_measure() -> None:
    moving = MultiBody(
        kind="passive",
        moving=True,
        bodies=[Body(mesh="cube", base_type="planar", base_motion="translational")],
    )
    env = Environment(multibodies=[robot(), moving], meshes={"cube": cube()})
    c = clearance(CollisionWorld(env), {0: np.zeros(6)}, {0: [0.0, 4.0]})
    assert np.allclose(c.distance, [3.0]) and c.pairs == [("robot/0", "obstacle/0")]
    empty = Environment(multibodies=[robot()], meshes={"cube": cube()})
    c = clearance(CollisionWorld(empty), {0: np.zeros(6)})
    assert np.isinf(c.distance[0]) and np.isnan(c.points[0]).all() and c.pairs == [None]
