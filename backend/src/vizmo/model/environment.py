"""Environments: multibodies (robots and obstacles) made of bodies joined by joints.

Angles are radians everywhere in the model; each file format converts at its boundary.
"""

from __future__ import annotations

import math
from enum import StrEnum

from pydantic import Field, PrivateAttr

from vizmo.model.arrays import DomainModel
from vizmo.model.geometry import Mesh

Vec3 = tuple[float, float, float]
Range = tuple[float, float]


class Transform(DomainModel):
    """A rigid placement: ``position`` then a rotation R = Rz(rz) Ry(ry) Rx(rx) (radians).

    This is the ``x y z rx ry rz`` of the environment files (which give the angles in
    degrees), i.e. fixed-axis rotations about X, then Y, then Z (thesis eq. 5.1).
    """

    position: Vec3 = (0.0, 0.0, 0.0)
    rotation: Vec3 = (0.0, 0.0, 0.0)

    @property
    def is_identity(self) -> bool:
        return self.position == (0.0, 0.0, 0.0) and self.rotation == (0.0, 0.0, 0.0)


class Recenter(StrEnum):
    """What the environment's ``-a(...)`` option does to a mesh before its transform."""

    COM = "com"  # move the vertex mean to the origin (the default)
    SURFACE = "surface"  # move the vertex mean's x and z to the origin
    NONE = "none"  # leave the mesh as it is


class BaseType(StrEnum):
    """How a robot body moves on its own (the body is a base), or that it hangs on a joint."""

    PLANAR = "planar"
    VOLUMETRIC = "volumetric"
    FIXED = "fixed"
    JOINT = "joint"


class BaseMotion(StrEnum):
    TRANSLATIONAL = "translational"
    ROTATIONAL = "rotational"


class Body(DomainModel):
    """One rigid body: a mesh file with its colour and placement options."""

    mesh: str
    """The geometry file as the environment names it (relative to the environment's folder)."""
    color: tuple[float, float, float, float] | None = None
    texture: str | None = None
    recenter: Recenter = Recenter.COM
    transform: Transform = Field(default_factory=Transform)
    """Where the body sits: an obstacle's pose, a fixed base's pose; identity otherwise."""
    base_type: BaseType | None = None
    """Robot bodies only: planar/volumetric free base, fixed base, or a link on a joint."""
    base_motion: BaseMotion | None = None
    """Planar and volumetric bases only: may the base rotate, or only translate."""
    mass: float | None = None


class JointKind(StrEnum):
    REVOLUTE = "revolute"
    PRISMATIC = "prismatic"
    SPHERICAL = "spherical"
    NONACTUATED = "nonactuated"

    @property
    def dof_count(self) -> int:
        return {"revolute": 1, "prismatic": 1, "spherical": 2, "nonactuated": 0}[self.value]


class DHParams(DomainModel):
    """Denavit-Hartenberg parameters in Craig's convention (thesis eq. 2.1); angles radians."""

    alpha: float = 0.0
    a: float = 0.0
    d: float = 0.0
    theta: float = 0.0


class Joint(DomainModel):
    """A connection from ``parent`` to ``child`` body (indices within the multibody).

    The child's frame is ``to_dh * DH(alpha, a, d, theta) * to_child`` in the parent's frame
    (thesis eq. 2.3). A revolute joint's value replaces theta, a prismatic joint's replaces d,
    a spherical joint's two values replace theta and alpha.
    """

    parent: int
    child: int
    kind: JointKind
    limits: list[Range] = Field(default_factory=list)
    """One (low, high) range per degree of freedom: radians, or lengths for prismatic."""
    to_dh: Transform = Field(default_factory=Transform)
    dh: DHParams = Field(default_factory=DHParams)
    to_child: Transform = Field(default_factory=Transform)


class MultiBodyKind(StrEnum):
    ACTIVE = "active"  # a robot
    PASSIVE = "passive"  # an obstacle
    INTERNAL = "internal"  # an obstacle that is not drawn
    SURFACE = "surface"  # a labelled obstacle a robot can stand on


