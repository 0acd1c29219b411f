"""The scene document, node positions, path poses and components, against values worked
out here by hand or from elementary matrices (not from the code under test)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tests.matrices import rot, trans
from vizmo.demo.scenes import arm, box_mesh, maze, narrow
from vizmo.kinematics.forward import body_transforms
from vizmo.model import (
    BaseMotion,
    BaseType,
    Body,
    Boundary,
    BoundaryShape,
    Environment,
    Joint,
    JointKind,
    Mesh,
    MultiBody,
    MultiBodyKind,
    Path,
    Query,
    QuerySet,
    Recenter,
    Roadmap,
    Transform,
)
from vizmo.scene import (
    SceneDocument,
    components_by_size,
    decode_path_frames,
    decode_roadmap,
    node_positions,
    path_buffer,
    path_poses,
    roadmap_buffer,
    scene_document,
)


def euler(rx: float, ry: float, rz: float) -> np.ndarray:
    m: np.ndarray = rot(2, rz) @ rot(1, ry) @ rot(0, rx)
    return m


def quaternion_matrix(x: float, y: float, z: float, w: float) -> np.ndarray:
    """The rotation of a unit quaternion given in three.js order."""
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def column_major(values: list[float]) -> np.ndarray:
    """A three.js Matrix4.fromArray: element (row, col) is values[col * 4 + row]."""
    return np.array(values).reshape(4, 4).T


OFFSET_MESH = Mesh(
    vertices=np.array([[1, 2, 3], [3, 2, 3], [1, 4, 3], [1, 2, 7]], float),
    faces=np.array([[0, 1, 2], [0, 2, 3], [0, 3, 1], [1, 3, 2]]),
)
"""A tetrahedron whose vertex mean is (1.5, 2.5, 4), away from the origin."""


def planar_arm(color: bool = True) -> Environment:
    """A fixed-base two-link planar arm: link k's frame is Rz(q_k) then 1 along x."""
    links = [
        Body(mesh="tet", base_type=BaseType.FIXED, transform=Transform(position=(0, 0, 1))),
        *[Body(mesh="tet", base_type=BaseType.JOINT, recenter=Recenter.NONE) for _ in range(2)],
    ]
    if color:
        links[0].color = (1.0, 0.0, 0.0, 0.5)
    links[1].texture = "wood.ppm"
    joints = [
        Joint(
            parent=k,
            child=k + 1,
            kind=JointKind.REVOLUTE,
            limits=[(-2.0, 2.0)],
            to_child=Transform(position=(1, 0, 0)),
        )
        for k in range(2)
    ]
    robot = MultiBody(kind=MultiBodyKind.ACTIVE, bodies=links, joints=joints)
    return Environment(multibodies=[robot], meshes={"tet": OFFSET_MESH})


def two_robots() -> Environment:
    """An obstacle between two free rigid robots (planar rotational, volumetric)."""
    planar = Body(mesh="tet", base_type=BaseType.PLANAR, base_motion=BaseMotion.ROTATIONAL)
    free = Body(mesh="box", base_type=BaseType.VOLUMETRIC, base_motion=BaseMotion.ROTATIONAL)
    wall = Body(mesh="box", transform=Transform(position=(5, 0, 0), rotation=(0, 0, 0.5)))
    return Environment(
        boundary=Boundary(shape=BoundaryShape.BOX, ranges=[(1, 3), (-2, 2), (-2, 2)]),
        multibodies=[
            MultiBody(kind=MultiBodyKind.ACTIVE, bodies=[planar]),
            MultiBody(kind=MultiBodyKind.PASSIVE, bodies=[wall]),
            MultiBody(kind=MultiBodyKind.ACTIVE, bodies=[free]),
        ],
        meshes={"tet": OFFSET_MESH, "box": box_mesh(1, 2, 3)},
    )


MEAN = np.array([1.5, 2.5, 4.0])


