"""The resolved scene document: everything the viewer needs to lay out a problem, as plain
JSON-friendly models (the API serializes them and the client's TypeScript types come from
their schema). Heavy arrays (meshes, roadmaps, path frames) travel as binary buffers instead,
see :mod:`vizmo.scene.buffers`; the document gives their counts.
"""

from __future__ import annotations

import math

import numpy as np
from pydantic import BaseModel, Field
from scipy.spatial import cKDTree

from vizmo.collision.world import body_name, multibody_names
from vizmo.kinematics.forward import KinematicTree, geometry_transforms, recentring_offsets
from vizmo.model.arrays import FloatArray
from vizmo.model.dofs import Dof, DofKind, dof_layout
from vizmo.model.environment import Boundary, BoundaryShape, Environment, MultiBodyKind
from vizmo.model.roadmap import Roadmap
from vizmo.model.sequences import Path, QuerySet
from vizmo.scene.positions import (
    check_path_robots,
    components_by_size,
    rest_configuration,
    robot_multibody,
)

DEFAULT_ROBOT_COLOR = (0.2, 0.5, 0.9, 1.0)
DEFAULT_OBSTACLE_COLOR = (0.6, 0.6, 0.6, 1.0)


class SceneBoundary(BaseModel):
    """The environment's boundary."""

    shape: BoundaryShape = Field(description="box or sphere (a circle in 2D).")
    dimension: int = Field(description="2 or 3.")
    ranges: list[list[float]] = Field(description="Box only: [low, high] per axis.")
    center: list[float] = Field(description="Sphere only: its centre.")
    radius: float = Field(description="Sphere only: its radius.")


class SceneDof(BaseModel):
    """One entry of a robot's configuration."""

    name: str = Field(description="Short name, e.g. x, rz, j0, b1.x, j2.theta.")
    kind: DofKind = Field(description="position, rotation or joint.")
    lower: float | None = Field(description="Lower bound; null when unbounded.")
    upper: float | None = Field(description="Upper bound; null when unbounded.")
    unit: str = Field(description="length or radian.")


class SceneBody(BaseModel):
    """One drawn body: its mesh, looks and placement."""

    name: str = Field(description="The collision-world name, e.g. robot/0/2 or obstacle/3.")
    multibody: int = Field(description="Index of the multibody in the document's multibodies.")
    body: int = Field(description="Index of the body within its multibody.")
    mesh: str = Field(description="Key of the body's mesh in the document's meshes.")
    color: list[float] = Field(description="[r, g, b, a] in [0, 1].")
    texture: str | None = Field(description="Texture file named by the environment, if any.")
    matrix: list[float] = Field(
        description="The 4x4 matrix placing the mesh at the current configuration, 16 numbers "
        "column-major (three.js Matrix4.fromArray)."
    )


class SceneMultiBody(BaseModel):
    """A robot or an obstacle and the bodies it is made of."""

    index: int = Field(description="Index in the environment's multibodies.")
    kind: MultiBodyKind = Field(description="active (a robot), passive, internal or surface.")
    label: str | None = Field(description="The environment's label, if any.")
    moving: bool = Field(description="A moving obstacle (animated, never planned for).")
    robot: int | None = Field(description="Robot index (among the robots); null for obstacles.")
    bodies: list[int] = Field(description="Indices of its bodies in the document's bodies.")
    obstacle: int | None = Field(
        description="Obstacle index (among the obstacles, as in obstacle/k); null for robots."
    )
    dofs: list[SceneDof] = Field(
        description="Robots and moving obstacles: the DOFs in configuration order."
    )
    configuration: list[float] | None = Field(
        description="The configuration the bodies' matrices show: a robot's, or a moving "
        "obstacle's at the path's first frame; null for an obstacle at rest."
    )


class SceneMesh(BaseModel):
    """A mesh the bodies use; its vertices and triangles come as a mesh buffer."""

    key: str = Field(description="The mesh name bodies use (fetch its buffer by this key).")
    vertex_count: int = Field(description="V of the mesh buffer.")
    triangle_count: int = Field(description="F of the mesh buffer.")
    bounds: list[list[float]] = Field(description="[[min x y z], [max x y z]] of its vertices.")


