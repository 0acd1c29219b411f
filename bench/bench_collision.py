"""Batch validity vs a raw python-fcl ``collide`` loop on the same poses and geometry.

A rigid robot (a box with a cylinder, 40 triangles) among 40 obstacles (boxes, spheres and
walls, about 1,200 triangles) in a 20 x 20 x 6 box, at 10,000 random poses (free and
colliding). Both sides collide the robot against the obstacles merged into one BVH, as
OMPL.app does. The raw loops:

- ``raw, Transform built``: ``setTransform(fcl.Transform(q, t))`` then ``collide`` per pose,
  the plain way to check a pose given as arrays;
- ``raw, prebuilt``: ``setTransform`` of Transforms built before timing, then ``collide``:
  the floor, fcl alone.

``check_batch`` starts from the configurations: it also does the forward kinematics, the
boundary test and the box culling. Medians of interleaved repetitions, per check.

Run: ``.venv/bin/python bench/bench_collision.py``
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable

import fcl
import numpy as np
import trimesh

from vizmo.collision import CollisionWorld, check_batch
from vizmo.collision.geometry import bvh_model
from vizmo.kinematics.forward import body_transforms
from vizmo.kinematics.rotations import matrix_to_quaternion
from vizmo.model import Body, Boundary, Environment, Mesh, MultiBody, Transform

POSES = 10_000
REPEATS = 21


def scene(rng: np.random.Generator) -> Environment:
    box = trimesh.creation.box((1.2, 0.4, 0.3))
    tip = trimesh.creation.cylinder(0.15, 0.8, sections=8).apply_translation((0.6, 0, 0))
    robot = trimesh.Trimesh(
        np.concatenate([box.vertices, tip.vertices]),
        np.concatenate([box.faces, tip.faces + len(box.vertices)]),
    )
    meshes = {
        "robot": Mesh(vertices=robot.vertices, faces=robot.faces),
    }
    box = trimesh.creation.box((1, 1, 1))
    meshes["box"] = Mesh(vertices=box.vertices, faces=box.faces)
    sphere = trimesh.creation.icosphere(subdivisions=2, radius=0.7)
    meshes["sphere"] = Mesh(vertices=sphere.vertices, faces=sphere.faces)
    wall = trimesh.creation.box((8, 0.2, 6))
    meshes["wall"] = Mesh(vertices=wall.vertices, faces=wall.faces)
    bodies = [
        MultiBody(
            kind="active",
            bodies=[Body(mesh="robot", base_type="volumetric", base_motion="rotational")],
        )
    ]

    def obstacle(mesh: str, position: np.ndarray, rotation: np.ndarray) -> MultiBody:
        place = Transform(position=tuple(position), rotation=tuple(rotation))
        return MultiBody(kind="passive", bodies=[Body(mesh=mesh, transform=place)])

    for _ in range(26):
        bodies.append(
            obstacle("box", rng.uniform([-9, -9, -2.5], [9, 9, 2.5]), rng.uniform(-np.pi, np.pi, 3))
        )
    for _ in range(10):
        bodies.append(obstacle("sphere", rng.uniform([-9, -9, -2.5], [9, 9, 2.5]), np.zeros(3)))
    for x, y, rz in ((-4, 0, 0), (4, 0, 0), (0, -5, np.pi / 2), (0, 5, np.pi / 2)):
        bodies.append(obstacle("wall", np.array([x, y, 0.0]), np.array([0, 0, rz])))
    return Environment(
        boundary=Boundary(shape="box", ranges=[(-10, 10), (-10, 10), (-3, 3)]),
        multibodies=bodies,
        meshes=meshes,
    )


def median_per_check(runs: list[float]) -> float:
    return statistics.median(runs) / POSES * 1e6


def main() -> None:
    rng = np.random.default_rng(7)
    env = scene(rng)
    world = CollisionWorld(env)
    configs = np.concatenate(
        [
            rng.uniform([-8.5, -8.5, -1.5], [8.5, 8.5, 1.5], (POSES, 3)),
            rng.uniform(-np.pi, np.pi, (POSES, 3)),
        ],
        axis=1,
    )
    # The raw loops get the very poses and geometry check_batch uses.
    poses = body_transforms(env.robots[0], configs)[:, 0]
    quaternions = matrix_to_quaternion(poses[:, :3, :3])
    translations = np.ascontiguousarray(poses[:, :3, 3])
    mesh = env.meshes["robot"]
    robot = fcl.CollisionObject(bvh_model(mesh.vertices - mesh.vertex_mean, mesh.faces))
    obstacles = world.static.merged
    prebuilt = [fcl.Transform(q, t) for q, t in zip(quaternions, translations, strict=True)]
    request = fcl.CollisionRequest()

    def raw_built() -> int:
        hits = 0
        for q, t in zip(quaternions, translations, strict=True):
            robot.setTransform(fcl.Transform(q, t))
            hits += fcl.collide(robot, obstacles, request, fcl.CollisionResult()) > 0
        return hits

    def raw_prebuilt() -> int:
        hits = 0
        for transform in prebuilt:
            robot.setTransform(transform)
            hits += fcl.collide(robot, obstacles, request, fcl.CollisionResult()) > 0
        return hits

    def batch() -> int:
        return int((~check_batch(world, {0: configs}, names=False).valid).sum())

    def batch_named() -> int:
        return int((~check_batch(world, {0: configs}).valid).sum())

    cases: dict[str, Callable[[], int]] = {
        "raw, Transform built": raw_built,
        "raw, prebuilt": raw_prebuilt,
        "check_batch": batch,
        "check_batch, names": batch_named,
    }
    times: dict[str, list[float]] = {name: [] for name in cases}
    counts: dict[str, int] = {}
    for _ in range(REPEATS):
        for name, run in cases.items():
            start = time.perf_counter()
            counts[name] = run()
            times[name].append(time.perf_counter() - start)
    triangles = sum(len(env.meshes[m.bodies[0].mesh].faces) for m in env.obstacles)
    print(
        f"{POSES} poses, {len(env.obstacles)} obstacles ({triangles} triangles), "
        f"robot {len(mesh.faces)} triangles"
    )
    for name in cases:
        print(f"{name:24s} {median_per_check(times[name]):7.3f} us/check  invalid={counts[name]}")
    for base in ("raw, Transform built", "raw, prebuilt"):
        for name in ("check_batch", "check_batch, names"):
            ratio = statistics.median(times[name]) / statistics.median(times[base])
            print(f"ratio {name} / {base}: {ratio:.2f}x")


if __name__ == "__main__":
    main()
