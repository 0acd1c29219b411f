"""What of a scene is valid, for the viewer to mark: each frame of a path, with the bodies
in collision as rows of the scene document's ``bodies``, and each node and edge of a roadmap
(the ``roadmap_validity`` buffer). The caller holds the collision world: it serves one
thread at a time."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import numpy.typing as npt
from pydantic import BaseModel, Field

from vizmo.collision import BOUNDARY, CollisionWorld, check_batch, check_edges
from vizmo.collision.boxes import BoolArray
from vizmo.collision.world import body_name, multibody_names
from vizmo.model.arrays import FloatArray
from vizmo.model.environment import Environment
from vizmo.model.roadmap import Roadmap
from vizmo.model.sequences import Path
from vizmo.scene.buffers import encode_roadmap_validity
from vizmo.scene.positions import check_path_robots, obstacle_frames, robot_frames
from vizmo.scene.roadmap_index import RoadmapIndex


class PathValidity(BaseModel):
    """The validity of each frame of a path."""

    frames: int = Field(description="Frame count of the path.")
    valid: list[bool] = Field(description="Per frame: whether the configurations are valid.")
    colliding: list[list[int]] = Field(
        description="Per frame: sorted indices in the scene document's bodies of the bodies "
        "in collision, the robots' and those they touch (every body of a robot that leaves "
        "the boundary); empty when the frame is valid."
    )
    invalid: int = Field(description="How many frames are invalid.")


def body_rows(environment: Environment) -> dict[str, list[int]]:
    """Collision-world name -> rows of the scene document's bodies: each body by its name,
    and each multibody by its own name (all its bodies), which names a robot outside the
    boundary."""
    rows: dict[str, list[int]] = {}
    start = 0
    for name, multibody in zip(multibody_names(environment), environment.multibodies, strict=True):
        count = len(multibody.bodies)
        for b in range(count):
            rows[body_name(name, multibody, b)] = [start + b]
        rows.setdefault(name, list(range(start, start + count)))
        start += count
    return rows


def path_validity(
    world: CollisionWorld, path: Path, *, rest: Mapping[int, npt.ArrayLike] | None = None
) -> PathValidity:
    """Every frame checked with all robots: those the path does not move stand at
    ``rest[robot]`` (as in the path frames buffer), moving obstacles along their paths in
    the path (or at rest). A path of legacy per-link poses has no configurations to check:
    a ValueError."""
    environment = world.environment
    if path.link_poses is not None:
        raise ValueError(
            "the path gives legacy per-link poses, not configurations: its frames cannot be "
            "checked by configuration"
        )
    check_path_robots(environment, path)
    frames = path.frame_count
    if frames == 0:
        return PathValidity(frames=0, valid=[], colliding=[], invalid=0)
    configs: dict[int, FloatArray] = {}
    for robot in range(len(environment.robots)):
        rows = robot_frames(environment, path, robot, rest=rest)
        configs[robot] = np.broadcast_to(rows, (frames, rows.shape[1]))
    result = check_batch(world, configs, obstacle_frames(path))
    assert result.collisions is not None
    rows_of = body_rows(environment)
    # One list for every valid frame: per-frame lists here cost the garbage collector more
    # than the rest of the check (see NO_PAIRS); the model copies them anyway.
    none: list[int] = []
    colliding = [none] * frames
    for frame in np.flatnonzero(~result.valid).tolist():
        pairs = result.collisions[frame]
        named = {
            row for pair in pairs for name in pair if name != BOUNDARY for row in rows_of[name]
        }
        colliding[frame] = sorted(named)
    valid = result.valid.tolist()
    return PathValidity(frames=frames, valid=valid, colliding=colliding, invalid=valid.count(False))


def roadmap_validity(
    world: CollisionWorld, roadmap: Roadmap, index: RoadmapIndex | None = None
) -> tuple[BoolArray, BoolArray]:
    """(N,) validity of the nodes and (E,) of the edges, in the order of the roadmap
    buffer's pairs. An edge runs from its first node through its intermediate configurations
    (as the viewer draws it and the robot moves along it) to its second: each stretch goes to
    the local planner, and the edge is valid when all of them are. Only the edges between
    two valid nodes are checked; the others are invalid. The other robots take no part."""
    index = RoadmapIndex.of(roadmap) if index is None else index
    robot, configs = roadmap.robot, roadmap.configs
    nodes = check_batch(world, {robot: configs}, names=False).valid
    pairs = index.pairs
    edges: BoolArray = nodes[pairs[:, 0]] & nodes[pairs[:, 1]]
    open_edges = np.flatnonzero(edges)
    if len(open_edges):
        points, stretches = _edge_points(roadmap, index, open_edges)
        ends = np.cumsum(stretches + 1)
        last = np.zeros(len(points), bool)
        last[ends - 1] = True  # the second node of a pair: no stretch starts there
        starts, goals = points[~last], points[np.roll(~last, 1)]
        valid = check_edges(world, {robot: starts}, {robot: goals}).valid
        edges[open_edges] = np.logical_and.reduceat(valid, np.cumsum(stretches) - stretches)
    return nodes, edges


def _edge_points(
    roadmap: Roadmap, index: RoadmapIndex, pairs: np.ndarray
) -> tuple[FloatArray, np.ndarray]:
    """The configurations each of the pairs runs through, pair after pair (first node,
    intermediates, second node), and (len(pairs),) its stretch count (intermediates + 1)."""
    rows, counts = index.intermediate_rows(roadmap, pairs)
    sizes = counts + 2
    begins = np.cumsum(sizes) - sizes
    points = np.empty((int(sizes.sum()), roadmap.dof_count))
    points[begins] = roadmap.configs[index.pairs[pairs, 0]]
    points[begins + sizes - 1] = roadmap.configs[index.pairs[pairs, 1]]
    inner = np.repeat(begins + 1, counts) + (
        np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)
    )
    points[inner] = roadmap.intermediates[rows]
    return points, counts + 1


def roadmap_validity_buffer(
    world: CollisionWorld, roadmap: Roadmap, index: RoadmapIndex | None = None
) -> bytes:
    """The ``roadmap_validity`` buffer of a roadmap (see :func:`roadmap_validity`)."""
    return encode_roadmap_validity(*roadmap_validity(world, roadmap, index))
