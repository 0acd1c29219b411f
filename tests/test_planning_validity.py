"""The planner's checks (vizmo.planning.validity): the same answers as check_batch for states,
batches and motions, on each kind of space, the rigid path's motion points equal to the
vectorized local planner's, and the checks counted."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

from tests.test_planning import gap_problem
from vizmo.collision import CollisionWorld, check_batch
from vizmo.demo.scenes import arm, maze, narrow
from vizmo.model import Environment
from vizmo.planning.space import ComponentKind, PlanningSpace
from vizmo.planning.validity import BATCH_ROWS, Validity

RESOLUTION = 0.02

SCENES: dict[str, Callable[[], Environment]] = {
    "se3": lambda: narrow().environment,
    "se2": gap_problem,
    "translational": lambda: maze().environment,
    "compound": lambda: arm().environment,
}


def validity_of(environment: Environment) -> Validity:
    world = CollisionWorld(environment)
    return Validity(PlanningSpace(environment, world.scene_bounds()), world, RESOLUTION)


def truth(validity: Validity, reals: np.ndarray) -> np.ndarray:
    configs = validity.space.to_configs(reals)
    return check_batch(validity.world, configs, names=False).valid


def samples(validity: Validity, count: int, seed: int = 5) -> np.ndarray:
    return validity.space.sample_uniform(np.random.default_rng(seed), count)


@pytest.mark.parametrize("scene", SCENES)
def test_the_kind_of_path_each_space_takes(scene: str) -> None:
    validity = validity_of(SCENES[scene]())
    assert (validity.rigid is None) == (scene == "compound")
    if validity.rigid is not None:
        kind = {"se3": ComponentKind.SE3, "se2": ComponentKind.SE2}
        assert validity.rigid.kind is kind.get(scene, ComponentKind.REAL_VECTOR)


@pytest.mark.parametrize("scene", SCENES)
def test_states_and_batches_answer_as_check_batch(scene: str) -> None:
    validity = validity_of(SCENES[scene]())
    reals = samples(validity, 300)
    expected = truth(validity, reals)
    assert 0 < expected.sum() < len(expected)  # both answers occur
    states = validity.space.new_states(reals)
    assert [validity.state(s) for s in states] == expected.tolist()
    assert validity.valid(reals[: BATCH_ROWS - 1]).tolist() == expected[: BATCH_ROWS - 1].tolist()
    assert validity.valid(reals).tolist() == expected.tolist()
    assert validity.checks == 300 + BATCH_ROWS - 1 + 300


@pytest.mark.parametrize("scene", SCENES)
def test_motions_answer_as_their_points_and_count_up_to_the_first_invalid(scene: str) -> None:
    validity = validity_of(SCENES[scene]())
    space = validity.space
    valid = samples(validity, 400, seed=9)
    valid = valid[truth(validity, valid)]
    a = valid[:40]  # valid starts, as the planners ask, and ends a short way off
    b = space.interpolate(a, samples(validity, len(a), seed=10), np.full(len(a), 0.1))
    steps = space.steps(a, b, RESOLUTION)
    both = 0
    for k in range(len(a)):
        t = np.arange(1, steps[k] + 1) / steps[k]
        fine = truth(validity, space.interpolate(a[k : k + 1], b[k : k + 1], t))
        before = validity.checks
        start, goal = space.new_states(np.stack([a[k], b[k]]))
        assert validity.motion(start, goal) == bool(fine.all())
        first_bad = int(np.argmin(fine)) + 1 if not fine.all() else len(fine)
        assert validity.checks - before == first_bad
        both += int(fine.all())
    assert 0 < both < len(a)


@pytest.mark.parametrize("scene", ["se3", "se2", "translational"])
def test_rigid_motion_points_are_the_local_planners(scene: str) -> None:
    validity = validity_of(SCENES[scene]())
    space, rigid = validity.space, validity.rigid
    assert rigid is not None
    reals = samples(validity, 200, seed=3)
    a, b = reals[:100], reals[100:]
    steps = space.steps(a, b, RESOLUTION)
    for k in range(len(a)):
        start, goal = space.new_states(np.stack([a[k], b[k]]))
        points = np.array(list(rigid.points(rigid.values(start), rigid.values(goal))))
        t = np.arange(1, steps[k] + 1) / steps[k]
        expected = space.interpolate(a[k : k + 1], b[k : k + 1], t)
        if rigid.kind is ComponentKind.SE3:  # values hold qw first, reals qw last
            expected = np.concatenate([expected[:, :3], expected[:, 6:], expected[:, 3:6]], 1)
        assert points.shape == expected.shape
        np.testing.assert_allclose(points, expected, atol=1e-12)


def test_known_motions_are_not_checked_again() -> None:
    validity = validity_of(gap_problem())
    reals = samples(validity, 2, seed=1)
    validity.remember(reals[:1], reals[1:])
    start, goal = validity.space.new_states(reals)
    assert validity.motion(goal, start) and validity.checks == 0
