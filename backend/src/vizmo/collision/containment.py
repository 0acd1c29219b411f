"""Containment: a body wholly inside another touches none of its triangles, so fcl, which sees
meshes as surfaces, finds them apart. A body that fcl finds apart from a closed body overlaps
it exactly when one of its connected components lies inside it, and then all of that
component does (a component partly inside would cross the surface, which fcl finds): so one
vertex per component is tested.

Closed rule: a mesh has an inside when it is watertight, every edge shared by exactly two
triangles once duplicate vertices are merged (trimesh's ``is_watertight``), decided once per
mesh. Open meshes have no inside: nothing is ever found inside them.

Inside rule: a ray from the point up the z axis crosses the surface. With consistently wound
triangles the point is inside when the crossings, counted +1 or -1 by the way the triangle
faces, sum to nonzero (the winding number: overlapping closed parts of one mesh make their
union, a cavity wound the other way is outside); otherwise when their number is odd. A point
on the surface may go either way: fcl reports that touching anyway.

Rays through edges and vertices: the point is moved by an infinitesimal (e, e^2) in x and y
(simulation of simplicity), and each edge's side test is computed once, from its vertices in
index order, for both triangles that share it, so a ray through an edge or a vertex crosses
the surface there exactly once.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import scipy.sparse
import scipy.sparse.csgraph
import trimesh

from vizmo.collision.boxes import BoolArray
from vizmo.model.arrays import FloatArray

Indices = npt.NDArray[np.intp]

POINTS_PER_QUERY = 4096
"""Points tested against a solid at once: bounds the (point, triangle) pairs held."""


def merged(vertices: np.ndarray, faces: np.ndarray) -> trimesh.Trimesh:
    """The mesh with duplicate vertices merged, so that edges and components are shared."""
    return trimesh.Trimesh(np.asarray(vertices, np.float64), np.asarray(faces), process=True)


@dataclass(frozen=True)
class Components:
    """The connected components of a mesh's triangles: one vertex of each, and the volume each
    encloses (0 unless the mesh is closed and consistently wound, when the signed volumes of
    its triangles sum to it). A component fits inside a body only if its volume is not larger
    than the body's box, which culls most pairs before any point is tested."""

    points: FloatArray
    """(C, 3)"""
    volumes: FloatArray
    """(C,)"""

    @classmethod
    def of(cls, mesh: trimesh.Trimesh, measured: bool) -> Components:
        faces = np.asarray(mesh.faces, np.intp)
        if len(faces) == 0:
            return cls(np.zeros((0, 3)), np.zeros(0))
        links = np.concatenate([faces[:, :2], faces[:, 1:]])
        size = len(mesh.vertices)
        graph = scipy.sparse.coo_matrix(
            (np.ones(len(links)), (links[:, 0], links[:, 1])), shape=(size, size)
        )
        _, labels = scipy.sparse.csgraph.connected_components(graph, directed=False)
        used = np.unique(faces)
        names, first = np.unique(labels[used], return_index=True)
        volumes = np.zeros(len(names))
        if measured:
            corners = np.asarray(mesh.vertices, np.float64)[faces]
            signed = np.einsum("ki,ki->k", corners[:, 0], np.cross(corners[:, 1], corners[:, 2]))
            component = np.searchsorted(names, labels[faces[:, 0]])
            volumes = np.abs(np.bincount(component, signed, len(names))) / 6
        return cls(np.asarray(mesh.vertices[used[first]], np.float64), volumes)


def ranges(starts: np.ndarray, counts: np.ndarray) -> tuple[Indices, Indices]:
    """(owner, index) of every element of the ranges ``[starts[k], starts[k] + counts[k])``,
    in order: ``owner`` is the k each element comes from."""
    owner = np.repeat(np.arange(len(counts)), counts)
    shift = np.asarray(starts) - (np.cumsum(counts) - counts)
    return owner, np.arange(len(owner)) + np.repeat(shift, counts)


