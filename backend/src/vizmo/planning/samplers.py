"""Valid-state samplers: where the PRM family (and BKPIECE1) put their milestones.

The OMPL wheel binds only OMPL's uniform and obstacle-based samplers, and those check one
state per Python call. These are Python plug-ins (``ompl.base.ValidStateSampler``
subclasses) of the sampling strategies of the PRM variants:

- ``uniform``: free states drawn uniformly.
- ``obstacle_based`` (OBPRM-style): a colliding and a free sample, and the free state next
  to the obstacle on the segment between them, found by bisection.
- ``gaussian`` (Boor et al.): pairs a Gaussian distance apart; of a free/colliding pair the
  free one.
- ``bridge_test`` (Hsu et al.): colliding pairs a Gaussian distance apart; their midpoint
  when it is free (a state in a narrow passage).
- ``max_clearance``: the free state of largest clearance among several (an approximation of
  medial-axis sampling).

Each draws its candidates ``BATCH`` at a time with numpy (from one seeded generator, so a
seed repeats the samples) and checks each round of candidates in one call of the run's
checker, which counts them: a check costs far more per call than per configuration. The
samples a batch gives beyond the one asked for wait for the next calls.

Distances are fractions of each component's extent, as our local planner measures them
(:mod:`vizmo.collision.local_planner`): the diagonal of a position's or the joints' bounds,
pi for a rotation.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any, Protocol, runtime_checkable

import numpy as np
from ompl import base as ob
from pydantic import BaseModel, ConfigDict, Field

from vizmo.collision import CollisionWorld, clearance
from vizmo.collision.boxes import BoolArray
from vizmo.collision.local_planner import wrap_angle
from vizmo.kinematics.rotations import quaternion_multiply
from vizmo.model.arrays import FloatArray
from vizmo.planning.catalog import CatalogError, ParamSpec, check_values, json_schema
from vizmo.planning.request import ParamValue
from vizmo.planning.space import ComponentKind, PlanningSpace, State

Clearance = Callable[[FloatArray], FloatArray]
"""(N,) the clearance of each row of (N, R) reals."""


@runtime_checkable
class Checker(Protocol):
    """What a sampler needs of the run: validity of a batch of states, each one counted."""

    def valid(self, reals: FloatArray) -> BoolArray:
        """(N,) whether the rows of (N, R) reals are valid."""
        ...


@runtime_checkable
class ClearanceChecker(Checker, Protocol):
    """A checker that also measures clearance (for ``max_clearance``)."""

    def clearance(self, reals: FloatArray) -> FloatArray:
        """(N,) the clearance of each row of (N, R) reals."""
        ...


def world_clearance(world: CollisionWorld, space: PlanningSpace) -> Clearance:
    """The clearance of states: the robots' smallest distance to the obstacles (fcl distance
    queries, 10-50 times a collision check each)."""

    def measure(reals: FloatArray) -> FloatArray:
        return clearance(world, space.to_configs(reals)).distance

    return measure


# --- The catalog ----------------------------------------------------------------------------


class SamplerSpec(BaseModel):
    """One valid-state sampler."""

    model_config = ConfigDict(frozen=True)

    name: str
    description: str
    params: list[ParamSpec] = Field(default_factory=list)


def _stddev(default: float) -> ParamSpec:
    return ParamSpec(
        name="stddev",
        type="float",
        default=default,
        minimum=0.0,
        maximum=1.0,
        exclusive_minimum=True,
        step=0.005,
        description="Spread of the Gaussian distance between a pair: the RMS length of the "
        "offset as a fraction of each component's extent (the diagonal of its bounds, pi for "
        "a rotation).",
    )


_SAMPLERS = [
    SamplerSpec(
        name="uniform",
        description="Free states drawn uniformly from the space.",
    ),
    SamplerSpec(
        name="obstacle_based",
        description="OBPRM-style: between a colliding and a free sample, a free state at the "
        "surface of the obstacle (found by bisection).",
    ),
    SamplerSpec(
        name="gaussian",
        description="Gaussian sampling: of a pair a Gaussian distance apart, one free and one "
        "colliding, the free one (states near obstacles).",
        params=[_stddev(0.02)],
    ),
    SamplerSpec(
        name="bridge_test",
        description="Bridge test: the free midpoint of two colliding states a Gaussian "
        "distance apart (states in narrow passages).",
        params=[_stddev(0.05)],
    ),
    SamplerSpec(
        name="max_clearance",
        description="Of several free samples, the one farthest from the obstacles (an "
        "approximation of medial-axis sampling); measures clearance, which is slow.",
        params=[
            ParamSpec(
                name="attempts",
                type="int",
                default=3,
                minimum=1,
                maximum=100,
                step=1,
                description="Free samples compared for each sample returned.",
            )
        ],
    ),
]

SAMPLERS: dict[str, SamplerSpec] = {s.name: s for s in _SAMPLERS}

DEFAULT_SAMPLER = "uniform"


def sampler_spec(name: str | None) -> SamplerSpec:
    """The sampler called ``name``, in any case; None: the uniform one."""
    key = DEFAULT_SAMPLER if name is None else name.strip().lower()
    if key not in SAMPLERS:
        raise CatalogError(f"unknown sampler {name!r}: expected one of {sorted(SAMPLERS)}")
    return SAMPLERS[key]


def sampler_schema(spec: SamplerSpec) -> dict[str, Any]:
    """The JSON Schema (draft 2020-12) of the sampler's parameters object."""
    return json_schema(spec.name, spec.description, spec.params)


