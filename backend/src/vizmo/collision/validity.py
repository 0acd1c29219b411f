"""Validity of configurations: every robot inside the boundary, and no robot body touching an
obstacle (internal ones too), another robot, or a body of its own robot that is not adjacent.

Boundary rule: a robot is inside when every vertex of every one of its bodies is inside
(tested on each mesh's convex hull, which is exact since box and sphere boundaries are
convex); a 2D boundary bounds x and y only. Touching counts as colliding.

Containment rule: a body (or a connected part of its mesh) wholly inside a closed body, an
obstacle, another robot or another link, collides with it too, though fcl, for which meshes
are surfaces, finds no touching triangles; so does a closed body wholly around another. Open
meshes contain nothing (:mod:`vizmo.collision.containment`).

Robots absent from the configurations take no part; moving obstacles stand at rest unless
configurations pose them.

A batch runs in two passes. The first answers valid or not with the least Python work per
check: boxes cull in numpy, the static obstacles are one merged BVH, a body is posed only when
a check needs it, and a configuration stops at its first collision; then the configurations
still valid get the containment test, on the body pairs whose boxes the points fall in. The
second pass names the colliding pairs, touching or contained, for the invalid configurations
only.
"""

from __future__ import annotations

from dataclasses import dataclass

import fcl
import numpy as np
import numpy.typing as npt