class SceneQuery(BaseModel):
    """One query: start and goals per robot."""

    waypoints: dict[int, list[list[float]]] = Field(
        description="Robot index -> its waypoints (start first, then the goals in order)."
    )


class SceneRoadmap(BaseModel):
    """The roadmap shown; nodes and edges come as roadmap buffers."""

    robot: int = Field(description="The robot the roadmap is for.")
    nodes: int = Field(description="Node count (N of the roadmap buffers).")
    edges: int = Field(description="Connected pairs, each once (E of the roadmap buffer).")
    components: int = Field(description="Number of connected components.")
    component_sizes: list[int] = Field(description="Node count per component, largest first.")
    path_nodes: list[int] = Field(
        description="Sorted rows of the nodes the path stands on; empty without a path."
    )
    path_sequence: list[int] = Field(
        description="The rows of the nodes the path stands on in the path's order (a node "
        "held for several frames once); empty without a path."
    )
    path_edges: list[int] = Field(
        description="Rows of the roadmap buffer's edge pairs the path runs along, in its order."
    )


class ScenePath(BaseModel):
    """The path shown; its frames come as a path frames buffer."""

    robots: list[int] = Field(description="The robots the path moves.")
    obstacles: list[int] = Field(
        description="The moving obstacles the path moves too (obstacle indices): each has "
        "its own frames, played on the path's clock."
    )
    frames: int = Field(description="Frame count (T of the path frames buffer).")
    node_ids: list[int] | None = Field(
        description="Roadmap node id of each of the robots' frames (-1 between nodes), if the "
        "path names them."
    )
    link_poses: bool = Field(description="The frames are legacy per-link poses.")


class SceneDocument(BaseModel):
    """Everything the viewer lays out, at the robots' current configurations."""

    boundary: SceneBoundary | None = Field(description="Where configurations must stay.")
    bounds: list[list[float]] = Field(
        description="[[min x y z], [max x y z]] of every body at the current configuration "
        "(the boundary's box when there are no bodies), to frame the camera."
    )
    bodies: list[SceneBody] = Field(description="Every body, multibody after multibody.")
    multibodies: list[SceneMultiBody] = Field(description="In environment order.")
    meshes: list[SceneMesh] = Field(description="The meshes the bodies use, by first use.")
    queries: list[SceneQuery] = Field(description="The queries, in file order.")
    roadmap: SceneRoadmap | None = Field(description="The roadmap shown, if any.")
    path: ScenePath | None = Field(description="The path shown, if any.")


def current_configurations(
    environment: Environment,
    *,
    queries: QuerySet | None = None,
    roadmap: Roadmap | None = None,
    path: Path | None = None,
) -> dict[int, FloatArray]:
    """Robot index -> the (D,) configuration a scene shows it at: the first waypoint of the
    first query that gives the robot, else the path's first frame, else the roadmap's first
    node, else its rest configuration."""
    out: dict[int, FloatArray] = {}
    for robot, multibody in enumerate(environment.robots):
        candidates = [q.waypoints.get(robot) for q in (queries.queries if queries else [])]
        candidates.append(path.configs.get(robot) if path else None)
        if roadmap is not None and roadmap.robot == robot:
            candidates.append(roadmap.configs)
        found = next((c for c in candidates if c is not None and len(c)), None)
        layout = dof_layout(multibody, environment.boundary)
        out[robot] = rest_configuration(layout) if found is None else np.array(found[0])
    return out


def _bound(value: float) -> float | None:
    return value if math.isfinite(value) else None


def _scene_dof(dof: Dof) -> SceneDof:
    return SceneDof(
        name=dof.name,
        kind=dof.kind,
        lower=_bound(dof.lower),
        upper=_bound(dof.upper),
        unit=dof.unit,
    )


def _scene_boundary(boundary: Boundary) -> SceneBoundary:
    return SceneBoundary(
        shape=boundary.shape,
        dimension=boundary.dimension,
        ranges=[list(r) for r in boundary.ranges],
        center=list(boundary.center),
        radius=boundary.radius,
    )