def test_body_order_and_names() -> None:
    demo = arm()
    doc = scene_document(demo.environment, queries=demo.queries)
    names = [b.name for b in doc.bodies]
    assert names == ["robot/0/0", "robot/0/1", "robot/0/2", "robot/0/3", "obstacle/0"]
    assert [(b.multibody, b.body) for b in doc.bodies] == [(0, 0), (0, 1), (0, 2), (0, 3), (1, 0)]
    assert [m.bodies for m in doc.multibodies] == [[0, 1, 2, 3], [4]]
    assert [m.robot for m in doc.multibodies] == [0, None]
    doc = scene_document(two_robots())
    assert [b.name for b in doc.bodies] == ["robot/0", "obstacle/0", "robot/1"]
    assert [m.robot for m in doc.multibodies] == [0, None, 1]
    demo = maze()
    names = [b.name for b in scene_document(demo.environment).bodies]
    assert names == ["robot/0"] + [f"obstacle/{k}" for k in range(len(names) - 1)]


def test_matrix_is_the_column_major_geometry_transform() -> None:
    env = planar_arm()
    q = [0.3, -0.7]
    doc = scene_document(env, queries=QuerySet(queries=[Query(waypoints={0: np.array([q])})]))
    base = trans(0, 0, 1)
    link1 = base @ rot(2, q[0]) @ trans(1, 0, 0)
    link2 = link1 @ rot(2, q[1]) @ trans(1, 0, 0)
    expected = [base @ trans(*-MEAN), link1, link2]  # links keep their vertices (-a(None))
    for body, matrix in zip(doc.bodies, expected, strict=True):
        assert np.allclose(column_major(body.matrix), matrix)
    placed = column_major(doc.bodies[0].matrix) @ np.append(OFFSET_MESH.vertices[3], 1)
    assert np.allclose(placed[:3], np.array([1, 2, 7]) - MEAN + (0, 0, 1))
    assert doc.bodies[0].matrix[12:15] == pytest.approx(list(-MEAN + (0, 0, 1)))


def test_free_base_matrix() -> None:
    demo = narrow()
    q = np.array([1.0, 2.0, 3.0, 0.4, -0.2, 1.1])
    doc = scene_document(
        demo.environment, queries=QuerySet(queries=[Query(waypoints={0: q[None]})])
    )
    assert np.allclose(column_major(doc.bodies[0].matrix), trans(1, 2, 3) @ euler(*q[3:]))
    assert np.allclose(column_major(doc.bodies[1].matrix), trans(0, -0.75, 0))
    assert doc.multibodies[0].configuration == q.tolist()


def test_looks_and_dofs() -> None:
    doc = scene_document(planar_arm())
    assert doc.bodies[0].color == [1.0, 0.0, 0.0, 0.5]
    assert len(doc.bodies[1].color) == 4
    assert doc.bodies[1].texture == "wood.ppm" and doc.bodies[0].texture is None
    robot = doc.multibodies[0]
    assert [(d.name, d.kind, d.lower, d.upper, d.unit) for d in robot.dofs] == [
        ("j0", "joint", -2.0, 2.0, "radian"),
        ("j1", "joint", -2.0, 2.0, "radian"),
    ]
    assert robot.kind == "active" and not robot.moving
    doc = scene_document(two_robots())
    assert [d.name for d in doc.multibodies[2].dofs] == ["x", "y", "z", "rx", "ry", "rz"]
    assert doc.multibodies[1].dofs == [] and doc.multibodies[1].configuration is None


def test_unbounded_dofs_serialize_as_null() -> None:
    env = narrow().environment
    env.boundary = None
    doc = scene_document(env)
    assert doc.boundary is None
    assert doc.multibodies[0].dofs[0].lower is None
    text = doc.model_dump_json()
    assert "Infinity" not in text
    assert SceneDocument.model_validate_json(text) == doc


