"""Rotations, Denavit-Hartenberg transforms and vectorized forward kinematics."""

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

__all__ = [
    "KinematicTree",
    "body_transforms",
    "dh_matrix",
    "environment_transforms",
    "geometry_transforms",
    "link_pose_transforms",
    "recentring_offsets",
    "transform_matrix",
]
