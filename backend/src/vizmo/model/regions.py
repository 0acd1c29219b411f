"""User-guided planning regions (Vizmo's attract, avoid and non-commit boxes and spheres)."""

from __future__ import annotations

import math
from enum import IntEnum, StrEnum

from pydantic import model_validator

from vizmo.model.arrays import DomainModel


class RegionType(IntEnum):
    """What the planner does with a region (the number is the file's type field)."""

    ATTRACT = 0
    AVOID = 1
    NON_COMMIT = 2


class RegionShape(StrEnum):
    BOX = "BOX"
    BOX2D = "BOX2D"
    SPHERE = "SPHERE"
    SPHERE2D = "SPHERE2D"


REGION_VALUE_COUNTS: dict[RegionShape, int] = {
    RegionShape.BOX: 6,
    RegionShape.BOX2D: 4,
    RegionShape.SPHERE: 4,
    RegionShape.SPHERE2D: 4,
}
"""How many numbers follow each shape: box corners (min then max) or a centre and radius.
2D spheres keep a z centre too, as Vizmo writes them."""


def region_problem(shape: RegionShape, values: tuple[float, ...]) -> str | None:
    """Why ``values`` cannot describe a ``shape`` region, or None when they can."""
    count = REGION_VALUE_COUNTS[shape]
    if len(values) != count:
        return f"a {shape.value} region has {count} values, not {len(values)}"
    if not all(math.isfinite(v) for v in values):
        return "region values must be finite"
    if shape in (RegionShape.BOX, RegionShape.BOX2D):
        half = count // 2
        if any(lo > hi for lo, hi in zip(values[:half], values[half:], strict=True)):
            return "a box's minimum exceeds its maximum"
    elif values[3] < 0:
        return "a sphere's radius is negative"
    return None


class Region(DomainModel):
    """One region: ``values`` are the file's numbers (see :data:`REGION_VALUE_COUNTS`)."""

    type: RegionType = RegionType.NON_COMMIT
    shape: RegionShape
    values: tuple[float, ...]

    @model_validator(mode="after")
    def _check(self) -> Region:
        problem = region_problem(self.shape, self.values)
        if problem is not None:
            raise ValueError(problem)
        return self

    @property
    def is_box(self) -> bool:
        return self.shape in (RegionShape.BOX, RegionShape.BOX2D)

    @property
    def minimum(self) -> tuple[float, ...]:
        """A box's lower corner (2 or 3 values)."""
        return self.values[: len(self.values) // 2] if self.is_box else ()

    @property
    def maximum(self) -> tuple[float, ...]:
        return self.values[len(self.values) // 2 :] if self.is_box else ()

    @property
    def center(self) -> tuple[float, ...]:
        """A sphere's centre (x y z), or a box's."""
        if self.is_box:
            return tuple((lo + hi) / 2 for lo, hi in zip(self.minimum, self.maximum, strict=True))
        return self.values[:3]

    @property
    def radius(self) -> float:
        return self.values[3] if not self.is_box else 0.0


class RegionSet(DomainModel):
    """The regions of a ``.regions`` file, in file order."""

    regions: list[Region]

    def count(self, kind: RegionType) -> int:
        return sum(r.type is kind for r in self.regions)
