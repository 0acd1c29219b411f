"""Validity of configurations: every robot inside the boundary, and no robot body touching an
obstacle (internal ones too), another robot, or a body of its own robot that is not adjacent.

Boundary rule: a robot is inside when every vertex of every one of its bodies is inside
(tested on each mesh's convex hull, which is exact since box and sphere boundaries are
convex); a 2D boundary bounds x and y only. Touching counts as colliding.

Robots absent from the configurations take no part; moving obstacles stand at rest unless
configurations pose them.

A batch runs in two passes. The first answers valid or not with the least Python work per
check: boxes cull in numpy, the static obstacles are one merged BVH, a body is posed only when
a check needs it, and a configuration stops at its first collision. The second pass names the
colliding pairs, for the invalid configurations only.
"""

from __future__ import annotations

from dataclasses import dataclass

import fcl
import numpy as np
import numpy.typing as npt

from vizmo.collision.boxes import (
    BoolArray,
    boxes_inside_boundary,
    boxes_overlap,
    inside_boundary,
    overlapping_pairs,
)
from vizmo.collision.world import (
    BOUNDARY,
    ActiveSet,
    Batch,
    CollisionWorld,
    Configs,
    fcl_poses,
)
from vizmo.model.arrays import FloatArray

Pair = tuple[str, str]
Indices = npt.NDArray[np.intp]

CHUNK = 4096
"""Configurations posed at once: bounds the memory of the transforms and boxes."""


@dataclass(frozen=True)
class Validity:
    valid: bool
    collisions: list[Pair]
    """The colliding pairs, ``(robot part, other part)``; ``(robot/k, "boundary")`` for a robot
    outside the boundary."""


@dataclass(frozen=True)
class BatchValidity:
    valid: BoolArray
    """(N,) whether each configuration is valid."""
    collisions: list[list[Pair]] | None
    """Per configuration its colliding pairs (empty when valid), or None when not asked for.
    Order: boundary, robot-obstacle, then body pairs (self, robot-robot, robot-moving)."""


def check(world: CollisionWorld, robots: Configs, obstacles: Configs | None = None) -> Validity:
    """Validity of one configuration of each given robot (robot index -> (D,))."""
    result = check_batch(world, robots, obstacles)
    assert result.collisions is not None
    return Validity(bool(result.valid[0]), result.collisions[0])


def check_batch(
    world: CollisionWorld,
    robots: Configs,
    obstacles: Configs | None = None,
    *,
    names: bool = True,
) -> BatchValidity:
    """Validity of N configurations: ``robots`` maps robot index -> (N, D), ``obstacles`` a
    moving obstacle's index -> (N, D). With ``names`` the colliding pairs are named too."""
    batch = Batch.of(world, robots, obstacles)
    active = ActiveSet(world, batch)
    valid = np.ones(batch.size, dtype=bool)
    collisions: list[list[Pair]] | None = [] if names else None
    for start in range(0, batch.size, CHUNK):
        part = _Chunk(world, active, batch.rows(slice(start, start + CHUNK)))
        chunk_valid = part.valid()
        valid[start : start + len(chunk_valid)] = chunk_valid
        if collisions is not None:
            collisions.extend(part.collisions(np.flatnonzero(~chunk_valid)))
    return BatchValidity(valid, collisions)


