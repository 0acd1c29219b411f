"""What a planner run asks of our collision code: is this OMPL state valid, is this motion,
are these batches of states and edges; each configuration checked counted.

The answers are those of :func:`vizmo.collision.check_batch` (a state) and of our
straight-line local planner (a motion: every point that :meth:`PlanningSpace.steps` and
:meth:`PlanningSpace.interpolate` put after its start). Planners ask about one state or one
motion at a time, where ``check_batch`` pays about 0.5 ms per call; so single states and
motions go to a :class:`StateChecker` (the same answers, a few microseconds per state), and
only batches of :data:`BATCH_ROWS` or more to ``check_batch``.

A space of one rigid robot on a free base (SE(3), SE(2), or its position alone) takes the
checker's pose path: the state's values read straight into a pose, and a motion's points
computed one by one in Python with the same formulas as the vectorized ones, checked in order
until the first invalid one. Other spaces (several robots, a base with joints) convert
through configurations, and a motion's points are checked in order too.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from typing import Any

import numpy as np
from ompl import base as ob

from vizmo.collision import CollisionWorld, check_batch, check_edges
from vizmo.collision.boxes import BoolArray
from vizmo.collision.single import PoseCheck, StateChecker
from vizmo.model.arrays import FloatArray, IntArray
from vizmo.planning.space import Component, ComponentKind, PlanningSpace, State

BATCH_ROWS = 64
"""Batches of at least this many states go to ``check_batch`` in one call (about as fast per
state as the checker, and no Python per state)."""

_TOLERANCE = 1e-9
"""As :meth:`PlanningSpace.steps`: a ratio this close above a whole number of steps is not
one more step."""


class Validity:
    """Our checks of OMPL states, motions and batches in one planner run, counted."""

    def __init__(self, space: PlanningSpace, world: CollisionWorld, resolution: float) -> None:
        self.space, self.world, self.resolution = space, world, resolution
        self.counted = 0
        """Checks made here (the rigid path counts its own)."""
        self.known: set[bytes] = set()
        """Motions known to be valid (both ends' reals, either order): a continued
        roadmap's edges, checked once in a batch."""
        self.checker = StateChecker(world)
        self.rigid = _rigid(space, self.checker, resolution)
        self.state: Callable[[State], bool] = (
            self._general_state if self.rigid is None else self.rigid.check_state
        )
        """Whether one OMPL state is valid (OMPL's state validity checker)."""

    @property
    def checks(self) -> int:
        """Configurations checked so far."""
        return self.counted + (0 if self.rigid is None else self.rigid.checks)

    def valid(self, reals: FloatArray) -> BoolArray:
        """(N,) whether the rows of (N, R) reals are valid."""
        self.counted += len(reals)
        if len(reals) >= BATCH_ROWS:
            return check_batch(self.world, self.space.to_configs(reals), names=False).valid
        if self.rigid is not None:
            check = self.rigid.check_reals
            return np.array([check(row) for row in reals.tolist()], dtype=bool)
        return self.checker.valid_many(self.space.to_configs(reals))

    def _general_state(self, state: State) -> bool:
        self.counted += 1
        return self.checker.valid(self.space.state_configs(state))

    def motion(self, start: State, goal: State) -> bool:
        """Whether every point after ``start`` on the motion is valid (the planners call
        this from a valid start), checked in order up to the first invalid one."""
        if self.known:
            pair = self.space.read(start).tobytes() + self.space.read(goal).tobytes()
            if pair in self.known:
                return True
        if self.rigid is not None:
            return self.rigid.motion(start, goal)
        a, b = self.space.read(start)[None], self.space.read(goal)[None]
        steps = int(self.space.steps(a, b, self.resolution)[0])
        points = self.space.interpolate(a, b, np.arange(1, steps + 1) / steps)
        configs = self.space.to_configs(points)
        valid = self.checker.valid
        for k in range(steps):
            self.counted += 1
            if not valid({robot: q[k] for robot, q in configs.items()}):
                return False
        return True

    def edges(self, a: FloatArray, b: FloatArray) -> BoolArray:
        """(E,) whether the straight-line edges between the rows of (E, R) reals are valid,
        checked together by :func:`vizmo.collision.check_edges` (which stops each edge at
        its first invalid point); counts the points up to there."""
        if len(a) == 0:
            return np.zeros(0, bool)
        result = check_edges(
            self.world, self.space.to_configs(a), self.space.to_configs(b), self.resolution
        )
        reached = np.where(result.valid, 1.0, np.nan_to_num(result.first_invalid))
        self.counted += int(np.sum(np.round(reached * result.steps) + 1))
        return result.valid

    def remember(self, a: FloatArray, b: FloatArray) -> None:
        """Motions between the rows of ``a`` and ``b`` are valid (either way)."""
        for x, y in zip(a, b, strict=True):
            self.known.add(x.tobytes() + y.tobytes())
            self.known.add(y.tobytes() + x.tobytes())

    def frames(self, states: FloatArray) -> tuple[FloatArray, IntArray]:
        """(F, R) the points of the motions between consecutive rows of (K, R) reals, both
        ends included, and for each point the row it stands on (-1 between)."""
        a, b = states[:-1], states[1:]
        steps = self.space.steps(a, b, self.resolution)
        owner = np.repeat(np.arange(len(steps)), steps)
        k = np.arange(len(owner)) - np.repeat(np.cumsum(steps) - steps, steps)
        points = self.space.interpolate(a[owner], b[owner], k / steps[owner])
        rows = np.append(np.where(k == 0, owner, -1), len(states) - 1)
        return np.concatenate([points, states[-1:]]), rows.astype(np.int64)


class MotionValidator(ob.MotionValidator):  # type: ignore[misc]
    """OMPL's motion checks answered by :meth:`Validity.motion`."""

    def __init__(self, si: Any, validity: Validity) -> None:
        super().__init__(si)
        self._validity = validity

    def checkMotion(self, s1: State, s2: State) -> bool:  # noqa: N802 (OMPL's name)
        return self._validity.motion(s1, s2)


Values = tuple[float, ...]
"""A rigid state as plain floats: x y z qw qx qy qz (SE(3)), x y yaw (SE(2)), or the
position's coordinates."""


class RigidMotions:
    """One rigid robot on a free base, the only component of the space: its states as plain
    floats, checked by pose, and its motions point by point. :meth:`points` is our local
    planner's rule (:meth:`PlanningSpace.steps` and :meth:`PlanningSpace.interpolate`) on
    one motion, without arrays."""

    def __init__(self, component: Component, pose: PoseCheck, resolution: float) -> None:
        self.kind, self.pose, self.resolution = component.kind, pose, resolution
        self.extent = component.extent
        self.dimension = len(component.lower)
        self.checks = 0
        """States and motion points checked so far."""
        self.check_values = self._values_check()
        """The check of one state's values."""
        self.check_state = self._state_check()
        """The check of one OMPL state, counted (the hot path: one closure, no tuple of
        values)."""

    def _state_check(self) -> Callable[[State], bool]:
        pose = self.pose
        if self.kind is ComponentKind.SE3:

            def se3(state: State) -> bool:
                self.checks += 1
                r = state.rotation()
                return pose((state.getX(), state.getY(), state.getZ()), (r.w, r.x, r.y, r.z))

            return se3
        check = self.check_values
        values = self.values

        def other(state: State) -> bool:
            self.checks += 1
            return check(values(state))

        return other

    def values(self, state: State) -> Values:
        """The state's values, read from the OMPL state."""
        if self.kind is ComponentKind.SE3:
            r = state.rotation()
            return (state.getX(), state.getY(), state.getZ(), r.w, r.x, r.y, r.z)
        if self.kind is ComponentKind.SE2:
            return (state.getX(), state.getY(), state.getYaw())
        return tuple(state[i] for i in range(self.dimension))

    def _values_check(self) -> Callable[[Values], bool]:
        pose = self.pose
        if self.kind is ComponentKind.SE3:

            def se3(v: Values) -> bool:
                return pose((v[0], v[1], v[2]), (v[3], v[4], v[5], v[6]))

            return se3
        if self.kind is ComponentKind.SE2:
            cos, sin = math.cos, math.sin

            def se2(v: Values) -> bool:
                half = 0.5 * v[2]
                return pose((v[0], v[1], 0.0), (cos(half), 0.0, 0.0, sin(half)))

            return se2

        def position(v: Values) -> bool:
            return pose((v[0], v[1], v[2] if len(v) == 3 else 0.0), (1.0, 0.0, 0.0, 0.0))

        return position

    def check_reals(self, row: list[float]) -> bool:
        """One row of reals (OMPL's order: SE(3) holds qx qy qz qw)."""
        if self.kind is ComponentKind.SE3:
            return self.pose((row[0], row[1], row[2]), (row[6], row[3], row[4], row[5]))
        return self.check_values(tuple(row))

    def motion(self, start: State, goal: State) -> bool:
        """Whether every point of the motion after its start is valid, checked in order."""
        check = self.check_values
        for point in self.points(self.values(start), self.values(goal)):
            self.checks += 1
            if not check(point):
                return False
        return True

    def points(self, a: Values, b: Values) -> Iterator[Values]:
        """The motion's points after ``a``, up to and with ``b``."""
        if self.kind is ComponentKind.SE3:
            return _se3_points(a, b, self.extent, self.resolution)
        if self.kind is ComponentKind.SE2:
            return _se2_points(a, b, self.extent, self.resolution)
        return _vector_points(a, b, self.extent, self.resolution)


def _rigid(space: PlanningSpace, checker: StateChecker, resolution: float) -> RigidMotions | None:
    """The rigid path for a space of one rigid robot on a free base, else None."""
    if len(space.components) != 1:
        return None
    component = space.components[0]
    pose = checker.pose_check(component.robot)
    if pose is None:
        return None
    return RigidMotions(component, pose, resolution)


def _steps(*ratios: float, resolution: float) -> int:
    """As :meth:`PlanningSpace.steps`: at least 1, each ratio at most ``resolution`` a step."""
    return max(1, *(math.ceil(r / resolution - _TOLERANCE) for r in ratios))


def _vector_points(a: Values, b: Values, extent: float, resolution: float) -> Iterator[Values]:
    delta = [y - x for x, y in zip(a, b, strict=True)]
    steps = _steps(math.sqrt(sum(d * d for d in delta)) / extent, resolution=resolution)
    for k in range(1, steps + 1):
        t = k / steps
        yield tuple(x + t * d for x, d in zip(a, delta, strict=True))


def _wrap(angle: float) -> float:
    """As :func:`vizmo.collision.local_planner.wrap_angle`: into [-pi, pi)."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


def _se2_points(a: Values, b: Values, extent: float, resolution: float) -> Iterator[Values]:
    ax, ay, ayaw = a
    dx, dy = b[0] - ax, b[1] - ay
    turn = _wrap(b[2] - ayaw)
    steps = _steps(math.hypot(dx, dy) / extent, abs(turn) / math.pi, resolution=resolution)
    for k in range(1, steps + 1):
        t = k / steps
        yield (ax + t * dx, ay + t * dy, _wrap(ayaw + t * turn))


def _se3_points(a: Values, b: Values, extent: float, resolution: float) -> Iterator[Values]:
    """Positions on the straight line, rotations by slerp the shortest way (as
    :func:`vizmo.kinematics.rotations.quaternion_slerp`)."""
    ax, ay, az, aw, aa, ab, ac = a
    dx, dy, dz = b[0] - ax, b[1] - ay, b[2] - az
    bw, ba, bb, bc = b[3], b[4], b[5], b[6]
    dot = aw * bw + aa * ba + ab * bb + ac * bc
    if dot < 0:
        bw, ba, bb, bc, dot = -bw, -ba, -bb, -bc, -dot
    omega = math.acos(min(dot, 1.0))
    along = math.sqrt(dx * dx + dy * dy + dz * dz) / extent
    steps = _steps(along, 2.0 * omega / math.pi, resolution=resolution)
    sine = math.sin(omega)
    close = sine < 1e-9
    sin, sqrt = math.sin, math.sqrt
    for k in range(1, steps + 1):
        t = k / steps
        if close:
            wa, wb = 1.0 - t, t
        else:
            wa, wb = sin((1.0 - t) * omega) / sine, sin(t * omega) / sine
        w, x = wa * aw + wb * bw, wa * aa + wb * ba
        y, z = wa * ab + wb * bb, wa * ac + wb * bc
        norm = sqrt(w * w + x * x + y * y + z * z)
        yield (ax + t * dx, ay + t * dy, az + t * dz, w / norm, x / norm, y / norm, z / norm)
