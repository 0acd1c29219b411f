"""Forward kinematics: world transforms of every body for a batch of configurations.

A configuration follows :func:`vizmo.model.dofs.dof_layout`: each free base's position (x y,
or x y z) and rotation (rz, or rx ry rz with R = Rz Ry Rx), then the joint values in joint
order. Fixed bases and obstacle bodies sit at their ``body.transform``; a body on a joint is
placed from its parent's frame by thesis eq. 2.3, ``to_dh @ DH(alpha, a, d, theta) @ to_child``
with the joint's values in place of theta (revolute), d (prismatic) or theta and alpha
(spherical). Everything is computed for all N configurations at once: the Python loop runs over
bodies and joints, never over configurations.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from vizmo.kinematics.dh import dh_matrix
from vizmo.kinematics.rotations import euler_to_matrix, rigid_matrix
from vizmo.model.arrays import FloatArray
from vizmo.model.dofs import DofKind, dof_layout
from vizmo.model.environment import Environment, JointKind, MultiBody, Transform
from vizmo.model.geometry import Mesh, recentring_offset


def transform_matrix(transform: Transform) -> FloatArray:
    """The (4, 4) matrix of a model :class:`Transform`."""
    return rigid_matrix(np.array(transform.position), np.array(transform.rotation))


@dataclass(frozen=True)
class _FreeBase:
    body: int
    position: list[int]
    """Configuration columns of x y (planar) or x y z (volumetric)."""
    rotation: list[int]
    """Columns of rz (planar) or rx ry rz (volumetric); empty for a translational base."""


@dataclass(frozen=True)
class _JointStep:
    parent: int
    child: int
    kind: JointKind
    columns: list[int]
    to_dh: FloatArray
    to_child: FloatArray
    dh: tuple[float, float, float, float]
    """(alpha, a, d, theta) as stored: the values the joint's DOFs do not replace."""


class KinematicTree:
    """How one multibody's configurations place its bodies; built once, applied to batches."""

    def __init__(self, multibody: MultiBody) -> None:
        self.multibody = multibody
        self.body_count = len(multibody.bodies)
        layout = dof_layout(multibody)
        self.size = layout.size
        positions: dict[int, list[int]] = {}
        rotations: dict[int, list[int]] = {}
        joint_columns: dict[int, list[int]] = {}
        for column, dof in enumerate(layout.dofs):
            if dof.kind is DofKind.POSITION:
                positions.setdefault(dof.body, []).append(column)
            elif dof.kind is DofKind.ROTATION:
                rotations.setdefault(dof.body, []).append(column)
            elif dof.joint is not None:
                joint_columns.setdefault(dof.joint, []).append(column)
        roots = multibody.base_indices
        self.free_bases = [_FreeBase(b, positions[b], rotations.get(b, [])) for b in positions]
        self.rest_roots = {b: transform_matrix(multibody.bodies[b].transform) for b in roots}
        self.steps = self._order_joints(set(roots), joint_columns)

    def _order_joints(
        self, placed: set[int], joint_columns: dict[int, list[int]]
    ) -> list[_JointStep]:
        """The tree joints in an order where every parent is placed before its child. A
        body's tree joint is the first connection (in file order) that names it as the child;
        a connection to a base or to a body that has its tree joint already closes a chain
        and is not followed (closures are not solved)."""
        tree: dict[int, int] = {}
        for j, joint in enumerate(self.multibody.joints):
            if joint.child not in placed:
                tree.setdefault(joint.child, j)
        pending = sorted(tree.values())
        steps: list[_JointStep] = []
        while pending:
            ready = [j for j in pending if self.multibody.joints[j].parent in placed]
            if not ready:
                break
            for j in ready:
                pending.remove(j)
                joint = self.multibody.joints[j]
                placed.add(joint.child)
                dh = joint.dh
                steps.append(
                    _JointStep(
                        parent=joint.parent,
                        child=joint.child,
                        kind=joint.kind,
                        columns=joint_columns.get(j, []),
                        to_dh=transform_matrix(joint.to_dh),
                        to_child=transform_matrix(joint.to_child),
                        dh=(dh.alpha, dh.a, dh.d, dh.theta),
                    )
                )
        unplaced = sorted(set(range(self.body_count)) - placed)
        if unplaced:
            raise ValueError(f"bodies {unplaced} hang on no joint reachable from a base")
        return steps

    def transforms(self, configs: npt.ArrayLike) -> FloatArray:
        """(N, B, 4, 4) world transforms of the bodies for (N, D) configurations (or one (D,))."""
        q = np.asarray(configs, dtype=np.float64)
        if q.ndim == 1:
            q = q.reshape(1, -1)
        if q.ndim != 2 or q.shape[1] != self.size:
            raise ValueError(
                f"configurations must be (N, {self.size}) for this multibody, got {q.shape}"
            )
        n = q.shape[0]
        out = np.empty((n, self.body_count, 4, 4))
        free = {base.body for base in self.free_bases}
        for body, matrix in self.rest_roots.items():
            if body not in free:
                out[:, body] = matrix
        for base in self.free_bases:
            if len(base.rotation) == 3:
                angles = q[:, base.rotation]
            else:
                angles = np.zeros((n, 3))
                angles[:, 2] = q[:, base.rotation[0]] if base.rotation else 0.0
            frame = out[:, base.body]
            frame[:, :3, :3] = euler_to_matrix(angles)
            frame[:, :3, 3] = 0.0
            frame[:, : len(base.position), 3] = q[:, base.position]
            frame[:, 3] = (0.0, 0.0, 0.0, 1.0)
        for step in self.steps:
            out[:, step.child] = out[:, step.parent] @ self._joint_local(step, q)
        return out

    def rest_transforms(self) -> FloatArray:
        """(1, B, 4, 4): every base at its ``body.transform``, every joint at its stored DH
        parameters. This is where obstacles stand (and a moving obstacle no path poses)."""
        out = np.empty((1, self.body_count, 4, 4))
        for body, matrix in self.rest_roots.items():
            out[0, body] = matrix
        for step in self.steps:
            out[0, step.child] = out[0, step.parent] @ (
                step.to_dh @ dh_matrix(*step.dh) @ step.to_child
            )
        return out

    @staticmethod
    def _joint_local(step: _JointStep, q: FloatArray) -> FloatArray:
        """The child's frame in the parent's: (N, 4, 4), or (4, 4) for a joint without DOFs."""
        alpha, a, d, theta = step.dh
        values = [q[:, c] for c in step.columns]
        if step.kind is JointKind.REVOLUTE:
            dh = dh_matrix(alpha, a, d, values[0])
        elif step.kind is JointKind.PRISMATIC:
            dh = dh_matrix(alpha, a, values[0], theta)
        elif step.kind is JointKind.SPHERICAL:
            dh = dh_matrix(values[1], a, d, values[0])
        else:
            dh = dh_matrix(alpha, a, d, theta)
        return step.to_dh @ dh @ step.to_child