@dataclass(frozen=True)
class _Grid:
    """A grid over an xy box; ``index`` is monotone in x and y, so a point inside a triangle's
    xy box falls in a cell that the box reaches."""

    origin: FloatArray
    scale: FloatArray
    cells: Indices

    @classmethod
    def over(cls, lo: np.ndarray, hi: np.ndarray, triangles: int) -> _Grid:
        side = int(np.clip(np.ceil(np.sqrt(triangles)), 1, 256))
        cells = np.array([side, side], np.intp)
        span = np.where(hi > lo, hi - lo, 1.0)
        return cls(np.asarray(lo, np.float64), cells / span, cells)

    def index(self, xy: np.ndarray) -> Indices:
        """(..., 2) cell of each point, clipped to the grid."""
        cell = np.floor((xy - self.origin) * self.scale).astype(np.intp)
        return np.asarray(np.clip(cell, 0, self.cells - 1))

    def flat(self, index: np.ndarray) -> Indices:
        return np.asarray(index[..., 0] * self.cells[1] + index[..., 1])


def _tie(tail: np.ndarray, head: np.ndarray) -> FloatArray:
    """Side (+1 left, -1 right) of a point on the line tail->head once moved by (e, e^2): the
    sign of e (tail.y - head.y) + e^2 (head.x - tail.x)."""
    dy = np.sign(tail[..., 1] - head[..., 1])
    return np.asarray(np.where(dy != 0, dy, np.sign(head[..., 0] - tail[..., 0])))


