"""The explicit degree-of-freedom layout of a robot: what each entry of a configuration is."""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum

from vizmo.model.arrays import DomainModel
from vizmo.model.environment import (
    BaseMotion,
    BaseType,
    Boundary,
    Environment,
    JointKind,
    MultiBody,
)


class DofKind(StrEnum):
    POSITION = "position"  # a base coordinate, a length
    ROTATION = "rotation"  # a base rotation about x, y or z, radians
    JOINT = "joint"  # a joint value: radians, or a length for a prismatic joint


class Dof(DomainModel):
    name: str
    kind: DofKind
    lower: float
    upper: float
    unit: str
    """``length`` or ``radian``."""
    body: int
    """The body this DOF moves (the base body, or the child of the joint)."""
    joint: int | None = None


class DofLayout(DomainModel):
    """The DOFs of one robot in configuration order: each base's position and rotation, then
    one value per revolute or prismatic joint and two per spherical joint, in joint order."""

    dofs: list[Dof]

    @property
    def size(self) -> int:
        return len(self.dofs)

    @property
    def names(self) -> list[str]:
        return [d.name for d in self.dofs]

    @property
    def lower(self) -> list[float]:
        return [d.lower for d in self.dofs]

    @property
    def upper(self) -> list[float]:
        return [d.upper for d in self.dofs]

    @property
    def angular(self) -> list[bool]:
        """Which entries are angles (these are the ones formats convert between units)."""
        return [d.unit == "radian" for d in self.dofs]


_AXES = ("x", "y", "z")


def base_dofs(multibody: MultiBody, body: int, boundary: Boundary | None, prefix: str) -> list[Dof]:
    """The position and rotation DOFs of one base body."""
    spec = multibody.bodies[body]
    if spec.base_type in (BaseType.FIXED, BaseType.JOINT, None):
        return []
    count = 2 if spec.base_type is BaseType.PLANAR else 3
    ranges = boundary.position_ranges() if boundary is not None else []
    dofs = [
        Dof(
            name=prefix + _AXES[i],
            kind=DofKind.POSITION,
            lower=ranges[i][0] if i < len(ranges) else -math.inf,
            upper=ranges[i][1] if i < len(ranges) else math.inf,
            unit="length",
            body=body,
        )
        for i in range(count)
    ]
    if spec.base_motion is BaseMotion.ROTATIONAL:
        axes = ("z",) if spec.base_type is BaseType.PLANAR else _AXES
        dofs += [
            Dof(
                name=prefix + "r" + axis,
                kind=DofKind.ROTATION,
                lower=-math.pi,
                upper=math.pi,
                unit="radian",
                body=body,
            )
            for axis in axes
        ]
    return dofs


def dof_layout(multibody: MultiBody, boundary: Boundary | None = None) -> DofLayout:
    """The DOF layout of a robot (or a moving obstacle); bounds of base positions come from
    the boundary when there is one."""
    bases = multibody.base_indices
    dofs: list[Dof] = []
    for body in bases:
        prefix = f"b{body}." if len(bases) > 1 else ""
        dofs += base_dofs(multibody, body, boundary, prefix)
    for j, joint in enumerate(multibody.joints):
        count = joint.kind.dof_count
        suffixes = ("theta", "alpha") if joint.kind is JointKind.SPHERICAL else ("",)
        for k in range(count):
            lo, hi = joint.limits[k] if k < len(joint.limits) else (-math.pi, math.pi)
            name = f"j{j}" + (f".{suffixes[k]}" if count > 1 else "")
            dofs.append(
                Dof(
                    name=name,
                    kind=DofKind.JOINT,
                    lower=lo,
                    upper=hi,
                    unit="length" if joint.kind is JointKind.PRISMATIC else "radian",
                    body=joint.child,
                    joint=j,
                )
            )
    return DofLayout(dofs=dofs)


def robot_layouts(environment: Environment) -> list[DofLayout]:
    """One layout per robot, in robot order (robot k of a configuration line)."""
    return [dof_layout(m, environment.boundary) for m in environment.robots]


@dataclass(frozen=True)
class DofGroups:
    """A layout's columns by what they move: the metric, the local planner and the planning
    spaces all treat a body's position, its rotation and the joints apart."""

    positions: dict[int, list[int]]
    """Body -> its position columns, in layout order."""
    rotations: dict[int, list[int]]
    """Body -> its rotation columns."""
    joints: list[int]


def dof_groups(layout: DofLayout) -> DofGroups:
    groups = DofGroups({}, {}, [])
    for column, dof in enumerate(layout.dofs):
        if dof.kind is DofKind.POSITION:
            groups.positions.setdefault(dof.body, []).append(column)
        elif dof.kind is DofKind.ROTATION:
            groups.rotations.setdefault(dof.body, []).append(column)
        else:
            groups.joints.append(column)
    return groups