def test_current_configuration_sources() -> None:
    env = two_robots()
    rest = scene_document(env)
    # zeros clipped into the boundary: x in [1, 3]
    assert rest.multibodies[0].configuration == [1.0, 0.0, 0.0]
    assert rest.multibodies[2].configuration == [1.0, 0, 0, 0, 0, 0]
    roadmap = Roadmap.from_arrays(np.array([5, 6]), np.array([[2.0, 1, 0.5], [3, 1, 0]]))
    path = Path(configs={1: np.array([[2.5, 0, 0, 0, 0, 0.2], [3, 0, 0, 0, 0, 0]])})
    queries = QuerySet(
        queries=[
            Query(waypoints={1: np.array([[1.5, 1, 1, 0, 0, 0], [2, 0, 0, 0, 0, 0]])}),
            Query(waypoints={0: np.array([[2.9, -1, 0.1], [2, 0, 0]])}),
        ]
    )
    doc = scene_document(env, roadmap=roadmap)
    assert doc.multibodies[0].configuration == [2.0, 1.0, 0.5]
    doc = scene_document(env, roadmap=roadmap, path=path)
    assert doc.multibodies[0].configuration == [2.0, 1.0, 0.5]
    assert doc.multibodies[2].configuration == [2.5, 0, 0, 0, 0, 0.2]
    doc = scene_document(env, roadmap=roadmap, path=path, queries=queries)
    assert doc.multibodies[0].configuration == [2.9, -1, 0.1]
    assert doc.multibodies[2].configuration == [1.5, 1, 1, 0, 0, 0]
    expected = trans(2.9, -1, 0) @ rot(2, 0.1) @ trans(*-MEAN)
    assert np.allclose(column_major(doc.bodies[0].matrix), expected)
    assert doc.queries[1].waypoints == {0: [[2.9, -1, 0.1], [2, 0, 0]]}


def test_bounds_and_meshes() -> None:
    demo = arm()
    start = demo.queries.queries[0].waypoints[0][0]
    env = demo.environment
    corners = []
    for b, body in enumerate(env.multibodies[0].bodies):
        mesh = env.meshes[body.mesh]
        frame = body_transforms(env.multibodies[0], start)[0, b]
        local = mesh.vertices - mesh.vertices.mean(axis=0)
        corners.append(local @ frame[:3, :3].T + frame[:3, 3])
    corners.append(env.meshes["table.g"].vertices + (2.0, 0.0, -1.0))
    stacked = np.concatenate(corners)
    doc = scene_document(env, queries=demo.queries)
    assert np.allclose(doc.bounds, [stacked.min(axis=0), stacked.max(axis=0)])
    assert [m.key for m in doc.meshes] == ["base.g", "link.g", "table.g"]
    assert (doc.meshes[1].vertex_count, doc.meshes[1].triangle_count) == (8, 12)
    assert np.allclose(doc.meshes[1].bounds, [[-0.5, -0.1, -0.1], [0.5, 0.1, 0.1]])
    assert doc.boundary is not None
    assert doc.boundary.shape == "box" and doc.boundary.dimension == 3
    assert doc.boundary.ranges == [[-5, 5], [-5, 5], [-3, 5]]


def test_bounds_fall_back_to_the_boundary() -> None:
    env = Environment(boundary=Boundary(shape=BoundaryShape.SPHERE, center=[1, 2], radius=3))
    doc = scene_document(env)
    assert doc.bounds == [[-2, -1, 0], [4, 5, 0]]
    assert doc.bodies == [] and doc.meshes == []


def test_node_positions_of_free_bases() -> None:
    configs = np.array([[1.0, 2, 3, 0.5, 0.2, -1], [-4, 0, 1, 3, 0, 0]])
    assert np.allclose(node_positions(narrow().environment, 0, configs), configs[:, :3])
    planar = np.array([[1.0, -2.0], [0.5, 3.5]])
    assert np.allclose(node_positions(maze().environment, 0, planar), [[1.0, -2, 0], [0.5, 3.5, 0]])
    joints = np.array([[0.5, -1, 2, 0.1, 0.2, 0.3, 1, 1, 1]])
    assert np.allclose(node_positions(arm().environment, 0, joints), [[0.5, -1, 2]])


def test_node_positions_of_a_fixed_arm_follow_the_end() -> None:
    q = np.array([[0.0, 0.0], [math.pi / 2, 0.0], [0.3, -1.1]])
    a, b = q[:, 0], q[:, 0] + q[:, 1]
    expected = np.stack([np.cos(a) + np.cos(b), np.sin(a) + np.sin(b), np.ones(3)], axis=1)
    assert np.allclose(node_positions(planar_arm(), 0, q), expected)
    with pytest.raises(ValueError, match="robot 1 does not exist"):
        node_positions(planar_arm(), 1, q)