@dataclass(frozen=True)
class Solid:
    """The inside of a closed mesh, for points in the mesh's frame. Edge j of a triangle runs
    from corner j to corner j + 1; its side test is computed from ``tail`` to ``head`` (lower
    vertex index first), then multiplied by ``flip``. Triangles are binned by their xy box."""

    lo: FloatArray
    hi: FloatArray
    tail: FloatArray
    """(F, 3, 2) xy of each edge's lower-index vertex."""
    head: FloatArray
    """(F, 3, 2) xy of its higher-index vertex."""
    flip: FloatArray
    """(F, 3) +1 where the edge runs from the lower to the higher index, else -1."""
    tie: FloatArray
    """(F, 3) the side of a point on the edge's line, by the perturbation, times ``flip``."""
    opposite_z: FloatArray
    """(F, 3) z of the corner opposite each edge, whose barycentric weight is the edge's test."""
    winding: bool
    """Consistently wound: the nonzero winding rule; else even-odd."""
    grid: _Grid
    starts: Indices
    """(cells + 1,) where each cell's triangles start in ``triangles``."""
    triangles: Indices

    @classmethod
    def of(cls, mesh: trimesh.Trimesh) -> Solid | None:
        """The solid of a merged mesh, or None when it is not closed."""
        if len(mesh.faces) == 0 or not mesh.is_watertight:
            return None
        faces = np.asarray(mesh.faces, np.intp)
        vertices = np.asarray(mesh.vertices, np.float64)
        ahead = np.roll(faces, -1, axis=1)
        tail = vertices[np.minimum(faces, ahead)][..., :2]
        head = vertices[np.maximum(faces, ahead)][..., :2]
        flip = np.where(faces < ahead, 1.0, -1.0)
        corners = vertices[faces]
        lo, hi = vertices.min(axis=0), vertices.max(axis=0)
        grid = _Grid.over(lo[:2], hi[:2], len(faces))
        first = grid.index(corners[..., :2].min(axis=1))
        width = grid.index(corners[..., :2].max(axis=1)) - first + 1
        triangle, within = ranges(np.zeros(len(faces), np.intp), width[:, 0] * width[:, 1])
        cell = grid.flat(
            first[triangle] + np.c_[within // width[triangle, 1], within % width[triangle, 1]]
        )
        starts = np.zeros(int(np.prod(grid.cells)) + 1, np.intp)
        starts[1:] = np.cumsum(np.bincount(cell, minlength=len(starts) - 1))
        return cls(
            lo=lo,
            hi=hi,
            tail=tail,
            head=head,
            flip=flip,
            tie=_tie(tail, head) * flip,
            opposite_z=corners[:, [2, 0, 1], 2],
            winding=bool(mesh.is_winding_consistent),
            grid=grid,
            starts=starts,
            triangles=triangle[np.argsort(cell, kind="stable")],
        )

    def contains(self, points: np.ndarray) -> BoolArray:
        """(P,) whether points (P, 3) are inside."""
        out = np.zeros(len(points), dtype=bool)
        boxed = np.flatnonzero(np.all((points >= self.lo) & (points <= self.hi), axis=1))
        for start in range(0, len(boxed), POINTS_PER_QUERY):
            chosen = boxed[start : start + POINTS_PER_QUERY]
            out[chosen] = self._inside(points[chosen])
        return out

    def _inside(self, points: np.ndarray) -> BoolArray:
        cell = self.grid.flat(self.grid.index(points[:, :2]))
        point, at = ranges(self.starts[cell], self.starts[cell + 1] - self.starts[cell])
        triangle = self.triangles[at]
        p = points[point]
        tail = self.tail[triangle] - p[:, None, :2]
        head = self.head[triangle] - p[:, None, :2]
        test = (tail[..., 0] * head[..., 1] - tail[..., 1] * head[..., 0]) * self.flip[triangle]
        side = np.where(test != 0, np.sign(test), self.tie[triangle])
        facing = np.all(side > 0, axis=1).astype(np.int64) - np.all(side < 0, axis=1)
        # The crossing's height above the point, times twice the triangle's projected area.
        height = np.einsum("kj,kj->k", test, self.opposite_z[triangle] - p[:, 2:3])
        crossing = np.where(height * facing >= 0, facing, 0)
        if self.winding:
            return np.asarray(np.bincount(point, crossing, len(points)) != 0)
        return np.asarray(np.bincount(point, crossing != 0, len(points)) % 2 == 1)


@dataclass(frozen=True)
class Interiors:
    """For a flat list of bodies: each one's component points (body frame) and closed solid."""

    starts: Indices
    """(B + 1,) where each body's points start in ``points``."""
    points: FloatArray
    solid: Indices
    """(B,) index into ``solids``, -1 for an open mesh."""
    solids: list[Solid]

    @classmethod
    def of(cls, components: Sequence[Components], solids: Sequence[Solid | None]) -> Interiors:
        index: dict[int, int] = {}
        distinct: list[Solid] = []
        for solid in solids:
            if solid is not None and id(solid) not in index:
                index[id(solid)] = len(distinct)
                distinct.append(solid)
        starts = np.zeros(len(components) + 1, np.intp)
        starts[1:] = np.cumsum([len(c.points) for c in components])
        return cls(
            starts=starts,
            points=np.concatenate([*(c.points for c in components), np.zeros((0, 3))]),
            solid=np.array([-1 if s is None else index[id(s)] for s in solids], np.intp),
            solids=distinct,
        )

    @property
    def any_closed(self) -> bool:
        return len(self.solids) > 0

    def world_points(self, x: np.ndarray, poses: np.ndarray) -> tuple[Indices, FloatArray]:
        """(owner, points): the component points of bodies ``x`` (K,) posed by (K, 4, 4)
        ``poses``, in world frame, each with the k it belongs to."""
        first = self.starts[x]
        owner, at = ranges(first, self.starts[np.asarray(x) + 1] - first)
        pose = poses[owner]
        world = np.einsum("kij,kj->ki", pose[:, :3, :3], self.points[at]) + pose[:, :3, 3]
        return owner, world

    def inside(
        self,
        x: np.ndarray,
        y: np.ndarray,
        *,
        x_poses: np.ndarray,
        y_poses: np.ndarray,
        y_lo: np.ndarray,
        y_hi: np.ndarray,
    ) -> BoolArray:
        """(K,) whether a point of body ``x[k]``, posed by ``x_poses[k]`` ((K, 4, 4)), lies
        inside closed body ``y[k]``, posed by ``y_poses[k]`` with world box ``y_lo[k]``,
        ``y_hi[k]`` ((K, 3)). The box culls in numpy; only the points in it meet the mesh."""
        out = np.zeros(len(x), dtype=bool)
        closed = np.flatnonzero(self.solid[y] >= 0)
        owner, world = self.world_points(x[closed], x_poses[closed])
        pair = closed[owner]
        boxed = np.all((world >= y_lo[pair]) & (world <= y_hi[pair]), axis=1)
        pair, world = pair[boxed], world[boxed]
        pose = y_poses[pair]
        local = np.einsum("kji,kj->ki", pose[:, :3, :3], world - pose[:, :3, 3])
        solid = self.solid[y[pair]]
        hit = np.zeros(len(pair), dtype=bool)
        for j in np.unique(solid).tolist():
            chosen = solid == j
            hit[chosen] = self.solids[j].contains(local[chosen])
        out[pair[hit]] = True
        return out
