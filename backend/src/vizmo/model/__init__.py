"""Pure domain types (no I/O): environments, DOF layouts, roadmaps, paths, queries."""

from vizmo.model.arrays import DomainModel, Floats, Ints, values_equal
from vizmo.model.camera import CameraView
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
from vizmo.model.regions import Region, RegionSet, RegionShape, RegionType
from vizmo.model.replay import (
    Replay,
    ReplayCommand,
    ReplayOp,
    ReplayProblem,
    ReplayState,
    replay_checkpoints,
    replay_state,
)
from vizmo.model.roadmap import LegacyMapHeader, Roadmap
from vizmo.model.sequences import Path, PathVariant, Query, QuerySet, RobotSequences
from vizmo.model.skeleton import Skeleton
from vizmo.model.sketches import Sketch, SketchFormat, SketchInput, SketchSet
from vizmo.model.xml_problem import Solver, XmlProblem, XmlStyle

__all__ = [
    "BaseMotion",
    "BaseType",
    "Body",
    "Boundary",
    "BoundaryShape",
    "CameraView",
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
    "Region",
    "RegionSet",
    "RegionShape",
    "RegionType",
    "Replay",
    "ReplayCommand",
    "ReplayOp",
    "ReplayProblem",
    "ReplayState",
    "Roadmap",
    "RobotSequences",
    "Skeleton",
    "Sketch",
    "SketchFormat",
    "SketchInput",
    "SketchSet",
    "Solver",
    "Transform",
    "XmlProblem",
    "XmlStyle",
    "dof_layout",
    "replay_checkpoints",
    "replay_state",
    "robot_layouts",
    "values_equal",
]