def validate_sampler_params(
    spec: SamplerSpec, params: Mapping[str, object]
) -> dict[str, ParamValue]:
    """The sampler's parameters coerced and checked, raising :class:`CatalogError`."""
    return check_values(spec.name, spec.params, params)


# --- Drawing states -------------------------------------------------------------------------


def _rotate(reals: FloatArray, offset: int, angle: FloatArray, rng: np.random.Generator) -> None:
    """Turn the SE(3) rotations of the rows (quaternion at ``offset + 3``) by ``angle`` about
    random axes, in place."""
    axis = rng.normal(size=(len(reals), 3))
    axis /= np.linalg.norm(axis, axis=1, keepdims=True)
    turn = np.concatenate([np.cos(angle / 2)[:, None], axis * np.sin(angle / 2)[:, None]], axis=1)
    q = reals[:, offset + 3 : offset + 7]
    wxyz = np.concatenate([q[:, 3:], q[:, :3]], axis=1)
    out = quaternion_multiply(turn, wxyz)
    out /= np.linalg.norm(out, axis=1, keepdims=True)
    reals[:, offset + 3 : offset + 6] = out[:, 1:]
    reals[:, offset + 6] = out[:, 0]


def uniform_near(
    space: PlanningSpace,
    rng: np.random.Generator,
    centre: FloatArray,
    distance: float,
    count: int,
) -> FloatArray:
    """(count, R) reals near the (R,) ``centre``, as OMPL's ``sampleUniformNear``: each
    coordinate and angle within ``distance`` of the centre's (in the bounds)."""
    out = np.repeat(centre[None], count, axis=0)
    for c in space.components:
        lower, upper = np.array(c.lower), np.array(c.upper)
        step = rng.uniform(-distance, distance, (count, len(lower)))
        out[:, c.vector] = np.clip(out[:, c.vector] + step, lower, upper)
        if c.kind is ComponentKind.SE2:
            yaw = c.offset + 2
            out[:, yaw] = wrap_angle(out[:, yaw] + rng.uniform(-distance, distance, count))
        elif c.kind is ComponentKind.SE3:
            _rotate(out, c.offset, rng.uniform(0.0, min(distance, np.pi), count), rng)
    return out


