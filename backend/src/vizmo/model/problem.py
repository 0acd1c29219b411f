"""OMPL.app planning problems (the ``.cfg`` INI files): a robot mesh, a world mesh, a pose
query and the bounds of the robot's position."""

from __future__ import annotations

from pydantic import Field

from vizmo.model.arrays import DomainModel

Vec3 = tuple[float, float, float]


class Pose(DomainModel):
    """Position plus rotation by ``angle`` radians about ``axis`` (2D problems: yaw about z)."""

    position: Vec3
    axis: Vec3 = (0.0, 0.0, 1.0)
    angle: float = 0.0


class Problem(DomainModel):
    """An OMPL.app problem. Mesh paths are relative to the .cfg's folder."""

    compare_exclude = frozenset({"folder"})

    name: str = ""
    robot: str
    world: str | None = None
    is_3d: bool
    start: Pose
    goal: Pose
    volume_min: list[float]
    volume_max: list[float]
    objective: str | None = None
    objective_threshold: float | None = None
    threshold: float | None = None
    sampler: str | None = None
    extra: dict[str, str] = Field(default_factory=dict)
    """Other ``[problem]`` keys, passed through (e.g. SpaceInformation parameters)."""
    benchmark: dict[str, str] = Field(default_factory=dict)
    planners: dict[str, str] = Field(default_factory=dict)
    """``[planner]`` section lines in order: ``name`` or ``name.param`` -> value."""
    folder: str | None = Field(default=None, exclude=True)
