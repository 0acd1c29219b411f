"""Pure domain types (no I/O): environments, DOF layouts, roadmaps, paths, queries."""

from vizmo.model.arrays import DomainModel, Floats, Ints, values_equal
from vizmo.model.dofs import Dof, DofKind, DofLayout, dof_layout, robot_layouts
from vizmo.model.environment import (
    BaseMotion,
    BaseType,
    Body,
    Boundary,
    BoundaryShape,
    DHParams,
    Environment,
    EnvironmentVariant,
    Joint,
    JointKind,
    MultiBody,
    MultiBodyKind,
    Recenter,
    Transform,
)
from vizmo.model.geometry import Mesh
from vizmo.model.problem import Pose, Problem
from vizmo.model.roadmap import LegacyMapHeader, Roadmap
from vizmo.model.sequences import Path, PathVariant, Query, QuerySet, RobotSequences

__all__ = [
    "BaseMotion",
    "BaseType",
    "Body",
    "Boundary",
    "BoundaryShape",
    "DHParams",
    "Dof",
    "DofKind",
    "DofLayout",
    "DomainModel",
    "Environment",
    "EnvironmentVariant",
    "Floats",
    "Ints",
    "Joint",
    "JointKind",
    "LegacyMapHeader",
    "Mesh",
    "MultiBody",
    "MultiBodyKind",
    "Path",
    "PathVariant",
    "Pose",
    "Problem",
    "Query",
    "QuerySet",
    "Recenter",
    "Roadmap",
    "RobotSequences",
    "Transform",
    "dof_layout",
    "robot_layouts",
    "values_equal",
]
