"""Axis-aligned boxes and boundary tests over batches of poses, the numpy side of the checks.

Boxes cull: two bodies whose world boxes are apart cannot touch, so fcl is not asked.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from vizmo.model.arrays import FloatArray
from vizmo.model.environment import Boundary, BoundaryShape

BoolArray = npt.NDArray[np.bool_]

BOUNDARY_TOLERANCE = 1e-9
"""How far (in length units) a vertex may stray outside the boundary and still count as in,
so that rounding in the transforms does not reject a body that touches the boundary."""


def world_boxes(
    transforms: np.ndarray, center: np.ndarray, half: np.ndarray, margin: float
) -> tuple[FloatArray, FloatArray]:
    """(lo, hi) world boxes (..., 3) around local boxes (center, half: (..., 3)) posed by
    (..., 4, 4) transforms, grown by ``margin``."""
    rotation = transforms[..., :3, :3]
    world_center = np.einsum("...ij,...j->...i", rotation, center) + transforms[..., :3, 3]
    world_half = np.einsum("...ij,...j->...i", np.abs(rotation), half) + margin
    return world_center - world_half, world_center + world_half


def _all3(a: np.ndarray) -> BoolArray:
    """``a.all(axis=-1)`` for a last axis of 3, without numpy's slow tiny-axis reduction."""
    return np.asarray(a[..., 0] & a[..., 1] & a[..., 2])


def boxes_overlap(lo1: np.ndarray, hi1: np.ndarray, lo2: np.ndarray, hi2: np.ndarray) -> BoolArray:
    """Whether boxes overlap or touch, broadcast over leading axes. One axis at a time: numpy
    broadcasts far faster over the leading axes than with a trailing axis of 3."""
    out = (lo1[..., 0] <= hi2[..., 0]) & (lo2[..., 0] <= hi1[..., 0])
    for axis in (1, 2):
        out &= (lo1[..., axis] <= hi2[..., axis]) & (lo2[..., axis] <= hi1[..., axis])
    return np.asarray(out)


@dataclass(frozen=True)
class OccupancyGrid:
    """A regular grid over fixed boxes, with the cells any box reaches counted in a summed-volume
    table, so that "may this box meet one of them" costs the same for 1 box or 10,000.

    Conservative by construction: a point shared by a query box and a fixed box lies in a cell
    of both index ranges (rounding is monotone), so a real overlap is never missed.
    """

    origin: FloatArray
    cell: FloatArray
    shape: npt.NDArray[np.intp]
    marked: BoolArray
    """(nx, ny, nz) the cells some box reaches."""
    sums: npt.NDArray[np.int64]
    """(nx+1, ny+1, nz+1) prefix sums of the marked cells."""

    @classmethod
    def build(cls, lo: np.ndarray, hi: np.ndarray, cells: int = 64) -> OccupancyGrid:
        origin, top = lo.min(axis=0), hi.max(axis=0)
        extent = top - origin
        side = float(extent.max()) / cells if extent.max() > 0 else 1.0
        shape = np.maximum(1, np.ceil(extent / side)).astype(np.intp)
        marked = np.zeros(tuple(shape), dtype=bool)
        grid = cls(origin, np.full(3, side), shape, marked, np.zeros(tuple(shape + 1), np.int64))
        first, last = grid.cell_range(lo, hi)
        for (x0, y0, z0), (x1, y1, z1) in zip(first.tolist(), last.tolist(), strict=True):
            marked[x0 : x1 + 1, y0 : y1 + 1, z0 : z1 + 1] = True
        grid.sums[1:, 1:, 1:] = marked.cumsum(0).cumsum(1).cumsum(2)
        return grid

    def cell_index(self, points: np.ndarray) -> npt.NDArray[np.intp]:
        """The cell index (..., 3) of points, clipped to the grid (monotone along each axis)."""
        cell = np.floor((points - self.origin) / self.cell)
        index: npt.NDArray[np.intp] = np.clip(cell, 0, self.shape - 1).astype(np.intp)
        return index

    def cell_range(
        self, lo: np.ndarray, hi: np.ndarray
    ) -> tuple[npt.NDArray[np.intp], npt.NDArray[np.intp]]:
        """First and last cell index (..., 3) that boxes reach, clipped to the grid."""
        return self.cell_index(lo), self.cell_index(hi)

    def occupied(self, points: np.ndarray) -> BoolArray:
        """(...) whether points (..., 3) lie in a marked cell (so may lie in a fixed box)."""
        inside = _all3((points >= self.origin) & (points <= self.origin + self.cell * self.shape))
        x, y, z = np.moveaxis(self.cell_index(points), -1, 0)
        return np.asarray(inside & self.marked[x, y, z])

    def may_overlap(self, lo: np.ndarray, hi: np.ndarray) -> BoolArray:
        """(...) whether boxes (..., 3) reach a marked cell (so may overlap a fixed box)."""
        inside = _all3((hi >= self.origin) & (lo <= self.origin + self.cell * self.shape))
        first, last = self.cell_range(lo, hi)
        # Corners of the cell range as flat indices into the prefix sums.
        stride = np.array([self.sums.shape[1] * self.sums.shape[2], self.sums.shape[2], 1])
        low, high = first * stride, (last + 1) * stride
        x0, y0, z0 = np.moveaxis(low, -1, 0)
        x1, y1, z1 = np.moveaxis(high, -1, 0)
        s = self.sums.ravel()
        count = (
            s[x1 + y1 + z1]
            - s[x0 + y1 + z1]
            - s[x1 + y0 + z1]
            - s[x1 + y1 + z0]
            + s[x0 + y0 + z1]
            + s[x0 + y1 + z0]
            + s[x1 + y0 + z0]
            - s[x0 + y0 + z0]
        )
        return np.asarray(inside & (count > 0))