def _world_bounds(matrices: np.ndarray, boxes: np.ndarray) -> FloatArray | None:
    """(2, 3) box around (K, 2, 3) local boxes placed by (K, 4, 4) matrices (each box's
    eight corners transformed); None for no boxes."""
    if len(boxes) == 0:
        return None
    pick = np.array([[i >> 2 & 1, i >> 1 & 1, i & 1] for i in range(8)])
    corners = boxes[:, pick, [0, 1, 2]]
    world = np.einsum("kij,kcj->kci", matrices[:, :3, :3], corners) + matrices[:, None, :3, 3]
    return np.stack([world.min(axis=(0, 1)), world.max(axis=(0, 1))])


def _scene_bounds(environment: Environment, matrices: np.ndarray) -> list[list[float]]:
    bodies = [b for m in environment.multibodies for b in m.bodies]
    meshes = [environment.meshes[b.mesh] for b in bodies]
    keep = [i for i, mesh in enumerate(meshes) if len(mesh.vertices)]
    boxes = np.array([meshes[i].bounds for i in keep]).reshape(-1, 2, 3)
    bounds = _world_bounds(matrices[keep], boxes)
    if bounds is None and environment.boundary is not None:
        ranges = environment.boundary.position_ranges()
        bounds = np.zeros((2, 3))
        bounds[:, : len(ranges)] = np.array(ranges).T
    box: list[list[float]] = (np.zeros((2, 3)) if bounds is None else bounds).tolist()
    return box


NODE_MATCH = 1e-6
"""How close a path frame must be to a roadmap node to count as passing through it."""


def path_node_sequence(roadmap: Roadmap, path: Path) -> np.ndarray:
    """The roadmap rows the path stands on, in the path's order (a node held for several
    frames once): by the node ids it names, or, for path files that name none (PMPL's
    ``.path`` cannot), the nodes whose configurations the path passes through: a PRM path
    runs from node to node, interpolated between."""
    none = np.zeros(0, np.int64)
    ids = path.node_ids.get(roadmap.robot) if path.node_ids else None
    if roadmap.node_count == 0:
        return none
    if ids is not None:
        order = np.argsort(roadmap.ids, kind="stable")
        at = np.minimum(np.searchsorted(roadmap.ids[order], ids), roadmap.node_count - 1)
        found = (ids >= 0) & (roadmap.ids[order][at] == ids)
        rows: np.ndarray = order[at][found]
    else:
        frames = path.configs.get(roadmap.robot)
        if frames is None or len(frames) == 0 or frames.shape[1] != roadmap.configs.shape[1]:
            return none
        distance, near = cKDTree(roadmap.configs).query(frames, distance_upper_bound=NODE_MATCH)
        rows = np.asarray(near)[np.isfinite(distance)]
    if len(rows) == 0:
        return none
    keep = np.concatenate([[True], rows[1:] != rows[:-1]])
    return np.asarray(rows[keep], np.int64)


def path_edge_rows(roadmap: Roadmap, sequence: np.ndarray) -> np.ndarray:
    """Rows of the connected pairs (``Roadmap.undirected_edges`` order, as the roadmap
    buffer's) between consecutive nodes of a path's node sequence, in path order; a step
    between nodes that no edge joins is left out."""
    pairs = roadmap.undirected_edges()
    if len(sequence) < 2 or len(pairs) == 0:
        return np.zeros(0, np.int64)
    steps = np.sort(np.stack([sequence[:-1], sequence[1:]], axis=1), axis=1)
    n = roadmap.node_count
    keys = pairs[:, 0] * n + pairs[:, 1]
    wanted = steps[:, 0] * n + steps[:, 1]
    at = np.minimum(np.searchsorted(keys, wanted), len(keys) - 1)
    return np.asarray(at[keys[at] == wanted], np.int64)


def _scene_roadmap(roadmap: Roadmap, path: Path | None) -> SceneRoadmap:
    components = components_by_size(roadmap)
    sizes = np.bincount(components) if len(components) else np.zeros(0, np.int64)
    sequence = np.zeros(0, np.int64) if path is None else path_node_sequence(roadmap, path)
    return SceneRoadmap(
        robot=roadmap.robot,
        nodes=roadmap.node_count,
        edges=roadmap.edge_count,
        components=len(sizes),
        component_sizes=sizes.tolist(),
        path_nodes=np.unique(sequence).tolist(),
        path_sequence=sequence.tolist(),
        path_edges=path_edge_rows(roadmap, sequence).tolist(),
    )