def test_components_by_size() -> None:
    edges = np.array([[1, 2], [2, 1], [3, 2], [0, 5], [6, 7], [7, 6]])
    roadmap = Roadmap.from_arrays(np.arange(10, 18), np.zeros((8, 1)), edges)
    numbers = components_by_size(roadmap)
    assert numbers.dtype == np.uint32
    assert numbers.tolist() == [1, 0, 0, 0, 3, 1, 2, 2]
    empty = Roadmap.from_arrays(np.zeros(0, np.int64), np.zeros((0, 2)))
    assert components_by_size(empty).shape == (0,)


def test_components_by_size_against_a_reference() -> None:
    """Many components of few distinct sizes, so that ties need the smallest-row rule."""
    rng = np.random.default_rng(3)
    n = 300
    edges = rng.integers(0, n, size=(120, 2))
    roadmap = Roadmap.from_arrays(np.arange(n), np.zeros((n, 1)), edges)
    groups: dict[int, set[int]] = {v: {v} for v in range(n)}
    for a, b in edges.tolist():
        if groups[a] is not groups[b]:
            merged = groups[a] | groups[b]
            for v in merged:
                groups[v] = merged
    unique = {min(g): g for g in groups.values()}
    ranked = sorted(unique.values(), key=lambda g: (-len(g), min(g)))
    expected = np.empty(n, np.int64)
    for number, group in enumerate(ranked):
        expected[list(group)] = number
    assert components_by_size(roadmap).tolist() == expected.tolist()


def test_scene_roadmap_and_path() -> None:
    env = maze().environment
    configs = np.array([[0.0, 0], [1, 0], [2, 0], [3, 3], [4, 4]])
    edges = np.array([[0, 1], [1, 0], [1, 2], [3, 4]])
    roadmap = Roadmap.from_arrays(np.array([10, 11, 12, 13, 14]), configs, edges)
    path = Path(
        configs={0: configs[[0, 1, 2]]},
        node_ids={0: np.array([10, -1, 12])},
    )
    doc = scene_document(env, roadmap=roadmap, path=path)
    assert doc.roadmap is not None and doc.path is not None
    assert (doc.roadmap.nodes, doc.roadmap.edges, doc.roadmap.components) == (5, 3, 2)
    assert doc.roadmap.component_sizes == [3, 2]
    assert doc.roadmap.path_nodes == doc.roadmap.path_sequence == [0, 2]
    assert doc.roadmap.path_edges == []  # no edge joins nodes 0 and 2
    assert (doc.path.robots, doc.path.frames, doc.path.node_ids) == ([0], 3, [10, -1, 12])
    assert not doc.path.link_poses
    alone = scene_document(env, roadmap=roadmap).roadmap
    assert alone is not None and alone.path_nodes == []
    # A path file that names no nodes: the nodes it passes through, not those it passes near.
    between = np.array([[0.0, 0], [0.5, 0], [1, 0], [2, 1e-3], [3, 3]])
    matched = scene_document(env, roadmap=roadmap, path=Path(configs={0: between})).roadmap
    assert matched is not None and matched.path_nodes == [0, 1, 3]
    # (0 1) is the first connected pair; no edge joins 1 and 3
    assert (matched.path_sequence, matched.path_edges) == ([0, 1, 3], [0])
    back = Path(configs={0: configs[[2, 2, 1, 0, 1]]})
    walked = scene_document(env, roadmap=roadmap, path=back).roadmap
    assert walked is not None
    assert (walked.path_nodes, walked.path_sequence) == ([0, 1, 2], [2, 1, 0, 1])
    assert walked.path_edges == [1, 0, 0]
    with pytest.raises(ValueError, match="robot 2 does not exist"):
        scene_document(env, roadmap=Roadmap.from_arrays(np.array([1]), configs[:1], robot=2))


def test_roadmap_buffer() -> None:
    env = planar_arm()
    q = np.array([[0.0, 0.0], [math.pi / 2, 0], [0.1, 0.2], [1, 1]])
    roadmap = Roadmap.from_arrays(np.arange(4), q, np.array([[0, 1], [1, 0], [3, 2]]))
    positions, edges, components = decode_roadmap(roadmap_buffer(env, roadmap))
    assert np.allclose(positions[:2], [[2, 0, 1], [0, 2, 1]], atol=1e-6)
    assert edges.tolist() == [[0, 1], [2, 3]]
    assert components.tolist() == [0, 0, 1, 1]