def overlapping_pairs(
    lo: np.ndarray, hi: np.ndarray, others_lo: np.ndarray, others_hi: np.ndarray
) -> tuple[npt.NDArray[np.intp], npt.NDArray[np.intp], npt.NDArray[np.intp]]:
    """(i, a, s) of every box ``[i, a]`` of (N, A, 3) that overlaps box ``s`` of (S, 3), sorted
    by i then a then s, computed in slices of N that keep the (slice, A, S) intermediate near a
    million entries."""
    n, a = lo.shape[:2]
    found: list[tuple[npt.NDArray[np.intp], ...]] = []
    step = max(1, 1_000_000 // max(1, a * len(others_lo)))
    for start in range(0, n, step):
        part = slice(start, start + step)
        hit = boxes_overlap(lo[part, :, None], hi[part, :, None], others_lo, others_hi)
        i, g, s = np.nonzero(hit)
        found.append((i + start, g, s))
    if not found:
        empty = np.zeros(0, np.intp)
        return empty, empty, empty
    return (
        np.concatenate([f[0] for f in found]),
        np.concatenate([f[1] for f in found]),
        np.concatenate([f[2] for f in found]),
    )


def boxes_inside_boundary(boundary: Boundary, lo: np.ndarray, hi: np.ndarray) -> BoolArray:
    """Whether boxes (..., 3) lie wholly inside the boundary: a quick sufficient test before
    :func:`inside_boundary` looks at vertices."""
    inside = np.ones(lo.shape[:-1], dtype=bool)
    if boundary.shape is BoundaryShape.BOX:
        for axis, (low, high) in enumerate(boundary.ranges):
            inside &= (lo[..., axis] >= low) & (hi[..., axis] <= high)
        return inside
    farthest = np.zeros(lo.shape[:-1])
    for axis, c in enumerate(boundary.center):
        farthest += np.maximum(np.abs(lo[..., axis] - c), np.abs(hi[..., axis] - c)) ** 2
    return np.asarray(farthest <= boundary.radius**2)


def inside_boundary(boundary: Boundary, points: np.ndarray) -> BoolArray:
    """Whether all points (..., P, 3) are inside the boundary (a 2D boundary looks at x and y
    only), within :data:`BOUNDARY_TOLERANCE`."""
    tolerance = BOUNDARY_TOLERANCE
    if boundary.shape is BoundaryShape.BOX:
        inside = np.ones(points.shape[:-1], dtype=bool)
        for axis, (low, high) in enumerate(boundary.ranges):
            p = points[..., axis]
            inside &= (p >= low - tolerance) & (p <= high + tolerance)
        return np.asarray(inside.all(axis=-1))
    squared = np.zeros(points.shape[:-1])
    for axis, c in enumerate(boundary.center):
        squared += (points[..., axis] - c) ** 2
    return np.asarray((np.sqrt(squared) <= boundary.radius + tolerance).all(axis=-1))