def gaussian_near(
    space: PlanningSpace, rng: np.random.Generator, reals: FloatArray, stddev: float
) -> FloatArray:
    """(N, R) reals a Gaussian distance from the rows of (N, R) ``reals``: per component an
    offset of RMS length ``stddev`` x its extent (pi for a rotation), kept in the bounds."""
    out = reals.copy()
    count = len(reals)
    for c in space.components:
        lower, upper = np.array(c.lower), np.array(c.upper)
        sd = stddev * c.extent / np.sqrt(len(lower))
        step = rng.normal(0.0, sd, (count, len(lower)))
        out[:, c.vector] = np.clip(out[:, c.vector] + step, lower, upper)
        if c.kind is ComponentKind.SE2:
            yaw = c.offset + 2
            out[:, yaw] = wrap_angle(out[:, yaw] + rng.normal(0.0, stddev * np.pi, count))
        elif c.kind is ComponentKind.SE3:
            _rotate(out, c.offset, rng.normal(0.0, stddev * np.pi, count), rng)
    return out


Draw = Callable[[int], FloatArray]
"""(count, R) candidate reals: uniform over the space, or near a state."""


class _Strategy:
    """Valid states from candidates: one round of a sampler's batched checks."""

    def __init__(self, space: PlanningSpace, checker: Checker, rng: np.random.Generator) -> None:
        self.space, self.checker, self.rng = space, checker, rng

    def propose(self, draw: Draw, count: int) -> FloatArray:
        """(K, R) valid reals, K >= 0, from ``count`` candidates of ``draw``."""
        candidates = draw(count)
        return candidates[self.checker.valid(candidates)]


class _ObstacleBased(_Strategy):
    BISECTIONS = 8
    """Halvings of each colliding-free segment: the sample is within 1/256 of the segment's
    length of the obstacle."""

    def propose(self, draw: Draw, count: int) -> FloatArray:
        candidates = draw(count)
        free = self.checker.valid(candidates)
        if free.all() or not free.any():
            return candidates[:0]
        hit = candidates[~free]  # the colliding end of each segment
        found = candidates[free][self.rng.integers(int(free.sum()), size=len(hit))]
        half = np.full(len(hit), 0.5)
        for _ in range(self.BISECTIONS):
            middle = self.space.interpolate(hit, found, half)
            ok = self.checker.valid(middle)
            found = np.where(ok[:, None], middle, found)
            hit = np.where(ok[:, None], hit, middle)
        return found


class _Gaussian(_Strategy):
    def __init__(
        self, space: PlanningSpace, checker: Checker, rng: np.random.Generator, stddev: float
    ) -> None:
        super().__init__(space, checker, rng)
        self.stddev = stddev

    def propose(self, draw: Draw, count: int) -> FloatArray:
        first = draw(count)
        second = gaussian_near(self.space, self.rng, first, self.stddev)
        ok = self.checker.valid(np.concatenate([first, second]))
        a, b = ok[:count], ok[count:]
        kept: FloatArray = np.where(a[:, None], first, second)[a != b]
        return kept


class _BridgeTest(_Gaussian):
    def propose(self, draw: Draw, count: int) -> FloatArray:
        first = draw(count)
        first = first[~self.checker.valid(first)]
        second = gaussian_near(self.space, self.rng, first, self.stddev)
        bridged = ~self.checker.valid(second)
        middle = self.space.interpolate(
            first[bridged], second[bridged], np.full(int(bridged.sum()), 0.5)
        )
        return middle[self.checker.valid(middle)]


class _MaxClearance(_Strategy):
    def __init__(
        self,
        space: PlanningSpace,
        checker: Checker,
        rng: np.random.Generator,
        attempts: int,
        measure: Clearance,
    ) -> None:
        super().__init__(space, checker, rng)
        self.attempts, self.measure = attempts, measure

    def propose(self, draw: Draw, count: int) -> FloatArray:
        """The clearest of each ``attempts`` free candidates (of them all when there are
        fewer)."""
        free = super().propose(draw, count)
        if not len(free):
            return free
        size = min(self.attempts, len(free))
        groups = len(free) // size
        free = free[: groups * size]
        distance = self.measure(free).reshape(groups, size)
        best = np.argmax(distance, axis=1) + np.arange(groups) * size
        chosen: FloatArray = free[best]
        return chosen


