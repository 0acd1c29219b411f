"""Straight-line edges: where an edge first meets an obstacle, step counts, interpolation."""

from __future__ import annotations

import math

import numpy as np
import pytest
import trimesh

from vizmo.collision import (
    CollisionWorld,
    check_batch,
    check_edge,
    check_edges,
    interpolate,
    local_planner,
    segment_counts,
    validity,
)
from vizmo.model import Body, Boundary, Environment, Mesh, MultiBody, Transform, dof_layout


def cube() -> Mesh:
    box = trimesh.creation.box((1, 1, 1))
    return Mesh(vertices=box.vertices, faces=box.faces)


def robot(base: str = "planar", motion: str = "rotational") -> MultiBody:
    body = Body(mesh="cube", base_type=base, base_motion=motion)
    return MultiBody(kind="active", bodies=[body])


def block(x: float, y: float = 0.0) -> MultiBody:
    place = Transform(position=(x, y, 0.0))
    return MultiBody(kind="passive", bodies=[Body(mesh="cube", transform=place)])


def world(*multibodies: MultiBody, boundary: Boundary | None = None) -> CollisionWorld:
    boundary = boundary or Boundary(shape="box", ranges=[(-10, 10), (-10, 10)])
    env = Environment(boundary=boundary, multibodies=list(multibodies), meshes={"cube": cube()})
    return CollisionWorld(env)


def test_first_invalid_point_is_where_contact_begins() -> None:
    w = world(robot(), block(0.0))
    edge = check_edge(w, {0: [-4.0, 0, 0]}, {0: [4.0, 0, 0]})
    assert not edge.valid and edge.configs is not None and edge.first_invalid is not None
    # 1 % of the boundary's diagonal (28.28) per step: 8 units take 29 steps.
    assert edge.steps == math.ceil(8 / (0.01 * math.hypot(20, 20)))
    contact = 3 / 8  # the faces meet at x = -1
    assert contact <= edge.first_invalid < contact + 1 / edge.steps
    assert np.allclose(edge.configs[0], [-4 + 8 * edge.first_invalid, 0, 0])


def test_finer_resolution_finds_contact_closer() -> None:
    w = world(robot(), block(0.0))
    fine = check_edge(w, {0: [-4.0, 0, 0]}, {0: [4.0, 0, 0]}, resolution=0.0005)
    assert fine.first_invalid is not None
    assert 3 / 8 <= fine.first_invalid < 3 / 8 + 1 / fine.steps
    assert fine.steps > 500


def test_free_edge_and_invalid_start() -> None:
    w = world(robot(), block(0.0))
    assert check_edge(w, {0: [-4.0, 2.0, 0]}, {0: [4.0, 2.0, 3.0]}).valid
    start_inside = check_edge(w, {0: [0.0, 0, 0]}, {0: [4.0, 0, 0]})
    assert start_inside.first_invalid == 0.0


def test_batch_of_edges_matches_single_edges() -> None:
    rng = np.random.default_rng(2)
    w = world(robot(), block(0.0), block(3.0, 3.0))
    starts = np.c_[rng.uniform(-6, 6, (40, 2)), rng.uniform(-3, 3, 40)]
    goals = np.c_[rng.uniform(-6, 6, (40, 2)), rng.uniform(-3, 3, 40)]
    batch = check_edges(w, {0: starts}, {0: goals})
    assert 0 < batch.valid.sum() < 40
    for e in range(40):
        single = check_edge(w, {0: starts[e]}, {0: goals[e]})
        assert single.valid == batch.valid[e] and single.steps == batch.steps[e]
        if not single.valid:
            assert single.first_invalid == batch.first_invalid[e]
            assert single.configs is not None
            assert np.allclose(single.configs[0], batch.configs[0][e])
        else:
            assert np.isnan(batch.first_invalid[e]) and np.isnan(batch.configs[0][e]).all()


def test_rotation_steps_and_wrapping() -> None:
    w = world(robot())
    # 3 rad at 1 % of pi per step.
    assert segment_counts(w, {0: [[0, 0, 0.0]]}, {0: [[0, 0, 3.0]]}).tolist() == [96]
    # From 3 to -3 the short way is 0.28 rad through pi.
    assert segment_counts(w, {0: [[0, 0, 3.0]]}, {0: [[0, 0, -3.0]]}).tolist() == [10]
    layout = dof_layout(w.environment.robots[0], w.environment.boundary)
    mid = interpolate(layout, np.array([0, 0, 3.0]), np.array([2, 0, -3.0]), 0.5)
    assert np.allclose(mid[:2], [1, 0]) and math.isclose(abs(mid[2]), math.pi, rel_tol=1e-9)


