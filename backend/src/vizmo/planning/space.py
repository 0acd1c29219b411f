"""The OMPL state space of an environment's robots, and conversions between its states and our
configuration vectors.

Each robot contributes one component per free base and one for its joints, in configuration
order: a volumetric rotational base is an SE(3) space, a planar rotational base an SE(2) space,
a translational base a real vector space of its 2 or 3 coordinates, and the joints a real
vector space bounded by their limits. One component is the space itself; several are the
subspaces of a compound space (weight 1 each).

Everything goes through *reals*: a state's values in OMPL's order (``getValueAddressAtIndex``),
``x y z qx qy qz qw`` for SE(3), ``x y yaw`` for SE(2), the coordinates for a real vector.
Between reals and configurations, and for our local planner's steps and interpolation, the
work is vectorized over rows; between reals and an OMPL state it is one call per value, which
is what a per-state callback costs anyway.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from enum import StrEnum
from typing import Any

import numpy as np
import numpy.typing as npt
from ompl import base as ob

from vizmo.collision.local_planner import wrap_angle
from vizmo.kinematics.rotations import euler_to_quaternion, quaternion_slerp, quaternion_to_euler
from vizmo.model.arrays import FloatArray, IntArray
from vizmo.model.dofs import DofKind, DofLayout, dof_groups, robot_layouts
from vizmo.model.environment import Environment

State = Any
"""An OMPL state (the bindings' types are not annotated)."""


class ComponentKind(StrEnum):
    SE3 = "se3"
    SE2 = "se2"
    REAL_VECTOR = "real_vector"


_REALS = {ComponentKind.SE3: 7, ComponentKind.SE2: 3}


@dataclass(frozen=True)
class Component:
    """One subspace: which configuration columns of which robot it holds, and the bounds of
    its real-vector part (the base position, or the joint values)."""

    robot: int
    kind: ComponentKind
    columns: tuple[int, ...]
    """SE(3): x y z rx ry rz; SE(2): x y rz; real vector: its coordinates."""
    lower: tuple[float, ...]
    upper: tuple[float, ...]
    offset: int
    """Where the component's values start in the reals."""
    extent: float
    """What our local planner divides the real-vector part's distances by: the diagonal of
    its bounds (of the scene's box for a base the environment leaves unbounded)."""

    @property
    def size(self) -> int:
        """How many reals the component's values take."""
        return _REALS.get(self.kind, len(self.columns))

    @property
    def reals(self) -> slice:
        return slice(self.offset, self.offset + self.size)

    @property
    def vector(self) -> slice:
        """The reals of the real-vector part (position or joints)."""
        return slice(self.offset, self.offset + len(self.lower))

    def ompl_space(self) -> Any:
        """A new OMPL state space for this component."""
        dimension = len(self.lower)
        if self.kind is ComponentKind.SE3:
            space = ob.SE3StateSpace()
        elif self.kind is ComponentKind.SE2:
            space = ob.SE2StateSpace()
        else:
            space = ob.RealVectorStateSpace(dimension)
        bounds = ob.RealVectorBounds(dimension)
        for i, (lo, hi) in enumerate(zip(self.lower, self.upper, strict=True)):
            bounds.setLow(i, lo)
            bounds.setHigh(i, hi)
        space.setBounds(bounds)
        return space


class SpaceError(ValueError):
    """The robots cannot be planned for: a bound is missing or empty, or nothing moves."""


def _groups(layout: DofLayout) -> list[tuple[ComponentKind, list[int], list[int]]]:
    """(kind, bounded columns, rotation columns) of each component of one robot."""
    found = dof_groups(layout)
    groups = []
    for body, columns in found.positions.items():
        turns = found.rotations.get(body, [])
        kind = {3: ComponentKind.SE3, 1: ComponentKind.SE2}.get(
            len(turns), ComponentKind.REAL_VECTOR
        )
        groups.append((kind, columns, turns))
    if found.joints:
        groups.append((ComponentKind.REAL_VECTOR, found.joints, []))
    return groups


def _components(layouts: Sequence[DofLayout], scene: FloatArray | None) -> list[Component]:
    """The components of every robot, their bounds finite: an unbounded base coordinate takes
    the bound of the ``scene`` box (2, 3)."""
    out: list[Component] = []
    offset = 0
    for robot, layout in enumerate(layouts):
        for kind, bounded, turns in _groups(layout):
            dofs = [layout.dofs[c] for c in bounded]
            lower = np.array([d.lower for d in dofs])
            upper = np.array([d.upper for d in dofs])
            is_position = dofs[0].kind is DofKind.POSITION
            extent = float(np.linalg.norm(upper - lower))
            if is_position and scene is not None and not np.all(np.isfinite(upper - lower)):
                n = len(dofs)
                extent = float(np.linalg.norm(scene[1, :n] - scene[0, :n]))
                lower = np.where(np.isfinite(lower), lower, scene[0, :n])
                upper = np.where(np.isfinite(upper), upper, scene[1, :n])
            for dof, lo, hi in zip(dofs, lower.tolist(), upper.tolist(), strict=True):
                if not (math.isfinite(lo) and math.isfinite(hi)):
                    raise SpaceError(f"robot {robot}: {dof.name} has no finite bounds")
                if lo >= hi:
                    raise SpaceError(f"robot {robot}: {dof.name} has an empty range [{lo}, {hi}]")
            component = Component(
                robot=robot,
                kind=kind,
                columns=tuple(bounded + turns),
                lower=tuple(lower.tolist()),
                upper=tuple(upper.tolist()),
                offset=offset,
                extent=extent,
            )
            out.append(component)
            offset += component.size
    return out


def _wxyz(reals: FloatArray, component: Component) -> FloatArray:
    """(N, 4) the (w, x, y, z) quaternions of an SE(3) component's rows."""
    o = component.offset
    return np.concatenate([reals[:, o + 6 : o + 7], reals[:, o + 3 : o + 6]], axis=1)


class PlanningSpace:
    """The OMPL space of all robots of an environment, with conversions both ways.

    ``scene`` (2, 3), the box of the static obstacles, bounds base positions that the
    environment leaves unbounded (no boundary, or a 2D boundary for a volumetric base), as
    our local planner does (:mod:`vizmo.collision.local_planner`).
    """

    def __init__(self, environment: Environment, scene: FloatArray | None = None) -> None:
        self.layouts = robot_layouts(environment)
        self.components = _components(self.layouts, scene)
        if not self.components:
            raise SpaceError("no robot has degrees of freedom")
        self.real_count = sum(c.size for c in self.components)
        if len(self.components) == 1:
            self.space = self.components[0].ompl_space()
        else:
            self.space = ob.CompoundStateSpace()
            for component in self.components:
                self.space.addSubspace(component.ompl_space(), 1.0)
            self.space.lock()
            # KPIECE and its kin need a projection, which a compound space lacks: the first
            # component's (a base's position, or the joints).
            self.space.registerDefaultProjection(ob.SubspaceProjectionEvaluator(self.space, 0))
        self.space.setup()  # copyFromReals needs the value locations that setup computes

    @property
    def robots(self) -> list[int]:
        return list(range(len(self.layouts)))

    def to_reals(self, configs: Mapping[int, npt.ArrayLike]) -> FloatArray:
        """(N, R) reals of configurations: robot index -> (N, D) or (D,), for every robot.
        Planar angles are wrapped to [-pi, pi), as OMPL's SO(2) holds them."""
        rows = {r: np.atleast_2d(np.asarray(configs[r], np.float64)) for r in self.robots}
        out = np.empty((len(rows[0]), self.real_count))
        for c in self.components:
            q = rows[c.robot][:, list(c.columns)]
            if c.kind is ComponentKind.SE3:
                w_xyz = euler_to_quaternion(q[:, 3:6])
                out[:, c.offset : c.offset + 3] = q[:, :3]
                out[:, c.offset + 3 : c.offset + 6] = w_xyz[:, 1:]
                out[:, c.offset + 6] = w_xyz[:, 0]
            elif c.kind is ComponentKind.SE2:
                out[:, c.offset : c.offset + 2] = q[:, :2]
                out[:, c.offset + 2] = wrap_angle(q[:, 2])
            else:
                out[:, c.reals] = q
        return out

    def to_configs(self, reals: npt.ArrayLike) -> dict[int, FloatArray]:
        """Robot index -> (N, D) configurations of (N, R) reals (Euler angles from SE(3)
        quaternions with ry in [-pi/2, pi/2])."""
        values = np.atleast_2d(np.asarray(reals, np.float64))
        out = {r: np.zeros((len(values), self.layouts[r].size)) for r in self.robots}
        for c in self.components:
            columns = list(c.columns)
            if c.kind is ComponentKind.SE3:
                out[c.robot][:, columns[:3]] = values[:, c.vector]
                out[c.robot][:, columns[3:]] = quaternion_to_euler(_wxyz(values, c))
            else:
                out[c.robot][:, columns] = values[:, c.reals]
        return out

    def steps(self, a: FloatArray, b: FloatArray, resolution: float) -> IntArray:
        """(K,) how many equal steps our local planner splits each motion from the rows of
        (K, R) reals ``a`` to those of ``b`` into: at least 1, and each component's distance
        over its extent (an angle over pi) at most ``resolution`` per step."""
        steps = np.ones(len(a), np.int64)
        for c in self.components:
            ratios = [np.linalg.norm(b[:, c.vector] - a[:, c.vector], axis=1) / c.extent]
            if c.kind is ComponentKind.SE3:
                dot = np.abs(np.sum(_wxyz(a, c) * _wxyz(b, c), axis=1))
                ratios.append(2.0 * np.arccos(np.clip(dot, 0.0, 1.0)) / np.pi)
            elif c.kind is ComponentKind.SE2:
                yaw = c.offset + 2
                ratios.append(np.abs(wrap_angle(b[:, yaw] - a[:, yaw])) / np.pi)
            for ratio in ratios:
                steps = np.maximum(steps, np.ceil(ratio / resolution - 1e-9).astype(np.int64))
        return steps

    def interpolate(self, a: FloatArray, b: FloatArray, t: npt.ArrayLike) -> FloatArray:
        """(K, R) reals a fraction ``t`` (K,) of the way from the rows of ``a`` to those of
        ``b``, as our local planner moves: vectors on straight lines, SE(3) rotations by
        slerp, SE(2) yaws the shortest way."""
        s = np.asarray(t, np.float64)
        out = a + s[:, None] * (b - a)
        for c in self.components:
            if c.kind is ComponentKind.SE3:
                q = quaternion_slerp(_wxyz(a, c), _wxyz(b, c), s)
                out[:, c.offset + 3 : c.offset + 6] = q[:, 1:]
                out[:, c.offset + 6] = q[:, 0]
            elif c.kind is ComponentKind.SE2:
                yaw = c.offset + 2
                out[:, yaw] = wrap_angle(a[:, yaw] + s * wrap_angle(b[:, yaw] - a[:, yaw]))
        return out

    def sample_uniform(self, rng: np.random.Generator, count: int) -> FloatArray:
        """(count, R) reals drawn uniformly: vectors in their bounds, SE(3) rotations uniform
        over SO(3) (Shoemake's method, as OMPL's), SE(2) yaws in [-pi, pi)."""
        out = np.empty((count, self.real_count))
        for c in self.components:
            lower, upper = np.array(c.lower), np.array(c.upper)
            out[:, c.vector] = lower + rng.random((count, len(lower))) * (upper - lower)
            if c.kind is ComponentKind.SE3:
                u = rng.random((count, 3))
                r1, r2 = np.sqrt(1.0 - u[:, 0]), np.sqrt(u[:, 0])
                t1, t2 = 2 * np.pi * u[:, 1], 2 * np.pi * u[:, 2]
                quaternion = [r1 * np.sin(t1), r1 * np.cos(t1), r2 * np.sin(t2), r2 * np.cos(t2)]
                out[:, c.offset + 3 : c.offset + 7] = np.stack(quaternion, axis=1)
            elif c.kind is ComponentKind.SE2:
                out[:, c.offset + 2] = rng.uniform(-np.pi, np.pi, count)
        return out

    def read(self, state: State) -> FloatArray:
        """(R,) the reals of one OMPL state."""
        value = self.space.getValueAddressAtIndex
        return np.array([value(state, i) for i in range(self.real_count)])

    def write(self, state: State, reals: npt.ArrayLike) -> None:
        """Set one OMPL state from its (R,) reals."""
        self.space.copyFromReals(state, np.asarray(reals, np.float64).tolist())

    def state_configs(self, state: State) -> dict[int, FloatArray]:
        """Robot index -> (D,) configuration of one OMPL state."""
        return {r: q[0] for r, q in self.to_configs(self.read(state)).items()}

    def new_states(self, reals: npt.ArrayLike) -> list[State]:
        """New OMPL states holding the rows of (N, R) reals. Python owns them: dropping one
        deletes it (the bindings' ``freeState`` on it would free it twice, so never call it;
        the deletion leaks the sub-states of a compound state, a few bytes each)."""
        rows = np.atleast_2d(np.asarray(reals, np.float64))
        states = [self.space.allocState() for _ in range(len(rows))]
        for state, row in zip(states, rows, strict=True):
            self.write(state, row)
        return states