class BatchSampler(ob.ValidStateSampler):  # type: ignore[misc]
    """An OMPL valid-state sampler drawing its states from a strategy, a batch at a time."""

    BATCH = 64
    """Candidates of the first round of :meth:`sample`; a round that finds nothing doubles
    it, up to ``MAX_BATCH`` (a rare kind of sample, as the bridge test's, then costs fewer
    calls). The samples a round finds beyond the one asked for wait for later calls."""
    MAX_BATCH = 1024
    NEAR_BATCH = 16
    """Candidates per round of :meth:`sampleNear` (its extra samples are dropped)."""
    ATTEMPTS = 100
    """Rounds at most for one sample."""

    def __init__(self, si: Any, strategy: _Strategy) -> None:
        super().__init__(si)
        self._strategy = strategy
        self._ready: list[FloatArray] = []
        self._batch = self.BATCH

    def sample(self, state: State) -> bool:
        strategy = self._strategy

        def draw(count: int) -> FloatArray:
            return strategy.space.sample_uniform(strategy.rng, count)

        for _ in range(self.ATTEMPTS):
            if self._ready:
                strategy.space.write(state, self._ready.pop())
                return True
            self._ready = list(strategy.propose(draw, self._batch)[::-1])
            if not self._ready:
                self._batch = min(2 * self._batch, self.MAX_BATCH)
        return False

    def sampleNear(self, state: State, near: State, distance: float) -> bool:  # noqa: N802
        strategy = self._strategy
        centre = strategy.space.read(near)

        def draw(count: int) -> FloatArray:
            return uniform_near(strategy.space, strategy.rng, centre, distance, count)

        for _ in range(self.ATTEMPTS):
            found = strategy.propose(draw, self.NEAR_BATCH)
            if len(found):
                strategy.space.write(state, found[0])
                return True
        return False


class SamplerAllocator:
    """OMPL's valid-state sampler allocator (``si.setValidStateSamplerAllocator``): a new
    sampler of one strategy for each call, all drawing from one generator. It keeps every
    sampler it made, whose Python side must live as long as OMPL uses it."""

    def __init__(self, spec: SamplerSpec, strategy: _Strategy) -> None:
        self.spec, self.strategy = spec, strategy
        self.samplers: list[BatchSampler] = []

    def __call__(self, si: Any) -> BatchSampler:
        sampler = BatchSampler(si, self.strategy)
        self.samplers.append(sampler)
        return sampler


def sampler_allocator(
    name: str | None,
    params: Mapping[str, object] | None,
    space: PlanningSpace,
    checker: Checker,
    rng: np.random.Generator,
    *,
    clearance: Clearance | None = None,
) -> SamplerAllocator:
    """The allocator of sampler ``name`` (None: uniform) with ``params`` (checked), drawing
    from ``rng`` and checking with ``checker``. ``max_clearance`` measures with
    ``clearance``, or else the checker's own ``clearance``."""
    spec = sampler_spec(name)
    values = {p.name: p.default for p in spec.params}
    values |= validate_sampler_params(spec, params or {})
    strategy: _Strategy
    if spec.name == "obstacle_based":
        strategy = _ObstacleBased(space, checker, rng)
    elif spec.name == "gaussian":
        strategy = _Gaussian(space, checker, rng, float(values["stddev"]))
    elif spec.name == "bridge_test":
        strategy = _BridgeTest(space, checker, rng, float(values["stddev"]))
    elif spec.name == "max_clearance":
        if clearance is None and isinstance(checker, ClearanceChecker):
            clearance = checker.clearance
        if clearance is None:
            raise CatalogError("max_clearance needs a clearance function, and the checker has none")
        strategy = _MaxClearance(space, checker, rng, int(values["attempts"]), clearance)
    else:
        strategy = _Strategy(space, checker, rng)
    return SamplerAllocator(spec, strategy)