def body_transforms(multibody: MultiBody, configs: npt.ArrayLike) -> FloatArray:
    """(N, B, 4, 4) world transforms of every body of ``multibody`` for (N, D) configurations."""
    return KinematicTree(multibody).transforms(configs)


def recentring_offsets(multibody: MultiBody, meshes: Mapping[str, Mesh]) -> FloatArray:
    """(B, 3): the translation that puts each body's mesh vertices in its body frame."""
    offsets = np.zeros((len(multibody.bodies), 3))
    for i, body in enumerate(multibody.bodies):
        if body.mesh not in meshes:
            raise KeyError(f"mesh {body.mesh!r} is not loaded")
        offsets[i] = recentring_offset(meshes[body.mesh], body.recenter)
    return offsets


def geometry_transforms(transforms: np.ndarray, offsets: np.ndarray) -> FloatArray:
    """The transforms that place the mesh vertices as the files give them: each body's
    transform (..., B, 4, 4) times a translation by its recentring offset (B, 3)."""
    out = np.array(transforms, dtype=np.float64)
    out[..., :3, 3] += np.einsum("...ij,...j->...i", out[..., :3, :3], offsets)
    return out


def _batch_size(arrays: list[np.ndarray]) -> int:
    sizes = {len(a) for a in arrays}
    if len(sizes) > 1:
        raise ValueError(f"every multibody needs the same number of configurations: {sizes}")
    return sizes.pop() if sizes else 1


def environment_transforms(
    environment: Environment,
    robots: Mapping[int, npt.ArrayLike],
    obstacles: Mapping[int, npt.ArrayLike] | None = None,
) -> dict[int, FloatArray]:
    """World transforms (N, B, 4, 4) of the environment's multibodies, keyed by their index in
    ``environment.multibodies``.

    ``robots`` maps a robot index (robot k of a configuration line) to its (N, D)
    configurations; robots not in it are left out. ``obstacles`` maps an obstacle index
    (among the non-robots) of a *moving* obstacle to its configurations; every other obstacle
    stands at rest (a read-only broadcast view).
    """
    robot_rows = environment.robot_indices
    obstacle_rows = environment.obstacle_indices
    posed = {robot_rows[k]: np.atleast_2d(np.asarray(q, np.float64)) for k, q in robots.items()}
    for k, q in (obstacles or {}).items():
        index = obstacle_rows[k]
        if not environment.multibodies[index].moving:
            raise ValueError(f"obstacle {k} is not moving")
        posed[index] = np.atleast_2d(np.asarray(q, np.float64))
    n = _batch_size(list(posed.values()))
    out: dict[int, FloatArray] = {}
    for index, multibody in enumerate(environment.multibodies):
        tree = KinematicTree(multibody)
        if index in posed:
            out[index] = tree.transforms(posed[index])
        elif not multibody.is_robot:
            rest = tree.rest_transforms()
            out[index] = np.broadcast_to(rest, (n, *rest.shape[1:]))
    return out


def link_pose_transforms(link_poses: np.ndarray) -> FloatArray:
    """(T, B, 4, 4) transforms of per-link poses (T, B, 6) ``x y z rx ry rz`` (radians), as a
    version-20001022 path stores them."""
    poses = np.asarray(link_poses, dtype=np.float64)
    return rigid_matrix(poses[..., :3], poses[..., 3:])
