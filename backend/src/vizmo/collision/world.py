"""The collision world of an environment: static obstacles placed once, multibodies that
configurations move (robots and moving obstacles) posed per check.

Names: a multibody is ``robot/{k}`` (k among the robots) or ``obstacle/{k}`` (k among the
obstacles), with ``/{body}`` appended when it has more than one body. A world poses its fcl
objects in place, so one world serves one thread at a time.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import fcl
import numpy as np
import numpy.typing as npt

from vizmo.collision.boxes import OccupancyGrid, world_boxes
from vizmo.collision.containment import Components, Interiors, Solid
from vizmo.collision.geometry import BodyGeometry, GeometryCache, bvh_model
from vizmo.kinematics.forward import KinematicTree
from vizmo.kinematics.rotations import matrix_to_quaternion
from vizmo.model.arrays import FloatArray, IntArray
from vizmo.model.environment import Environment, MultiBody

BOUNDARY = "boundary"


def multibody_names(environment: Environment) -> list[str]:
    """The name of each multibody, in environment order: ``robot/{k}`` (k among the robots)
    or ``obstacle/{k}`` (k among the obstacles); bodies are named from it by
    :func:`body_name`."""
    robots = obstacles = 0
    names = []
    for multibody in environment.multibodies:
        if multibody.is_robot:
            names.append(f"robot/{robots}")
            robots += 1
        else:
            names.append(f"obstacle/{obstacles}")
            obstacles += 1
    return names


def body_name(multibody_name: str, multibody: MultiBody, body: int) -> str:
    return f"{multibody_name}/{body}" if len(multibody.bodies) > 1 else multibody_name


def fcl_transform(matrix: np.ndarray) -> fcl.Transform:
    return fcl.Transform(np.asarray(matrix[:3, :3]), np.asarray(matrix[:3, 3]))


@dataclass(frozen=True)
class Mover:
    """A multibody that configurations move. Only bodies with triangles are kept, in body
    order: ``bodies[g]`` is the body of geometry ``g``."""

    name: str
    tree: KinematicTree
    bodies: list[int]
    body_names: list[str]
    objects: list[fcl.CollisionObject]
    center: FloatArray
    half: FloatArray
    hulls: list[FloatArray]
    components: list[Components]
    solids: list[Solid | None]
    self_pairs: IntArray
    """(P, 2) geometry indices of the body pairs checked against each other."""

    @classmethod
    def build(
        cls, name: str, multibody: MultiBody, cache: GeometryCache, self_collision: bool
    ) -> Mover:
        kept: list[tuple[int, BodyGeometry]] = []
        for b, body in enumerate(multibody.bodies):
            geometry = cache.get(body)
            if geometry is not None:
                kept.append((b, geometry))
        bodies = [b for b, _ in kept]
        pairs = np.zeros((0, 2), np.int64)
        if self_collision and len(kept) > 1:
            adjacent = {(j.parent, j.child) for j in multibody.joints}
            adjacent |= set(multibody.adjacencies)
            adjacent |= {(b, a) for a, b in adjacent}
            pairs = np.array(
                [
                    (g, h)
                    for g in range(len(bodies))
                    for h in range(g + 1, len(bodies))
                    if (bodies[g], bodies[h]) not in adjacent
                ],
                np.int64,
            ).reshape(-1, 2)
        return cls(
            name=name,
            tree=KinematicTree(multibody),
            bodies=bodies,
            body_names=[body_name(name, multibody, b) for b in bodies],
            objects=[fcl.CollisionObject(g.model) for _, g in kept],
            center=np.array([g.center for _, g in kept]).reshape(-1, 3),
            half=np.array([g.half for _, g in kept]).reshape(-1, 3),
            hulls=[g.hull for _, g in kept],
            components=[g.components for _, g in kept],
            solids=[g.solid for _, g in kept],
            self_pairs=pairs,
        )


@dataclass(frozen=True)
class StaticScene:
    """The obstacles that do not move, each body placed once, and all of them merged into one
    BVH (the fastest single check). Triangle t of the merged model belongs to body
    ``searchsorted(triangle_starts, t, "right") - 1``. ``points`` are the bodies' component
    points in world frame, with their body (``point_owner``), their component's volume and
    a grid of them."""

    names: list[str]
    objects: list[fcl.CollisionObject]
    matrices: FloatArray
    """(S, 4, 4) where each body stands."""
    components: list[Components]
    solids: list[Solid | None]
    points: FloatArray
    point_owner: IntArray
    point_volume: FloatArray
    point_grid: OccupancyGrid | None
    lo: FloatArray
    hi: FloatArray
    merged: fcl.CollisionObject | None
    triangle_starts: IntArray
    grid: OccupancyGrid | None

    @classmethod
    def build(cls, parts: list[tuple[str, BodyGeometry, FloatArray]], margin: float) -> StaticScene:
        vertices, faces, lo, hi, starts, points = [], [], [], [], [0], [np.zeros((0, 3))]
        offset = 0
        for _, geometry, matrix in parts:
            points.append(geometry.components.points @ matrix[:3, :3].T + matrix[:3, 3])
            world = geometry.vertices @ matrix[:3, :3].T + matrix[:3, 3]
            vertices.append(world)
            faces.append(geometry.faces + offset)
            offset += len(world)
            lo.append(world.min(axis=0) - margin)
            hi.append(world.max(axis=0) + margin)
            starts.append(starts[-1] + len(geometry.faces))
        everywhere = np.concatenate(points)
        merged = (
            fcl.CollisionObject(bvh_model(np.concatenate(vertices), np.concatenate(faces)))
            if parts
            else None
        )
        return cls(
            names=[name for name, _, _ in parts],
            objects=[fcl.CollisionObject(g.model, fcl_transform(m)) for _, g, m in parts],
            matrices=np.array([m for _, _, m in parts]).reshape(-1, 4, 4),
            components=[g.components for _, g, _ in parts],
            solids=[g.solid for _, g, _ in parts],
            points=everywhere,
            point_owner=np.repeat(np.arange(len(parts)), [len(p) for p in points[1:]]),
            point_volume=np.concatenate(
                [np.zeros(0), *(g.components.volumes for _, g, _ in parts)]
            ),
            point_grid=OccupancyGrid.build(everywhere, everywhere) if parts else None,
            lo=np.array(lo).reshape(-1, 3),
            hi=np.array(hi).reshape(-1, 3),
            merged=merged,
            triangle_starts=np.array(starts, np.int64),
            grid=OccupancyGrid.build(np.array(lo), np.array(hi)) if parts else None,
        )

    def body_of_triangle(self, triangle: int) -> int:
        return int(np.searchsorted(self.triangle_starts, triangle, "right") - 1)


class CollisionWorld:
    """Collision objects for an environment whose ``meshes`` are loaded.

    ``self_collision`` checks each robot's bodies against each other, except pairs joined by a
    joint and the multibody's ``adjacencies``.
    """

    def __init__(self, environment: Environment, *, self_collision: bool = True) -> None:
        self.environment = environment
        cache = GeometryCache(environment.meshes)
        named = list(zip(multibody_names(environment), environment.multibodies, strict=True))
        robots = [(name, m) for name, m in named if m.is_robot]
        obstacles = [(name, m) for name, m in named if not m.is_robot]
        self.robots = [Mover.build(name, m, cache, self_collision) for name, m in robots]
        self.moving = {
            k: Mover.build(name, m, cache, False)
            for k, (name, m) in enumerate(obstacles)
            if m.moving
        }
        parts: list[tuple[str, BodyGeometry, FloatArray]] = []
        for name, m in obstacles:
            if m.moving:
                continue
            rest = KinematicTree(m).rest_transforms()[0]
            for b, body in enumerate(m.bodies):
                geometry = cache.get(body)
                if geometry is not None:
                    parts.append((body_name(name, m, b), geometry, rest[b]))
        reach = [float(np.abs(g.vertices).max()) for g in cache.built.values() if g is not None]
        reach += [float(np.abs(m[:3, 3]).max()) for _, _, m in parts]
        if environment.boundary is not None:
            reach += [abs(v) for r in environment.boundary.position_ranges() for v in r]
        scale = max([1.0, *reach])
        self.margin = 1e-9 * scale
        """Growth of every box, so that rounding never culls a pair fcl would call touching."""
        self.static = StaticScene.build(parts, self.margin)

    def scene_bounds(self) -> FloatArray | None:
        """(2, 3) box of the static obstacles, or None without any."""
        if len(self.static.lo) == 0:
            return None
        return np.stack([self.static.lo.min(axis=0), self.static.hi.max(axis=0)])


Configs = Mapping[int, npt.ArrayLike]
"""Configurations by robot index (or, for moving obstacles, obstacle index): (N, D) or (D,)."""


@dataclass(frozen=True)
class Batch:
    """Validated configurations of one call: every array (N, D) with the same N."""

    robots: dict[int, FloatArray]
    obstacles: dict[int, FloatArray]
    size: int

    @classmethod
    def of(cls, world: CollisionWorld, robots: Configs, obstacles: Configs | None) -> Batch:
        def normalize(
            configs: Configs, movers: Mapping[int, Mover], what: str
        ) -> dict[int, FloatArray]:
            out: dict[int, FloatArray] = {}
            for k, q in configs.items():
                if k not in movers:
                    raise ValueError(f"{what} {k} does not exist or is not moving")
                array = np.asarray(q, np.float64)
                out[k] = array.reshape(1, -1) if array.ndim == 1 else array
            return out

        robot_configs = normalize(robots, dict(enumerate(world.robots)), "robot")
        obstacle_configs = normalize(obstacles or {}, world.moving, "obstacle")
        sizes = {len(q) for q in (*robot_configs.values(), *obstacle_configs.values())}
        if len(sizes) > 1:
            raise ValueError(f"every multibody needs the same number of configurations: {sizes}")
        return cls(robot_configs, obstacle_configs, sizes.pop() if sizes else 1)

    def rows(self, part: slice) -> Batch:
        robots = {k: q[part] for k, q in self.robots.items()}
        obstacles = {k: q[part] for k, q in self.obstacles.items()}
        return Batch(robots, obstacles, len(range(*part.indices(self.size))))


class ActiveSet:
    """The bodies one call moves, as one flat list: the given robots' geometries (robot order),
    then every moving obstacle's. ``pairs`` are the body pairs that can collide: each robot's
    self-collision pairs, robots against each other, robots against moving obstacles.
    ``interiors`` covers the active bodies, then the static ones (index ``size + s``)."""

    def __init__(self, world: CollisionWorld, batch: Batch) -> None:
        robots = sorted(batch.robots)
        self.movers: list[tuple[Mover, int, bool]] = [(world.robots[k], k, True) for k in robots]
        """(mover, its robot or obstacle index, is a robot)."""
        self.movers += [(m, k, False) for k, m in sorted(world.moving.items())]
        starts = np.cumsum([0] + [len(m.bodies) for m, _, _ in self.movers])
        self.robot_ranges = [range(starts[i], starts[i + 1]) for i in range(len(robots))]
        self.robot_names = [world.robots[k].name for k in robots]
        self.objects = [o for m, _, _ in self.movers for o in m.objects]
        self.names = [n for m, _, _ in self.movers for n in m.body_names]
        self.hulls = [h for m, _, _ in self.movers for h in m.hulls]
        self.interiors = Interiors.of(
            [c for m, _, _ in self.movers for c in m.components] + world.static.components,
            [s for m, _, _ in self.movers for s in m.solids] + world.static.solids,
        )
        self.center = np.concatenate([m.center for m, _, _ in self.movers] + [np.zeros((0, 3))])
        self.half = np.concatenate([m.half for m, _, _ in self.movers] + [np.zeros((0, 3))])
        self.robot_bodies = np.array([g for r in self.robot_ranges for g in r], np.int64)
        pairs = [m.self_pairs + starts[i] for i, (m, _, _) in enumerate(self.movers)]
        for i, first in enumerate(self.robot_ranges):
            for j in range(i + 1, len(self.movers)):
                second = range(starts[j], starts[j + 1])
                pairs.append(np.array([(a, b) for a in first for b in second], np.int64))
        self.pairs = np.concatenate([p.reshape(-1, 2) for p in pairs] + [np.zeros((0, 2), int)])
        self.size = len(self.objects)

    def transforms(self, batch: Batch) -> FloatArray:
        """(N, A, 4, 4) world transforms of the active bodies."""
        blocks = []
        for mover, key, is_robot in self.movers:
            configs = batch.robots[key] if is_robot else batch.obstacles.get(key)
            full = (
                mover.tree.rest_transforms() if configs is None else mover.tree.transforms(configs)
            )
            every = len(mover.bodies) == mover.tree.body_count
            blocks.append(full if every else full[:, mover.bodies])
        if len(blocks) == 1 and len(blocks[0]) == batch.size:
            return blocks[0]
        out = np.empty((batch.size, self.size, 4, 4))
        start = 0
        for block in blocks:  # a block at rest has one row, broadcast to all
            out[:, start : start + block.shape[1]] = block
            start += block.shape[1]
        return out

    def boxes(self, transforms: np.ndarray, margin: float) -> tuple[FloatArray, FloatArray]:
        return world_boxes(transforms, self.center, self.half, margin)


def fcl_poses(transforms: np.ndarray) -> tuple[list[list[float]], list[FloatArray]]:
    """Flat (quaternions, translations) of (..., 4, 4) transforms in the form the fcl setters
    take fastest: ``setQuatRotation`` a list of 4 floats, ``setTranslation`` an array row."""
    matrices = transforms.reshape(-1, 4, 4)
    quaternions = matrix_to_quaternion(matrices[:, :3, :3]).tolist()
    return quaternions, list(np.ascontiguousarray(matrices[:, :3, 3]))