def test_volumetric_rotation_is_slerped() -> None:
    w = world(robot("volumetric"), boundary=Boundary(shape="box", ranges=[(-1, 1)] * 3))
    layout = dof_layout(w.environment.robots[0], w.environment.boundary)
    a, b = np.zeros(6), np.array([0, 0, 0, 0, 0, math.pi / 2])
    assert np.allclose(interpolate(layout, a, b, 0.5), [0, 0, 0, 0, 0, math.pi / 4])
    turn = np.array([0, 0, 0, math.pi / 2, 0, 0])
    half = interpolate(layout, a, turn, np.array([0.25, 0.5]))
    assert np.allclose(half[:, 3], [math.pi / 8, math.pi / 4]) and np.allclose(half[:, 4:], 0)
    assert segment_counts(w, {0: a}, {0: turn}).tolist() == [50]


def test_two_robots_on_one_edge() -> None:
    w = world(robot(motion="translational"), robot(motion="translational"))
    # Both reach the crossing at once: the boxes meet when each is 1 from it (t = 3/8)...
    crossing = check_edge(w, {0: [-4.0, 0], 1: [0.0, -4]}, {0: [4.0, 0], 1: [0.0, 4]})
    assert not crossing.valid and crossing.first_invalid is not None
    assert 3 / 8 <= crossing.first_invalid < 3 / 8 + 1 / crossing.steps
    # ...unless one stays clear of the other's path.
    assert check_edge(w, {0: [-4.0, 0], 1: [3.0, -4]}, {0: [-2.0, 0], 1: [3.0, 4]}).valid
    with pytest.raises(ValueError, match="same robots"):
        check_edges(w, {0: [0.0, 0]}, {1: [0.0, 0]})


def test_results_do_not_depend_on_batch_sizes(monkeypatch: pytest.MonkeyPatch) -> None:
    rng = np.random.default_rng(8)
    w = world(robot(), block(0.0), block(3.0, 3.0))
    starts = np.c_[rng.uniform(-6, 6, (25, 2)), rng.uniform(-3, 3, 25)]
    goals = np.c_[rng.uniform(-6, 6, (25, 2)), rng.uniform(-3, 3, 25)]
    whole = check_edges(w, {0: starts}, {0: goals})
    monkeypatch.setattr(validity, "CHUNK", 7)
    monkeypatch.setattr(local_planner, "POINTS_PER_BATCH", 50)
    pieces = check_edges(w, {0: starts}, {0: goals})
    assert np.array_equal(whole.valid, pieces.valid)
    assert np.array_equal(whole.first_invalid, pieces.first_invalid, equal_nan=True)
    assert np.array_equal(whole.configs[0], pieces.configs[0], equal_nan=True)


def every_point(world: CollisionWorld, starts: np.ndarray, goals: np.ndarray):
    """The reference: check every point of every edge, take each edge's first invalid one."""
    layout = dof_layout(world.environment.robots[0], world.environment.boundary)
    steps = segment_counts(world, {0: starts}, {0: goals})
    edge = np.repeat(np.arange(len(steps)), steps + 1)
    k = np.concatenate([np.arange(n + 1) for n in steps])
    t = k / steps[edge]
    bad = ~check_batch(world, {0: interpolate(layout, starts[edge], goals[edge], t)}).valid
    first = np.full(len(steps), np.nan)
    hit, at = np.unique(edge[bad], return_index=True)
    first[hit] = t[np.flatnonzero(bad)[at]]
    return steps, first


@pytest.mark.parametrize(("per_round", "per_batch"), [(4096, 65_536), (64, 1000), (1, 7)])
def test_early_exit_equals_checking_every_point(
    monkeypatch: pytest.MonkeyPatch, per_round: int, per_batch: int
) -> None:
    rng = np.random.default_rng(13)
    w = world(robot(), block(0.0), block(3.0, 3.0), block(-4.0, 2.0), block(2.0, -5.0))
    starts = np.c_[rng.uniform(-8, 8, (400, 2)), rng.uniform(-3, 3, 400)]
    goals = starts + np.c_[rng.normal(0, 3, (400, 2)), rng.uniform(-3, 3, 400)]
    steps, first = every_point(w, starts, goals)
    assert 0.2 < np.isnan(first).mean() < 0.8 and (first[~np.isnan(first)] > 0).any()
    monkeypatch.setattr(local_planner, "POINTS_PER_ROUND", per_round)
    monkeypatch.setattr(local_planner, "POINTS_PER_BATCH", per_batch)
    result = check_edges(w, {0: starts}, {0: goals})
    assert np.array_equal(result.steps, steps)
    assert np.array_equal(result.first_invalid, first, equal_nan=True)
    assert np.array_equal(result.valid, np.isnan(first))
    layout = dof_layout(w.environment.robots[0], w.environment.boundary)
    bad = ~np.isnan(first)
    expected = interpolate(layout, starts[bad], goals[bad], first[bad])
    assert np.array_equal(result.configs[0][bad], expected)
    assert np.isnan(result.configs[0][~bad]).all()
