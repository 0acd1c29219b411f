"""Where the viewer draws things: roadmap node positions, path body poses, components.

Everything is computed for all nodes or frames at once; the Python loops run over
multibodies and bodies only.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import numpy.typing as npt

from vizmo.collision.world import body_name
from vizmo.kinematics.forward import (
    KinematicTree,
    environment_transforms,
    geometry_transforms,
    link_pose_transforms,
    recentring_offsets,
)
from vizmo.kinematics.rotations import matrix_to_quaternion
from vizmo.model.arrays import FloatArray
from vizmo.model.dofs import DofLayout, dof_layout
from vizmo.model.environment import BaseType, Environment, MultiBody
from vizmo.model.roadmap import Roadmap
from vizmo.model.sequences import Path
from vizmo.scene.buffers import encode_path_frames, encode_roadmap


def robot_multibody(environment: Environment, robot: int) -> MultiBody:
    """Robot ``robot`` (its index among the robots), or a ValueError naming the count."""
    robots = environment.robots
    if not 0 <= robot < len(robots):
        raise ValueError(f"robot {robot} does not exist: the environment has {len(robots)}")
    return robots[robot]


def rest_configuration(layout: DofLayout) -> FloatArray:
    """The configuration shown when nothing gives one: zeros, clipped into the DOF bounds."""
    return np.clip(np.zeros(layout.size), layout.lower, layout.upper)


def robot_rest_configuration(environment: Environment, robot: int) -> FloatArray:
    layout = dof_layout(robot_multibody(environment, robot), environment.boundary)
    return rest_configuration(layout)


def anchor_body(tree: KinematicTree) -> int:
    """The body whose origin stands for a configuration: the root base when it moves (a
    planar or volumetric base), otherwise the last body of the chain, so that the nodes of a
    fixed-base arm spread out with its end effector."""
    root = tree.multibody.base_indices[0]
    if tree.multibody.bodies[root].base_type in (BaseType.PLANAR, BaseType.VOLUMETRIC):
        return root
    return tree.steps[-1].child if tree.steps else root


def node_positions(environment: Environment, robot: int, configs: npt.ArrayLike) -> FloatArray:
    """(N, 3) world positions of the anchor body (see :func:`anchor_body`) of robot
    ``robot`` at (N, D) configurations."""
    tree = KinematicTree(robot_multibody(environment, robot))
    q = np.asarray(configs, dtype=np.float64)
    if q.ndim != 2:
        raise ValueError(f"configurations must be (N, {tree.size}), got {q.shape}")
    return np.ascontiguousarray(tree.transforms(q)[:, anchor_body(tree), :3, 3])


def components_by_size(roadmap: Roadmap) -> npt.NDArray[np.uint32]:
    """(N,) component of each node, numbered by decreasing size: 0 is the largest, ties go
    to the component holding the smaller node row."""
    labels = roadmap.connected_components()
    if len(labels) == 0:
        return np.zeros(0, np.uint32)
    # connected_components numbers by first appearance, i.e. by smallest node row already.
    sizes = np.bincount(labels)
    order = np.argsort(-sizes, kind="stable")
    rank = np.empty(len(sizes), np.uint32)
    rank[order] = np.arange(len(sizes), dtype=np.uint32)
    ranked: npt.NDArray[np.uint32] = rank[labels]
    return ranked


def matrix_poses(matrices: npt.ArrayLike) -> FloatArray:
    """(..., 7) poses of (..., 4, 4) rigid transforms: position x y z, quaternion x y z w."""
    m = np.asarray(matrices, dtype=np.float64)
    wxyz = matrix_to_quaternion(m[..., :3, :3])
    out = np.empty(m.shape[:-2] + (7,))
    out[..., :3] = m[..., :3, 3]
    out[..., 3:6] = wxyz[..., 1:]
    out[..., 6] = wxyz[..., 0]
    return out


def check_path_robots(environment: Environment, path: Path) -> None:
    """A ValueError unless every robot the path moves exists, and every obstacle it moves is
    a moving obstacle with as many values per frame as it has DOFs."""
    count = len(environment.robots)
    unknown = sorted(set(path.configs) - set(range(count)))
    if unknown:
        raise ValueError(f"the path moves robots {unknown}, the environment has {count}")
    obstacles = environment.obstacles
    for k, configs in sorted(path.obstacles.items()):
        if not 0 <= k < len(obstacles) or not obstacles[k].moving:
            raise ValueError(f"the path moves obstacle {k}, which is not a moving obstacle")
        size = dof_layout(obstacles[k], environment.boundary).size
        if size == 0:
            raise ValueError(f"the path moves obstacle {k}, which has no DOFs to move")
        if configs.shape[1] != size:
            raise ValueError(
                f"the path gives obstacle {k} {configs.shape[1]} values a frame, it has {size} DOFs"
            )


def _held(configs: FloatArray, frames: int) -> FloatArray:
    """A sequence run to ``frames`` frames, its last configuration held."""
    missing = frames - len(configs)
    if missing <= 0:
        return configs
    return np.concatenate([configs, np.repeat(configs[-1:], missing, axis=0)])


def robot_frames(
    environment: Environment,
    path: Path,
    robot: int,
    *,
    rest: Mapping[int, npt.ArrayLike] | None = None,
) -> FloatArray:
    """(T, D) configurations of robot ``robot`` at each frame of a path of configurations;
    when its sequence ends early it stays where it stopped. (1, D) for a robot the path does
    not move: it stands at ``rest[robot]`` (default: :func:`rest_configuration`)."""
    configs = path.configs.get(robot)
    if configs is None or len(configs) == 0:
        fallback = (rest or {}).get(robot)
        if fallback is None:
            fallback = robot_rest_configuration(environment, robot)
        return np.asarray(fallback, np.float64).reshape(1, -1)
    return _held(configs, path.frame_count)


def obstacle_frames(path: Path) -> dict[int, FloatArray]:
    """Moving obstacle index -> (T, D) configurations at each frame of the path, for the
    obstacles the path moves (those it does not move stand at rest)."""
    frames = path.frame_count
    return {k: _held(c, frames) for k, c in sorted(path.obstacles.items()) if len(c)}


def _link_transforms(environment: Environment, path: Path) -> FloatArray | None:
    """(T, L, 4, 4) of a path's legacy per-link poses: the bodies of the robots, robot after
    robot; None for a path of configurations."""
    if path.link_poses is None:
        return None
    links = sum(len(m.bodies) for m in environment.robots)
    if path.link_poses.shape[1] != links:
        raise ValueError(
            f"the path poses {path.link_poses.shape[1]} links, the robots have {links} bodies"
        )
    return _held(link_pose_transforms(path.link_poses), path.frame_count)


def path_poses(
    environment: Environment, path: Path, *, rest: Mapping[int, npt.ArrayLike] | None = None
) -> FloatArray:
    """(T, B, 7) geometry poses (see :func:`matrix_poses`) of every body of every multibody,
    in environment order, at each path frame. Robots the path does not move stand at
    ``rest[robot]`` (default: :func:`rest_configuration`), obstacles at their rest pose
    unless the path moves them."""
    check_path_robots(environment, path)
    frames = path.frame_count
    links = _link_transforms(environment, path)
    robot_of = {row: k for k, row in enumerate(environment.robot_indices)}
    moved = obstacle_frames(path)
    obstacle_of = {row: k for k, row in enumerate(environment.obstacle_indices)}
    out = np.empty((frames, environment.body_count, 7))
    start = link = 0
    for index, multibody in enumerate(environment.multibodies):
        count = len(multibody.bodies)
        tree = KinematicTree(multibody)
        robot = robot_of.get(index)
        if robot is not None and links is not None:
            transforms = links[:, link : link + count]
            link += count
        elif robot is not None:
            transforms = tree.transforms(robot_frames(environment, path, robot, rest=rest))
        elif obstacle_of[index] in moved:
            transforms = tree.transforms(moved[obstacle_of[index]])
        else:
            transforms = tree.rest_transforms()
        offsets = recentring_offsets(multibody, environment.meshes)
        out[:, start : start + count] = matrix_poses(geometry_transforms(transforms, offsets))
        start += count
    return out


def posed_bodies(
    environment: Environment,
    robots: Mapping[int, FloatArray],
    moving: Mapping[int, FloatArray],
) -> tuple[list[str], FloatArray]:
    """The bodies of the robots (robot index -> (N, D)) and moving obstacles posed, named as
    in the scene document, and their (N, B, 16) geometry matrices, column-major (three.js
    order)."""
    transforms = environment_transforms(environment, robots, moving)
    obstacle_rows = environment.obstacle_indices
    named = {row: f"robot/{k}" for k, row in enumerate(environment.robot_indices) if k in robots}
    named |= {obstacle_rows[k]: f"obstacle/{k}" for k in moving}
    names: list[str] = []
    parts: list[np.ndarray] = []
    for index, prefix in sorted(named.items()):
        multibody = environment.multibodies[index]
        offsets = recentring_offsets(multibody, environment.meshes)
        parts.append(geometry_transforms(transforms[index], offsets))
        names += [body_name(prefix, multibody, b) for b in range(len(multibody.bodies))]
    matrices = np.concatenate(parts, axis=1)
    columns = np.swapaxes(matrices, -1, -2).reshape(len(matrices), len(names), 16)
    return names, columns


def roadmap_buffer(environment: Environment, roadmap: Roadmap) -> bytes:
    """The ``roadmap`` buffer of a roadmap: anchor positions, undirected edges, components."""
    return encode_roadmap(
        node_positions(environment, roadmap.robot, roadmap.configs),
        roadmap.undirected_edges(),
        components_by_size(roadmap),
    )


def path_buffer(
    environment: Environment, path: Path, *, rest: Mapping[int, npt.ArrayLike] | None = None
) -> bytes:
    """The ``path_frames`` buffer of a path (see :func:`path_poses`)."""
    return encode_path_frames(path_poses(environment, path, rest=rest))