def test_path_poses_reproduce_the_geometry_transforms() -> None:
    demo = arm()
    env = demo.environment
    frames = np.array(
        [
            [0.0, 0, 1, 0, 0, 0, 0, 0, 0],
            [1.0, 0.5, 1.5, 0.3, -0.4, 2.0, 0.5, -0.5, 0.5],
            [-1.0, 2, 0, 3.0, 1.2, -2.5, 1, 2, -2],
        ]
    )
    poses = path_poses(env, Path(configs={0: frames}))
    assert poses.shape == (3, 5, 7)
    transforms = body_transforms(env.multibodies[0], frames)  # box meshes: vertex mean 0
    for t in range(3):
        for b in range(4):
            position, quaternion = poses[t, b, :3], poses[t, b, 3:]
            assert np.allclose(position, transforms[t, b, :3, 3])
            assert np.linalg.norm(quaternion) == pytest.approx(1.0)
            assert np.allclose(quaternion_matrix(*quaternion), transforms[t, b, :3, :3])
        assert np.allclose(poses[t, 4], [2, 0, -1, 0, 0, 0, 1])
    rotated = poses[1, 0, 3:]
    assert np.allclose(quaternion_matrix(*rotated), euler(0.3, -0.4, 2.0)[:3, :3])
    decoded = decode_path_frames(path_buffer(env, Path(configs={0: frames})))
    assert np.allclose(decoded, poses, atol=1e-6)


def test_path_poses_include_recentring_and_rest() -> None:
    env = two_robots()
    frames = np.array([[1.0, 0, 0], [2, 1, math.pi / 2], [3, 1, math.pi]])
    poses = path_poses(env, Path(configs={0: frames}))
    assert poses.shape == (3, 3, 7)
    for t, (x, y, a) in enumerate(frames):
        expected = trans(x, y, 0) @ rot(2, a) @ trans(*-MEAN)
        assert np.allclose(poses[t, 0, :3], expected[:3, 3])
        assert np.allclose(quaternion_matrix(*poses[t, 0, 3:]), expected[:3, :3])
    wall = poses[:, 1]
    assert np.allclose(wall[:, :3], [5, 0, 0])
    assert np.allclose(wall[:, 3:], [0, 0, math.sin(0.25), math.cos(0.25)])
    assert np.allclose(poses[:, 2], [1, 0, 0, 0, 0, 0, 1])  # robot 1 at rest: x clipped to 1
    held = path_poses(env, Path(configs={0: frames, 1: np.array([[2.0, 1, 1, 0, 0, 0]])}))
    assert np.allclose(held[:, 2, :3], [2, 1, 1])
    given = path_poses(env, Path(configs={0: frames}), rest={1: [3.0, 0, -1, 0, 0, 0]})
    assert np.allclose(given[:, 2, :3], [3, 0, -1])
    with pytest.raises(ValueError, match="moves robots \\[4\\]"):
        path_poses(env, Path(configs={4: frames}))


def test_path_poses_of_link_poses() -> None:
    env = planar_arm()
    links = np.zeros((2, 3, 6))
    links[1, 0] = [1, 2, 3, 0, 0, math.pi / 2]
    links[1, 2] = [0, 0, 1, math.pi / 2, 0, 0]
    path = Path(link_poses=links)
    poses = path_poses(env, path)
    first = trans(1, 2, 3) @ rot(2, math.pi / 2) @ trans(*-MEAN)
    assert np.allclose(poses[1, 0, :3], first[:3, 3])
    assert np.allclose(quaternion_matrix(*poses[1, 0, 3:]), first[:3, :3])
    assert np.allclose(poses[1, 2], [0, 0, 1, math.sin(math.pi / 4), 0, 0, math.cos(math.pi / 4)])
    assert np.allclose(poses[0, 1], [0, 0, 0, 0, 0, 0, 1])
    doc = scene_document(env, path=path)
    assert doc.path is not None
    assert (doc.path.robots, doc.path.frames, doc.path.link_poses) == ([0], 2, True)
    with pytest.raises(ValueError, match="poses 2 links, the robots have 3 bodies"):
        path_poses(env, Path(link_poses=np.zeros((1, 2, 6))))