class MultiBody(DomainModel):
    """A robot (active) or an obstacle: a tree of bodies joined by joints.

    An obstacle is *moving* when ``moving`` is set: it then has a free base like a rigid robot
    and a path can animate it, but it is never planned for.
    """

    kind: MultiBodyKind
    bodies: list[Body]
    joints: list[Joint] = Field(default_factory=list)
    adjacencies: list[tuple[int, int]] = Field(default_factory=list)
    """Extra body pairs that are never checked against each other for self-collision."""
    label: str | None = None
    moving: bool = False

    @property
    def is_robot(self) -> bool:
        return self.kind is MultiBodyKind.ACTIVE

    @property
    def has_dofs(self) -> bool:
        return self.is_robot or self.moving

    @property
    def base_indices(self) -> list[int]:
        """Bodies that are bases (not hanging on a joint), in file order."""
        return [i for i, b in enumerate(self.bodies) if b.base_type is not BaseType.JOINT]


class BoundaryShape(StrEnum):
    BOX = "box"
    SPHERE = "sphere"


class Boundary(DomainModel):
    """The region configurations must stay in: a box of 2 or 3 ranges, or a sphere/circle."""

    shape: BoundaryShape
    ranges: list[Range] = Field(default_factory=list)
    """Box only: x, y and (3D) z ranges."""
    center: list[float] = Field(default_factory=list)
    """Sphere only: 2 or 3 coordinates."""
    radius: float = 0.0

    @property
    def dimension(self) -> int:
        return len(self.ranges) if self.shape is BoundaryShape.BOX else len(self.center)

    def position_ranges(self) -> list[Range]:
        """The axis-aligned box around the boundary, one range per dimension."""
        if self.shape is BoundaryShape.BOX:
            return list(self.ranges)
        return [(c - self.radius, c + self.radius) for c in self.center]

    def contains(self, point: tuple[float, ...] | list[float]) -> bool:
        """Whether a position (only its first ``dimension`` coordinates count) is inside."""
        dim = self.dimension
        if self.shape is BoundaryShape.BOX:
            return all(lo <= p <= hi for p, (lo, hi) in zip(point[:dim], self.ranges, strict=False))
        return math.dist(point[:dim], self.center) <= self.radius


class EnvironmentVariant(StrEnum):
    """Which era's syntax an environment file was written in (see formats.md)."""

    CURRENT = "current"  # Jul 2015 on: bracketed boundary, -c/-t/-a options
    VIZMO_2013 = "2013"  # unbracketed boundary, #VIZMO_COLOR
    PLUM = "plum"  # 2000-2012: MultiBody Active/Passive blocks, no boundary
    OPENPPL = "openppl"  # 2018+ open-ppl: obstacles only, under an "Obstacles" header


class Environment(DomainModel):
    """Everything that stands in a planning problem: boundary and multibodies.

    ``meshes`` holds the loaded geometry keyed by the names the bodies use, and
    ``folder`` where those names resolve; neither takes part in equality.
    """

    compare_exclude = frozenset({"meshes", "folder", "variant"})

    boundary: Boundary | None = None
    resolutions: dict[str, float] = Field(default_factory=dict)
    """Resolution tags in file order (PositionRes, OrientationRes, ...)."""
    multibodies: list[MultiBody] = Field(default_factory=list)
    meshes: dict[str, Mesh] = Field(default_factory=dict, exclude=True)
    folder: str | None = Field(default=None, exclude=True)
    variant: EnvironmentVariant = Field(default=EnvironmentVariant.CURRENT, exclude=True)
    _mesh_sources: dict[str, tuple[str | None, int]] = PrivateAttr(default_factory=dict)
    """Where a reader met each mesh name first (file, line), for errors loading geometry."""

    @property
    def robots(self) -> list[MultiBody]:
        return [m for m in self.multibodies if m.is_robot]

    @property
    def robot_indices(self) -> list[int]:
        """Index into ``multibodies`` of each robot; robot k of a cfg line is ``robots[k]``."""
        return [i for i, m in enumerate(self.multibodies) if m.is_robot]

    @property
    def obstacles(self) -> list[MultiBody]:
        return [m for m in self.multibodies if not m.is_robot]

    @property
    def obstacle_indices(self) -> list[int]:
        """Index into ``multibodies`` of each obstacle; obstacle k (``obstacle/k``, the key
        of a moving obstacle's configurations) is ``obstacles[k]``."""
        return [i for i, m in enumerate(self.multibodies) if not m.is_robot]

    @property
    def body_count(self) -> int:
        return sum(len(m.bodies) for m in self.multibodies)