from vizmo.collision.boxes import (
    BoolArray,
    OccupancyGrid,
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


NO_PAIRS: list[Pair] = []
"""The pairs of every valid configuration of a batch, one list shared by all (never to be
appended to): a list each would be one more object per configuration for the garbage
collector to walk, and its full collections then cost more than the check."""


@dataclass(frozen=True)
class BatchValidity:
    valid: BoolArray
    """(N,) whether each configuration is valid."""
    collisions: list[list[Pair]] | None
    """Per configuration its colliding pairs (empty when valid), or None when not asked for.
    Order: boundary, robot-obstacle, then body pairs (self, robot-robot, robot-moving); a
    contained pair stands where a touching one would."""


def check(world: CollisionWorld, robots: Configs, obstacles: Configs | None = None) -> Validity:
    """Validity of one configuration of each given robot (robot index -> (D,))."""
    result = check_batch(world, robots, obstacles)
    assert result.collisions is not None
    return Validity(bool(result.valid[0]), list(result.collisions[0]))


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
        pairs = self.pair_tasks(rows)
        near: tuple[Indices, Indices] = (rows[:0], robot[:0])
        tasks = [pairs]
        if static.grid is not None:
            i, g = np.nonzero(static.grid.may_overlap(*self.robot_boxes(rows)))
            near = (rows[i], robot[g])
            tasks.insert(0, (*near, np.full(len(i), active.size, np.intp)))
        config, x, y = (np.concatenate(column) for column in zip(*tasks, strict=True))
        hits = self._run([*active.objects, static.merged], config, x, y, first_only=True)
        valid: BoolArray = np.array(self.inside)
        valid[config[hits]] = False
        if active.interiors.any_closed:
            valid[self._containing(valid, near, pairs)] = False
        return valid

    def _containing(
        self, valid: BoolArray, near: tuple[Indices, Indices], pairs: tuple[Indices, ...]
    ) -> Indices:
        """The configurations still valid where a body lies inside another, among the robot
        bodies near static obstacles (``near``: configuration, body) and the active body
        ``pairs`` (configuration, x, y; tested both ways)."""
        i, x, y = (column[valid[pairs[0]]] for column in pairs)
        found = [(i, x, y), (i, y, x)]
        grid = self.world.static.grid
        if grid is not None:
            i, g = (column[valid[near[0]]] for column in near)
            found += self._static_candidates(grid, i, g)
        config, x, y = (np.concatenate(column) for column in zip(*found, strict=True))
        return config[self._inside(config, x, y)]

    def _static_candidates(
        self, grid: OccupancyGrid, i: Indices, g: Indices
    ) -> list[tuple[Indices, Indices, Indices]]:
        """(configuration, x, y) where body x may lie inside body y, for robot bodies (i, g)
        and static bodies (``size`` + s): a point of x must lie in the box of y. The robot's
        points are culled by the obstacles' grid; the boxes of closed robot bodies by the grid
        of the obstacles' points, for the obstacle components whose volume fits in the largest
        such box."""
        interiors, static = self.active.interiors, self.world.static
        k, points = interiors.world_points(g, self.transforms[i, g])
        kept = np.flatnonzero(grid.occupied(points))
        m, _, s = overlapping_pairs(points[kept, None], points[kept, None], static.lo, static.hi)
        found = [(i[k[kept[m]]], g[k[kept[m]]], s + self.active.size)]
        closed = interiors.solid[g] >= 0
        capacity = np.prod(2 * self.active.half[g[closed]], axis=1).max(initial=-1.0)
        fits = np.flatnonzero(static.point_volume <= capacity)
        if static.point_grid is not None and len(fits):
            i, g = i[closed], g[closed]
            lo, hi = self.lo[i, g], self.hi[i, g]
            kept = np.flatnonzero(static.point_grid.may_overlap(lo, hi))
            points = static.points[fits]
            m, _, q = overlapping_pairs(lo[kept, None], hi[kept, None], points, points)
            found.append((i[kept[m]], static.point_owner[fits[q]] + self.active.size, g[kept[m]]))
        return found

    def collisions(self, bad: Indices) -> list[list[Pair]]:
        """The named colliding pairs of every configuration of the chunk (empty when valid)."""
        active, static = self.active, self.world.static
        out: list[list[Pair]] = [NO_PAIRS] * self.size
        if len(bad) == 0:
            return out
        for i in bad.tolist():
            out[i] = []
        for r, name in enumerate(active.robot_names):
            for i in bad[self.outside[bad, r]]:
                out[i].append((name, BOUNDARY))
        robot = active.robot_bodies
        i, g, s = overlapping_pairs(*self.robot_boxes(bad), static.lo, static.hi)
        tasks = [(bad[i], robot[g], s + active.size), self.pair_tasks(bad)]
        config, x, y = (np.concatenate(column) for column in zip(*tasks, strict=True))
        hit = np.zeros(len(config), dtype=bool)
        objects = [*active.objects, *static.objects]
        hit[self._run(objects, config, x, y, first_only=False)] = True
        if active.interiors.any_closed:
            # The pairs fcl found apart, tested both ways: x inside y, then y inside x.
            rest = np.flatnonzero(~hit)
            ways = np.r_[x[rest], y[rest]], np.r_[y[rest], x[rest]]
            inside = self._inside(np.tile(config[rest], 2), *ways)
            hit[rest] = inside[: len(rest)] | inside[len(rest) :]
        found = np.flatnonzero(hit)
        found = found[np.argsort(config[found], kind="stable")]
        names = active.names + static.names
        for i, a, b in zip(
            config[found].tolist(), x[found].tolist(), y[found].tolist(), strict=True
        ):
            out[i].append((names[a], names[b]))
        return out

    def _inside(self, config: Indices, x: Indices, y: Indices) -> BoolArray:
        """(K,) whether body x of configuration ``config`` lies inside body y (indices below
        ``active.size`` are active bodies, the rest static ``size + s``)."""
        lo, hi = self._boxes(config, y)
        return self.active.interiors.inside(
            x, y, x_poses=self._poses(config, x), y_poses=self._poses(config, y), y_lo=lo, y_hi=hi
        )

    def _poses(self, config: Indices, body: Indices) -> FloatArray:
        """(K, 4, 4) world transforms of active or static bodies in the given configurations."""
        movable = self.active.size
        out = np.empty((len(body), 4, 4))
        moving = body < movable
        out[moving] = self.transforms[config[moving], body[moving]]
        out[~moving] = self.world.static.matrices[body[~moving] - movable]
        return out

    def _boxes(self, config: Indices, body: Indices) -> tuple[FloatArray, FloatArray]:
        """(K, 3) world boxes of active or static bodies in the given configurations."""
        movable, static = self.active.size, self.world.static
        lo, hi = np.empty((len(body), 3)), np.empty((len(body), 3))
        moving = body < movable
        lo[moving] = self.lo[config[moving], body[moving]]
        hi[moving] = self.hi[config[moving], body[moving]]
        lo[~moving] = static.lo[body[~moving] - movable]
        hi[~moving] = static.hi[body[~moving] - movable]
        return lo, hi

    def _run(
        self,
        objects: list[fcl.CollisionObject],
        config: Indices,
        x: Indices,
        y: Indices,
        *,
        first_only: bool,
    ) -> Indices:
        """Collide the pairs (config[k], x[k], y[k]) of configuration config, objects x and y,
        in order of configuration (given order within one). Objects below ``active.size`` are
        posed for the configuration first, each once; the rest are static. ``first_only`` stops
        a configuration at its first hit. Returns the positions k that collide."""
        if len(config) == 0:
            return config[:0]
        order = np.argsort(config, kind="stable")
        x, y, config = x[order], y[order], config[order]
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
        hits: list[int] = []
        positions = order.tolist()
        if movable == 1:
            # One rigid body against static obstacles: the tightest loop (the common case).
            first, last = objects[0], -1
            for k, i, ka, b in zip(
                positions, config.tolist(), kx.tolist(), y.tolist(), strict=True
            ):
                if i == dead:
                    continue
                if ka != last:
                    first.setQuatRotation(quaternions[ka])
                    first.setTranslation(translations[ka])
                    last = ka
                if collide(first, objects[b], request, result):
                    result.contacts.clear()
                    hits.append(k)
                    if first_only:
                        dead = i
            return np.array(hits, np.intp)
        stamp = [-1] * movable
        for k, i, a, b, ka, kb in zip(
            positions,
            config.tolist(),
            x.tolist(),
            y.tolist(),
            kx.tolist(),
            ky.tolist(),
            strict=True,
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
                hits.append(k)
                if first_only:
                    dead = i
        return np.array(hits, np.intp)
