"""Forward kinematics against transforms worked out by hand and against a plain per-config
reference built from elementary matrices (independent of the vectorized code)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tests.matrices import rot, trans
from vizmo.kinematics.dh import dh_matrix
from vizmo.kinematics.forward import (
    KinematicTree,
    body_transforms,
    environment_transforms,
    geometry_transforms,
    link_pose_transforms,
    recentring_offsets,
    transform_matrix,
)
from vizmo.model import (
    Body,
    DHParams,
    Environment,
    Joint,
    Mesh,
    MultiBody,
    Transform,
)


def placement(t: Transform) -> np.ndarray:
    (x, y, z), (ax, ay, az) = t.position, t.rotation
    m: np.ndarray = trans(x, y, z) @ rot(2, az) @ rot(1, ay) @ rot(0, ax)
    return m


def craig(alpha: float, a: float, d: float, theta: float) -> np.ndarray:
    m: np.ndarray = rot(0, alpha) @ trans(a, 0, 0) @ rot(2, theta) @ trans(0, 0, d)
    return m


def reference(multibody: MultiBody, q: np.ndarray) -> list[np.ndarray]:
    """One configuration, the documented way: bases in body order, then joints in order."""
    values = iter(q.tolist())
    placed: dict[int, np.ndarray] = {}
    for b in multibody.base_indices:
        body = multibody.bodies[b]
        if body.base_type in ("planar", "volumetric"):
            planar = body.base_type == "planar"
            x, y = next(values), next(values)
            z = 0.0 if planar else next(values)
            angles = [0.0, 0.0, 0.0]
            if body.base_motion == "rotational":
                angles = [0.0, 0.0, next(values)] if planar else [next(values) for _ in range(3)]
            placed[b] = trans(x, y, z) @ rot(2, angles[2]) @ rot(1, angles[1]) @ rot(0, angles[0])
        else:
            placed[b] = placement(body.transform)
    joint_values = [[next(values) for _ in range(j.kind.dof_count)] for j in multibody.joints]
    while len(placed) < len(multibody.bodies):
        for joint, v in zip(multibody.joints, joint_values, strict=True):
            if joint.parent not in placed or joint.child in placed:
                continue
            alpha, a, d, theta = joint.dh.alpha, joint.dh.a, joint.dh.d, joint.dh.theta
            if joint.kind == "revolute":
                theta = v[0]
            elif joint.kind == "prismatic":
                d = v[0]
            elif joint.kind == "spherical":
                theta, alpha = v
            local = placement(joint.to_dh) @ craig(alpha, a, d, theta) @ placement(joint.to_child)
            placed[joint.child] = placed[joint.parent] @ local
    return [placed[b] for b in range(len(multibody.bodies))]


def link(base_type: str = "joint", **extra: object) -> Body:
    return Body(mesh="link", base_type=base_type, **extra)


def robot(bodies: list[Body], joints: list[Joint]) -> MultiBody:
    return MultiBody(kind="active", bodies=bodies, joints=joints)


def test_dh_matrix_is_equation_2_1() -> None:
    alpha, a, d, theta = 0.3, 1.5, -0.4, 1.1
    ca, sa, ct, st = math.cos(alpha), math.sin(alpha), math.cos(theta), math.sin(theta)
    expected = np.array(
        [
            [ct, -st, 0, a],
            [st * ca, ct * ca, -sa, -sa * d],
            [st * sa, ct * sa, ca, ca * d],
            [0, 0, 0, 1],
        ]
    )
    assert np.allclose(dh_matrix(alpha, a, d, theta), expected)
    assert np.allclose(expected, craig(alpha, a, d, theta))
    batch = dh_matrix([alpha, 0.0], a, d, [theta, 0.0])
    assert batch.shape == (2, 4, 4) and np.allclose(batch[1], craig(0.0, a, d, 0.0))


def test_two_link_planar_arm() -> None:
    arm = robot(
        [link("fixed"), link(), link()],
        [
            Joint(parent=0, child=1, kind="revolute", limits=[(-math.pi, math.pi)]),
            Joint(
                parent=1,
                child=2,
                kind="revolute",
                limits=[(-math.pi, math.pi)],
                to_dh=Transform(position=(1.0, 0, 0)),
            ),
        ],
    )
    t = body_transforms(arm, [[math.pi / 2, -math.pi / 2], [0.0, math.pi / 2]])
    assert t.shape == (2, 3, 4, 4)
    assert np.allclose(t[:, 0], np.eye(4))
    # Elbow at (0, 1) pointing along +x; the tip of a 0.5 link is at (0.5, 1).
    assert np.allclose(t[0, 2, :3, 3], [0, 1, 0])
    assert np.allclose(t[0, 2] @ [0.5, 0, 0, 1], [0.5, 1, 0, 1])
    # Straight out, then bent up: elbow at (1, 0), tip at (1, 0.5).
    assert np.allclose(t[1, 2] @ [0.5, 0, 0, 1], [1, 0.5, 0, 1])


def test_three_link_arm_on_a_free_base() -> None:
    joints = [
        Joint(parent=i, child=i + 1, kind="revolute", dh=DHParams(a=1.0), limits=[(-3, 3)])
        for i in range(3)
    ]
    arm = robot([link("volumetric", base_motion="rotational"), link(), link(), link()], joints)
    q = np.array([1.0, 2.0, 3.0, 0.0, 0.0, math.pi / 2, 0.0, math.pi / 2, -math.pi / 2])
    t = body_transforms(arm, q)[0]
    # The base at (1, 2, 3) turned a quarter about z: its x axis is world +y.
    assert np.allclose(t[0, :3, 3], [1, 2, 3])
    assert np.allclose(t[0, :3, 0], [0, 1, 0])
    # Each joint sits a = 1 along the previous frame's x, then turns by its value about z.
    assert np.allclose(t[1, :3, 3], [1, 3, 3])
    assert np.allclose(t[2, :3, 3], [1, 4, 3])
    assert np.allclose(t[3, :3, 3], [0, 4, 3])
    assert np.allclose(t[3, :3, 0], [0, 1, 0])
    for body, expected in zip(t, reference(arm, q), strict=True):
        assert np.allclose(body, expected)


def test_prismatic_value_replaces_d() -> None:
    slider = robot(
        [link("fixed"), link()],
        [
            Joint(
                parent=0,
                child=1,
                kind="prismatic",
                dh=DHParams(alpha=-math.pi / 2, a=0.5, d=9.0),
                limits=[(0, 2)],
            )
        ],
    )
    t = body_transforms(slider, [[0.0], [1.5]])
    # alpha = -pi/2 turns the joint's z axis onto the parent's +y.
    assert np.allclose(t[0, 1, :3, 3], [0.5, 0, 0])
    assert np.allclose(t[1, 1, :3, 3], [0.5, 1.5, 0])


def test_spherical_values_replace_theta_and_alpha() -> None:
    ball = robot(
        [link("fixed"), link()],
        [
            Joint(
                parent=0,
                child=1,
                kind="spherical",
                dh=DHParams(a=1.0, d=0.5, alpha=7.0, theta=7.0),
                limits=[(-3, 3), (-3, 3)],
            )
        ],
    )
    t = body_transforms(ball, [math.pi / 2, math.pi / 2])[0, 1]
    # RotX(pi/2) TransX(1) RotZ(pi/2) TransZ(0.5): origin at (1, -0.5, 0), x axis along +z.
    assert np.allclose(t[:3, 3], [1, -0.5, 0])
    assert np.allclose(t[:3, 0], [0, 0, 1])
    assert np.allclose(t, craig(math.pi / 2, 1.0, 0.5, math.pi / 2))


def test_fixed_base_sits_at_its_transform() -> None:
    place = Transform(position=(1.0, 2.0, 3.0), rotation=(0.0, 0.0, math.pi / 2))
    arm = robot(
        [link("fixed", transform=place), link()],
        [
            Joint(
                parent=0,
                child=1,
                kind="revolute",
                to_dh=Transform(position=(0.5, 0, 0)),
                to_child=Transform(position=(0.25, 0, 0)),
                limits=[(-3, 3)],
            )
        ],
    )
    tree = KinematicTree(arm)
    assert tree.size == 1
    t = tree.transforms([[0.0], [math.pi]])
    assert np.allclose(t[:, 0], placement(place))
    assert np.allclose(t[0, 1, :3, 3], [1, 2.75, 3])
    assert np.allclose(t[1, 1, :3, 3], [1, 2.25, 3])


def test_planar_and_translational_bases() -> None:
    planar = robot([link("planar", base_motion="rotational")], [])
    t = body_transforms(planar, [2.0, -1.0, math.pi / 2])[0, 0]
    assert np.allclose(t, trans(2, -1, 0) @ rot(2, math.pi / 2))
    sliding = robot([link("volumetric", base_motion="translational")], [])
    t = body_transforms(sliding, [1.0, 2.0, 3.0])[0, 0]
    assert np.allclose(t, trans(1, 2, 3))
    pair = robot([link("planar", base_motion="translational"), link("planar")], [])
    t = body_transforms(pair, [1.0, 2.0, 3.0, 4.0])[0]
    assert np.allclose(t[0, :3, 3], [1, 2, 0]) and np.allclose(t[1, :3, 3], [3, 4, 0])


def tree_robot(rng: np.random.Generator) -> MultiBody:
    """A branching tree with every joint kind, joints listed children-first."""

    def rand_transform() -> Transform:
        p, r = rng.uniform(-1, 1, 3), rng.uniform(-math.pi, math.pi, 3)
        return Transform(position=tuple(p), rotation=tuple(r))

    def joint(parent: int, child: int, kind: str) -> Joint:
        alpha, a, d, theta = rng.uniform(-1, 1, 4)
        return Joint(
            parent=parent,
            child=child,
            kind=kind,
            to_dh=rand_transform(),
            dh=DHParams(alpha=alpha, a=a, d=d, theta=theta),
            to_child=rand_transform(),
            limits=[(-3, 3), (-3, 3)] if kind == "spherical" else [(-3, 3)],
        )

    bodies = [link("volumetric", base_motion="rotational")] + [link() for _ in range(5)]
    joints = [
        joint(2, 5, "nonactuated"),
        joint(3, 4, "revolute"),
        joint(1, 2, "spherical"),
        joint(0, 3, "prismatic"),
        joint(0, 1, "revolute"),
    ]
    return robot(bodies, joints)


def test_vectorized_equals_per_configuration_reference() -> None:
    rng = np.random.default_rng(3)
    tree = tree_robot(rng)
    kinematics = KinematicTree(tree)
    assert kinematics.size == 6 + 1 + 2 + 1 + 1
    q = rng.uniform(-2, 2, (40, kinematics.size))
    batch = kinematics.transforms(q)
    for i in range(len(q)):
        assert np.allclose(batch[i], np.stack(reference(tree, q[i])), atol=1e-12)
        assert np.array_equal(kinematics.transforms(q[i])[0], batch[i])


def test_rest_pose_uses_body_transforms_and_stored_dh() -> None:
    place = Transform(position=(0.0, 1.0, 0.0), rotation=(0.1, 0.2, 0.3))
    mover = MultiBody(
        kind="passive",
        moving=True,
        bodies=[Body(mesh="m", base_type="volumetric", base_motion="rotational", transform=place)],
    )
    tree = KinematicTree(mover)
    assert np.allclose(tree.rest_transforms()[0, 0], placement(place))
    assert np.allclose(tree.transforms(np.zeros(6))[0, 0], np.eye(4))


def test_bad_input_is_rejected() -> None:
    arm = robot([link("fixed"), link()], [Joint(parent=0, child=1, kind="revolute")])
    with pytest.raises(ValueError, match=r"\(N, 1\)"):
        body_transforms(arm, np.zeros((3, 2)))
    orphan = robot([link("fixed"), link()], [])
    with pytest.raises(ValueError, match="hang on no joint"):
        KinematicTree(orphan)


def test_geometry_transforms_apply_the_recentring_offset() -> None:
    vertices = np.array([[0, 0, 0], [2, 0, 0], [0, 2, 0], [0, 0, 2.0]])
    meshes = {"link": Mesh(vertices=vertices, faces=[[0, 1, 2], [0, 1, 3]])}
    body = robot([link("planar", base_motion="rotational")], [])
    offsets = recentring_offsets(body, meshes)
    assert np.allclose(offsets, [[-0.5, -0.5, -0.5]])
    t = body_transforms(body, [[3.0, 0.0, math.pi / 2]])
    g = geometry_transforms(t, offsets)
    homogeneous = np.c_[vertices, np.ones(4)]
    assert np.allclose(homogeneous @ g[0, 0].T, (np.c_[vertices + offsets, np.ones(4)]) @ t[0, 0].T)
    # The vertex mean lands on the body's origin.
    assert np.allclose((homogeneous @ g[0, 0].T)[:, :3].mean(axis=0), [3, 0, 0])
    with pytest.raises(KeyError, match="not loaded"):
        recentring_offsets(robot([Body(mesh="other", base_type="fixed")], []), meshes)


def test_environment_transforms() -> None:
    block = Transform(position=(5.0, 0.0, 0.0))
    env = Environment(
        multibodies=[
            MultiBody(kind="passive", bodies=[Body(mesh="b", transform=block)]),
            robot([link("planar", base_motion="translational")], []),
            MultiBody(
                kind="passive",
                moving=True,
                bodies=[Body(mesh="b", base_type="planar", base_motion="translational")],
            ),
            robot([link("planar", base_motion="translational")], []),
        ]
    )
    out = environment_transforms(env, {1: [[1.0, 1.0], [2.0, 2.0]]}, {1: [[0.0, 3.0], [0.0, 4.0]]})
    assert sorted(out) == [0, 2, 3]
    assert out[0].shape == (2, 1, 4, 4) and np.allclose(out[0][:, 0], transform_matrix(block))
    assert np.allclose(out[3][:, 0, :3, 3], [[1, 1, 0], [2, 2, 0]])
    assert np.allclose(out[2][:, 0, :3, 3], [[0, 3, 0], [0, 4, 0]])
    with pytest.raises(ValueError, match="not moving"):
        environment_transforms(env, {}, {0: [[0.0]]})
    with pytest.raises(ValueError, match="same number"):
        environment_transforms(env, {0: np.zeros((2, 2)), 1: np.zeros((3, 2))})


def test_link_pose_transforms() -> None:
    poses = np.zeros((2, 3, 6))
    poses[1, 2] = [1, 2, 3, 0, 0, math.pi / 2]
    t = link_pose_transforms(poses)
    assert t.shape == (2, 3, 4, 4)
    assert np.allclose(t[0], np.eye(4))
    assert np.allclose(t[1, 2], trans(1, 2, 3) @ rot(2, math.pi / 2))