def _scene_path(environment: Environment, path: Path, roadmap: Roadmap | None) -> ScenePath:
    """The path's summary; its node ids are the roadmap robot's when there is a roadmap,
    otherwise those of the lowest robot that has some."""
    node_ids = None
    if path.node_ids:
        robot = roadmap.robot if roadmap is not None else min(path.node_ids)
        ids = path.node_ids.get(robot)
        node_ids = None if ids is None else ids.tolist()
    if path.link_poses is not None:
        robots = list(range(len(environment.robots)))
    else:
        robots = sorted(r for r, configs in path.configs.items() if len(configs))
    return ScenePath(
        robots=robots,
        obstacles=sorted(k for k, configs in path.obstacles.items() if len(configs)),
        frames=path.frame_count,
        node_ids=node_ids,
        link_poses=path.link_poses is not None,
    )


def scene_document(
    environment: Environment,
    *,
    queries: QuerySet | None = None,
    roadmap: Roadmap | None = None,
    path: Path | None = None,
) -> SceneDocument:
    """The document of an environment (its meshes loaded) with what is shown over it. Robots
    stand at :func:`current_configurations`, obstacles at rest or, those the path moves, at
    its first frame."""
    if roadmap is not None:
        robot_multibody(environment, roadmap.robot)
    if path is not None:
        check_path_robots(environment, path)
    configurations = current_configurations(
        environment, queries=queries, roadmap=roadmap, path=path
    )
    first_frames = {k: c[0] for k, c in (path.obstacles if path else {}).items() if len(c)}
    robot_of = {row: k for k, row in enumerate(environment.robot_indices)}
    obstacle_of = {row: k for k, row in enumerate(environment.obstacle_indices)}
    names = multibody_names(environment)
    bodies: list[SceneBody] = []
    multibodies: list[SceneMultiBody] = []
    placed: list[np.ndarray] = []
    for index, multibody in enumerate(environment.multibodies):
        tree = KinematicTree(multibody)
        robot, obstacle = robot_of.get(index), obstacle_of.get(index, -1)
        posed = configurations[robot] if robot is not None else first_frames.get(obstacle)
        transforms = tree.rest_transforms() if posed is None else tree.transforms(posed)
        dofs: list[SceneDof] = []
        if multibody.has_dofs:
            dofs = [_scene_dof(d) for d in dof_layout(multibody, environment.boundary).dofs]
        configuration = None if posed is None else posed.tolist()
        matrices = geometry_transforms(
            transforms[0], recentring_offsets(multibody, environment.meshes)
        )
        placed.append(matrices)
        default = DEFAULT_OBSTACLE_COLOR if robot is None else DEFAULT_ROBOT_COLOR
        first = len(bodies)
        bodies += [
            SceneBody(
                name=body_name(names[index], multibody, b),
                multibody=index,
                body=b,
                mesh=body.mesh,
                color=list(body.color or default),
                texture=body.texture,
                matrix=matrices[b].flatten(order="F").tolist(),
            )
            for b, body in enumerate(multibody.bodies)
        ]
        multibodies.append(
            SceneMultiBody(
                index=index,
                kind=multibody.kind,
                label=multibody.label,
                moving=multibody.moving,
                robot=robot,
                obstacle=None if robot is not None else obstacle,
                bodies=list(range(first, len(bodies))),
                dofs=dofs,
                configuration=configuration,
            )
        )
    keys = list(dict.fromkeys(b.mesh for b in bodies))
    meshes = [
        SceneMesh(
            key=key,
            vertex_count=len(environment.meshes[key].vertices),
            triangle_count=len(environment.meshes[key].faces),
            bounds=environment.meshes[key].bounds.tolist(),
        )
        for key in keys
    ]
    all_matrices = np.concatenate(placed) if placed else np.zeros((0, 4, 4))
    return SceneDocument(
        boundary=None if environment.boundary is None else _scene_boundary(environment.boundary),
        bounds=_scene_bounds(environment, all_matrices),
        bodies=bodies,
        multibodies=multibodies,
        meshes=meshes,
        queries=[
            SceneQuery(waypoints={r: c.tolist() for r, c in q.waypoints.items()})
            for q in (queries.queries if queries else [])
        ],
        roadmap=None if roadmap is None else _scene_roadmap(roadmap, path),
        path=None if path is None else _scene_path(environment, path, roadmap),
    )
