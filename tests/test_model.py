"""The domain model: DOF layouts, roadmap arrays and components, equality with arrays."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vizmo.model import (
    BaseMotion,
    BaseType,
    Body,
    Boundary,
    BoundaryShape,
    Environment,
    Joint,
    JointKind,
    MultiBody,
    MultiBodyKind,
    Path,
    Query,
    Roadmap,
    dof_layout,
    robot_layouts,
)
from vizmo.model.geometry import Mesh, recentring_offset


def _robot(base: BaseType, motion: BaseMotion | None, joints: list[JointKind]) -> MultiBody:
    bodies = [Body(mesh="b.g", base_type=base, base_motion=motion)]
    bodies += [Body(mesh="l.g", base_type=BaseType.JOINT) for _ in joints]
    return MultiBody(
        kind=MultiBodyKind.ACTIVE,
        bodies=bodies,
        joints=[Joint(parent=i, child=i + 1, kind=k) for i, k in enumerate(joints)],
    )


@pytest.mark.parametrize(
    ("base", "motion", "names"),
    [
        (BaseType.PLANAR, BaseMotion.TRANSLATIONAL, ["x", "y"]),
        (BaseType.PLANAR, BaseMotion.ROTATIONAL, ["x", "y", "rz"]),
        (BaseType.VOLUMETRIC, BaseMotion.TRANSLATIONAL, ["x", "y", "z"]),
        (BaseType.VOLUMETRIC, BaseMotion.ROTATIONAL, ["x", "y", "z", "rx", "ry", "rz"]),
        (BaseType.FIXED, None, []),
    ],
)
def test_base_dofs_follow_the_base_type(
    base: BaseType, motion: BaseMotion | None, names: list[str]
) -> None:
    assert dof_layout(_robot(base, motion, [])).names == names


def test_joint_dofs_come_after_the_base_in_joint_order() -> None:
    robot = _robot(
        BaseType.PLANAR,
        BaseMotion.ROTATIONAL,
        [JointKind.REVOLUTE, JointKind.SPHERICAL, JointKind.NONACTUATED, JointKind.PRISMATIC],
    )
    robot.joints[0].limits = [(-0.5, 0.5)]
    layout = dof_layout(robot)
    assert layout.names == ["x", "y", "rz", "j0", "j1.theta", "j1.alpha", "j3"]
    assert layout.angular == [False, False, True, True, True, True, False]
    assert layout.dofs[3].lower == -0.5 and layout.dofs[3].upper == 0.5
    assert layout.dofs[4].lower == -math.pi
    assert layout.dofs[6].body == 4 and layout.dofs[6].joint == 3


def test_position_bounds_come_from_the_boundary() -> None:
    robot = _robot(BaseType.VOLUMETRIC, BaseMotion.TRANSLATIONAL, [])
    box = Boundary(shape=BoundaryShape.BOX, ranges=[(-1, 2), (-3, 4), (-5, 6)])
    assert dof_layout(robot, box).lower == [-1, -3, -5]
    sphere = Boundary(shape=BoundaryShape.SPHERE, center=[1, 1, 1], radius=2)
    assert dof_layout(robot, sphere).upper == [3, 3, 3]
    assert dof_layout(robot).lower == [-math.inf] * 3


def test_several_free_bodies_without_connections_are_each_a_base() -> None:
    two = MultiBody(
        kind=MultiBodyKind.ACTIVE,
        bodies=[
            Body(mesh="a.g", base_type=BaseType.PLANAR, base_motion=BaseMotion.TRANSLATIONAL),
            Body(mesh="a.g", base_type=BaseType.PLANAR, base_motion=BaseMotion.TRANSLATIONAL),
        ],
    )
    assert dof_layout(two).names == ["b0.x", "b0.y", "b1.x", "b1.y"]


def test_robot_layouts_skip_obstacles() -> None:
    env = Environment(
        multibodies=[
            MultiBody(kind=MultiBodyKind.PASSIVE, bodies=[Body(mesh="o.g")]),
            _robot(BaseType.PLANAR, BaseMotion.TRANSLATIONAL, []),
            _robot(BaseType.VOLUMETRIC, BaseMotion.ROTATIONAL, [JointKind.REVOLUTE]),
        ]
    )
    assert [layout.size for layout in robot_layouts(env)] == [2, 7]
    assert env.robot_indices == [1, 2]


def test_boundary_contains() -> None:
    box = Boundary(shape=BoundaryShape.BOX, ranges=[(0, 1), (0, 1)])
    assert box.contains((0.5, 0.5, 99.0)) and not box.contains((1.5, 0.5))
    circle = Boundary(shape=BoundaryShape.SPHERE, center=[0, 0], radius=1)
    assert circle.contains((0.6, 0.6)) and not circle.contains((0.8, 0.8))


def _roadmap(edges: list[tuple[int, int]], n: int) -> Roadmap:
    return Roadmap.from_arrays(np.arange(n) * 10, np.zeros((n, 2)), np.array(edges).reshape(-1, 2))


def test_edges_count_each_connected_pair_once() -> None:
    roadmap = _roadmap([(0, 1), (1, 0), (1, 2), (3, 4)], 6)
    assert roadmap.edge_count == 3
    assert roadmap.undirected_edges().tolist() == [[0, 1], [1, 2], [3, 4]]


def test_connected_components_are_numbered_by_first_node() -> None:
    roadmap = _roadmap([(4, 5), (0, 2), (2, 0)], 6)
    assert roadmap.connected_components().tolist() == [0, 1, 0, 2, 3, 3]
    assert roadmap.component_count == 4


def test_million_edge_components_are_fast_enough_to_compute() -> None:
    rng = np.random.default_rng(0)
    n = 100_000
    edges = rng.integers(0, n, size=(1_000_000, 2))
    roadmap = Roadmap.from_arrays(np.arange(n), np.zeros((n, 3)), edges)
    labels = roadmap.connected_components()
    assert labels.shape == (n,) and labels[0] == 0


def test_roadmap_rejects_edges_to_missing_nodes() -> None:
    with pytest.raises(ValueError, match="node rows"):
        _roadmap([(0, 7)], 3)


def test_equality_compares_arrays_by_value() -> None:
    a = Path(configs={0: np.array([[1.0, 2.0], [3.0, 4.0]])})
    b = Path(configs={0: np.array([[1.0, 2.0], [3.0, 4.0]])})
    c = Path(configs={0: np.array([[1.0, 2.0], [3.0, 5.0]])})
    assert a == b and a != c
    assert Query(waypoints={0: np.zeros((2, 3))}) != Query(waypoints={0: np.zeros((2, 2))})


def test_environment_equality_ignores_loaded_geometry() -> None:
    mesh = Mesh(vertices=np.eye(3), faces=[[0, 1, 2]])
    assert Environment(meshes={"a.g": mesh}, folder="/x") == Environment()


def test_recentring_offsets() -> None:
    mesh = Mesh(vertices=[[0, 0, 0], [2, 4, 6]], faces=np.zeros((0, 3)))
    assert recentring_offset(mesh, "com").tolist() == [-1, -2, -3]
    assert recentring_offset(mesh, "surface").tolist() == [-1, 0, -3]
    assert recentring_offset(mesh, "none").tolist() == [0, 0, 0]