class _Chunk:
    """One slice of a batch: its poses, boxes and boundary test, and the two passes."""

    def __init__(self, world: CollisionWorld, active: ActiveSet, batch: Batch) -> None:
        self.world, self.active = world, active
        self.size = batch.size
        self.transforms = active.transforms(batch)
        self.lo, self.hi = active.boxes(self.transforms, world.margin)
        self.outside = self._outside()
        self.inside: BoolArray = ~np.any(self.outside, axis=1)

    def _outside(self) -> BoolArray:
        """(n, R): whether each given robot leaves the boundary."""
        boundary = self.world.environment.boundary
        outside = np.zeros((self.size, len(self.active.robot_ranges)), dtype=bool)
        if boundary is None:
            return outside
        for r, bodies in enumerate(self.active.robot_ranges):
            for g in bodies:
                rows = np.flatnonzero(
                    ~boxes_inside_boundary(boundary, self.lo[:, g], self.hi[:, g])
                )
                matrices = self.transforms[rows, g]
                points = self.active.hulls[g] @ matrices[:, :3, :3].transpose(0, 2, 1)
                points += matrices[:, None, :3, 3]
                outside[rows, r] |= ~inside_boundary(boundary, points)
        return outside

    def pair_tasks(self, rows: Indices) -> tuple[Indices, Indices, Indices]:
        """(i, x, y) of the active body pairs whose boxes overlap, in the given rows."""
        pairs = self.active.pairs
        if len(pairs) == 0:
            return rows[:0], pairs[:0, 0], pairs[:0, 1]
        lo, hi = self.lo[rows], self.hi[rows]
        hit = boxes_overlap(
            lo[:, pairs[:, 0]], hi[:, pairs[:, 0]], lo[:, pairs[:, 1]], hi[:, pairs[:, 1]]
        )
        i, p = np.nonzero(hit)
        return rows[i], pairs[p, 0], pairs[p, 1]

    def robot_boxes(self, rows: Indices) -> tuple[FloatArray, FloatArray]:
        """The world boxes (len(rows), R, 3) of the robot bodies in the given rows."""
        robot = self.active.robot_bodies
        lo, hi = self.lo, self.hi
        if len(rows) < self.size:
            lo, hi = lo[rows], hi[rows]
        if len(robot) < self.active.size:
            lo, hi = lo[:, robot], hi[:, robot]
        return lo, hi

    def valid(self) -> BoolArray:
        active, static = self.active, self.world.static
        rows = np.flatnonzero(self.inside)
        robot = active.robot_bodies
        tasks = [self.pair_tasks(rows)]
        if static.grid is not None:
            near = static.grid.may_overlap(*self.robot_boxes(rows))
            i, g = np.nonzero(near)
            tasks.insert(0, (rows[i], robot[g], np.full(len(i), active.size, np.intp)))
        objects = [*active.objects, static.merged]
        hits = self._run(objects, tasks, first_only=True)
        valid: BoolArray = np.array(self.inside)
        valid[[i for i, _, _ in hits]] = False
        return valid

    def collisions(self, bad: Indices) -> list[list[Pair]]:
        """The named colliding pairs of every configuration of the chunk (empty when valid)."""
        active, static = self.active, self.world.static
        out: list[list[Pair]] = [[] for _ in range(self.size)]
        if len(bad) == 0:
            return out
        for r, name in enumerate(active.robot_names):
            for i in bad[self.outside[bad, r]]:
                out[i].append((name, BOUNDARY))
        robot = active.robot_bodies
        i, g, s = overlapping_pairs(*self.robot_boxes(bad), static.lo, static.hi)
        tasks = [(bad[i], robot[g], s + active.size), self.pair_tasks(bad)]
        names = active.names + static.names
        for i, x, y in self._run([*active.objects, *static.objects], tasks, first_only=False):
            out[i].append((names[x], names[y]))
        return out

    def _run(
        self,
        objects: list[fcl.CollisionObject],
        tasks: list[tuple[Indices, Indices, Indices]],
        *,
        first_only: bool,
    ) -> list[tuple[int, int, int]]:
        """Collide the pairs (i, x, y) of configuration i, objects x and y, in order of i (the
        order of ``tasks`` within one i). Objects below ``active.size`` are posed for i first,
        each once; the rest are static. ``first_only`` stops a configuration at its first hit.
        Returns the colliding (i, x, y)."""
        config = np.concatenate([t[0] for t in tasks])
        if len(config) == 0:
            return []
        order = np.argsort(config, kind="stable")
        x = np.concatenate([t[1] for t in tasks])[order]
        y = np.concatenate([t[2] for t in tasks])[order]
        config = config[order]
        movable = self.active.size
        # Each (configuration, movable body) pose gets a slot; only the poses used are made.
        kx = config * movable + x
        ky = config * movable + np.minimum(y, movable - 1)
        used = np.zeros(self.size * movable, dtype=bool)
        used[kx] = True
        used[ky[y < movable]] = True
        slot = np.cumsum(used) - 1
        quaternions, translations = fcl_poses(self.transforms.reshape(-1, 4, 4)[used])
        kx, ky = slot[kx], slot[ky]
        collide, request, result = fcl.collide, fcl.CollisionRequest(), fcl.CollisionResult()
        dead = -1
        hits: list[tuple[int, int, int]] = []
        if movable == 1:
            # One rigid body against static obstacles: the tightest loop (the common case).
            first, last = objects[0], -1
            for i, ka, b in zip(config.tolist(), kx.tolist(), y.tolist(), strict=True):
                if i == dead:
                    continue
                if ka != last:
                    first.setQuatRotation(quaternions[ka])
                    first.setTranslation(translations[ka])
                    last = ka
                if collide(first, objects[b], request, result):
                    result.contacts.clear()
                    hits.append((i, 0, b))
                    if first_only:
                        dead = i
            return hits
        stamp = [-1] * movable
        for i, a, b, ka, kb in zip(
            config.tolist(), x.tolist(), y.tolist(), kx.tolist(), ky.tolist(), strict=True
        ):
            if i == dead:
                continue
            first = objects[a]
            if stamp[a] != ka:
                first.setQuatRotation(quaternions[ka])
                first.setTranslation(translations[ka])
                stamp[a] = ka
            second = objects[b]
            if b < movable and stamp[b] != kb:
                second.setQuatRotation(quaternions[kb])
                second.setTranslation(translations[kb])
                stamp[b] = kb
            if collide(first, second, request, result):
                result.contacts.clear()
                hits.append((i, a, b))
                if first_only:
                    dead = i
        return hits
