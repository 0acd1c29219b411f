"""The straight-line local planner: is the motion between two configurations valid?

Metric and interpolation, per component of a robot's configuration (as OMPL's compound
spaces): base positions move on a straight line (Euclidean distance), base rotations by the
shortest way (angle of the relative rotation; slerp for volumetric bases, the wrapped angle
difference for planar ones), joint values linearly (Euclidean distance). An edge is split into
n equal steps, n being the largest over the components of ceil(distance / (resolution x the
component's maximum extent)): the diagonal of the position bounds, pi for a rotation, the
diagonal of the joint ranges. ``resolution`` defaults to OMPL's 1 %. The n + 1 points, both
ends included, are checked; an edge is invalid at its first invalid point. Moving obstacles
stand at rest.

Early exit: the points are checked in rounds, each round the next points along every edge
still open (valid so far), batched across edges, and an edge stops at its first invalid
point. In order along the edge is the fewest checks that still give the exact first invalid
point (every point before it has to be checked anyway; bisection order finds an invalid edge
sooner but must then go back for them). While fewer edges than ``POINTS_PER_ROUND`` are open,
each checks several points ahead in a round, keeping batches large at the cost of a few
points checked past a first invalid one.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from vizmo.collision.boxes import BoolArray
from vizmo.collision.containment import ranges
from vizmo.collision.validity import check_batch
from vizmo.collision.world import CollisionWorld, Configs
from vizmo.kinematics.rotations import (
    euler_to_quaternion,
    quaternion_angle,
    quaternion_slerp,
    quaternion_to_euler,
)
from vizmo.model.arrays import FloatArray, IntArray
from vizmo.model.dofs import DofLayout, dof_groups, dof_layout

RESOLUTION = 0.01
POINTS_PER_BATCH = 65_536
"""Points interpolated and checked in one call: bounds the memory of a round."""
POINTS_PER_ROUND = 4096
"""The fewest points a round checks while edges are open (see the module's docstring)."""


def wrap_angle(angle: np.ndarray) -> FloatArray:
    """Angles in [-pi, pi)."""
    return np.asarray((np.asarray(angle) + np.pi) % (2 * np.pi) - np.pi)


@dataclass(frozen=True)
class _Components:
    """A layout's columns grouped as the metric sees them."""

    positions: list[list[int]]
    rotations: list[list[int]]
    joints: list[int]

    @classmethod
    def of(cls, layout: DofLayout) -> _Components:
        groups = dof_groups(layout)
        return cls(list(groups.positions.values()), list(groups.rotations.values()), groups.joints)


def interpolate(
    layout: DofLayout, start: np.ndarray, goal: np.ndarray, t: npt.ArrayLike
) -> FloatArray:
    """Configurations (..., D) a fraction ``t`` (...) of the way from ``start`` to ``goal``."""
    a, b = np.asarray(start, np.float64), np.asarray(goal, np.float64)
    s = np.asarray(t, np.float64)[..., None]
    out = a + s * (b - a)
    for columns in _Components.of(layout).rotations:
        if len(columns) == 1:
            c = columns[0]
            out[..., c] = wrap_angle(a[..., c] + s[..., 0] * wrap_angle(b[..., c] - a[..., c]))
        else:
            q = quaternion_slerp(
                euler_to_quaternion(a[..., columns]),
                euler_to_quaternion(b[..., columns]),
                s[..., 0],
            )
            out[..., columns] = quaternion_to_euler(q)
    return out


def _position_extent(lower: np.ndarray, upper: np.ndarray, scene: FloatArray | None) -> float:
    """The diagonal of the position bounds; without a boundary, of the static obstacles' box."""
    span = upper - lower
    if np.all(np.isfinite(span)):
        return float(np.linalg.norm(span))
    if scene is None:
        raise ValueError("no boundary and no obstacles: the positions have no extent")
    return float(np.linalg.norm(scene[1, : len(span)] - scene[0, : len(span)]))


def segment_counts(
    world: CollisionWorld, starts: Configs, goals: Configs, resolution: float = RESOLUTION
) -> IntArray:
    """(E,) the number of steps each edge is split into (at least 1)."""
    counts: IntArray | None = None
    bounds = world.scene_bounds()
    for k in starts:
        layout = dof_layout(world.environment.robots[k], world.environment.boundary)
        a = np.atleast_2d(np.asarray(starts[k], np.float64))
        b = np.atleast_2d(np.asarray(goals[k], np.float64))
        lower, upper = np.array(layout.lower), np.array(layout.upper)
        parts = _Components.of(layout)
        ratios = []
        for columns in parts.positions:
            extent = _position_extent(lower[columns], upper[columns], bounds)
            ratios.append(np.linalg.norm(b[:, columns] - a[:, columns], axis=1) / extent)
        for columns in parts.rotations:
            if len(columns) == 1:
                angle = np.abs(wrap_angle(b[:, columns[0]] - a[:, columns[0]]))
            else:
                qa, qb = euler_to_quaternion(a[:, columns]), euler_to_quaternion(b[:, columns])
                angle = quaternion_angle(qa, qb)
            ratios.append(angle / np.pi)
        extent = float(np.linalg.norm(upper[parts.joints] - lower[parts.joints]))
        if parts.joints and extent > 0:
            ratios.append(np.linalg.norm(b[:, parts.joints] - a[:, parts.joints], axis=1) / extent)
        steps = np.ones(len(a), np.int64)
        for ratio in ratios:
            steps = np.maximum(steps, np.ceil(ratio / resolution - 1e-9).astype(np.int64))
        counts = steps if counts is None else np.maximum(counts, steps)
    return counts if counts is not None else np.ones(1, np.int64)


@dataclass(frozen=True)
class EdgeValidity:
    valid: BoolArray
    """(E,) whether each edge is valid at every checked point."""
    steps: IntArray
    """(E,) how many equal steps each edge was split into (steps + 1 points checked)."""
    first_invalid: FloatArray
    """(E,) the interpolation parameter in [0, 1] of the first invalid point; NaN if valid."""
    configs: dict[int, FloatArray]
    """Robot index -> (E, D) the first invalid configuration; NaN rows where valid."""


@dataclass(frozen=True)
class EdgeCheck:
    valid: bool
    steps: int
    first_invalid: float | None
    configs: dict[int, FloatArray] | None
    """The first invalid configuration of each robot, None when the edge is valid."""


def check_edge(
    world: CollisionWorld, start: Configs, goal: Configs, resolution: float = RESOLUTION
) -> EdgeCheck:
    """One straight-line edge between two configurations of each given robot."""
    result = check_edges(world, start, goal, resolution)
    if result.valid[0]:
        return EdgeCheck(True, int(result.steps[0]), None, None)
    configs = {k: q[0] for k, q in result.configs.items()}
    return EdgeCheck(False, int(result.steps[0]), float(result.first_invalid[0]), configs)


def check_edges(
    world: CollisionWorld, starts: Configs, goals: Configs, resolution: float = RESOLUTION
) -> EdgeValidity:
    """E straight-line edges at once: ``starts`` and ``goals`` map robot index -> (E, D)."""
    if set(starts) != set(goals):
        raise ValueError("starts and goals must give the same robots")
    a = {k: np.atleast_2d(np.asarray(q, np.float64)) for k, q in starts.items()}
    b = {k: np.atleast_2d(np.asarray(q, np.float64)) for k, q in goals.items()}
    layouts = {k: dof_layout(world.environment.robots[k], world.environment.boundary) for k in a}
    steps = segment_counts(world, a, b, resolution)
    first = np.full(len(steps), np.nan)
    checked = np.zeros(len(steps), np.int64)  # points checked: all valid while the edge is open
    open_edges = np.arange(len(steps))
    while len(open_edges):
        ahead = max(1, POINTS_PER_ROUND // len(open_edges))
        counts = np.minimum(ahead, steps[open_edges] + 1 - checked[open_edges])
        owner, k = ranges(checked[open_edges], counts)
        edge = open_edges[owner]
        bad = np.zeros(len(edge), dtype=bool)
        for start in range(0, len(edge), POINTS_PER_BATCH):
            part = edge[start : start + POINTS_PER_BATCH]
            t = k[start : start + POINTS_PER_BATCH] / steps[part]
            configs = {r: interpolate(layouts[r], a[r][part], b[r][part], t) for r in a}
            bad[start : start + len(part)] = ~check_batch(world, configs, names=False).valid
        # Within an edge the points run in order, so its first bad one is its first invalid.
        hit, at = np.unique(edge[bad], return_index=True)
        first[hit] = k[bad][at] / steps[hit]
        checked[open_edges] += counts
        open_edges = open_edges[
            np.isnan(first[open_edges]) & (checked[open_edges] <= steps[open_edges])
        ]
    valid = np.isnan(first)
    out: dict[int, FloatArray] = {}
    for r, start_r in a.items():
        out[r] = np.full(start_r.shape, np.nan)
        out[r][~valid] = interpolate(layouts[r], start_r[~valid], b[r][~valid], first[~valid])
    return EdgeValidity(valid, steps, first, out)
