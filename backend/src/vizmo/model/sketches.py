"""User sketch paths: workspace polylines drawn with the mouse, the camera or a haptic device
(Vizmo's ``.pathmap`` and ``.userpath`` files), which guide path-based planners."""

from __future__ import annotations

from enum import StrEnum

import numpy as np
from pydantic import Field, field_validator

from vizmo.model.arrays import DomainModel, Floats


class SketchInput(StrEnum):
    """How a path was drawn (the file's ``Type`` word)."""

    MOUSE = "Mouse"
    CAMERA_PATH = "CameraPath"
    HAPTIC = "Haptic"


class SketchFormat(StrEnum):
    PATHMAP = "pathmap"  # several typed paths
    USERPATH = "userpath"  # one path, points only


class Sketch(DomainModel):
    """One drawn path: ``points`` (n, 3) workspace points; ``valid`` whether it was drawn
    collision-free."""

    input: SketchInput = SketchInput.MOUSE
    valid: bool = True
    points: Floats

    @field_validator("points")
    @classmethod
    def _check_points(cls, value: np.ndarray) -> np.ndarray:
        if value.ndim != 2 or value.shape[1] != 3:
            raise ValueError("points must be an (n, 3) array")
        if not np.isfinite(value).all():
            raise ValueError("points must be finite")
        return value


class SketchSet(DomainModel):
    """The paths of a sketch file; ``format`` is the file kind they were read from."""

    compare_exclude = frozenset({"format"})

    paths: list[Sketch] = Field(default_factory=list)
    format: SketchFormat = SketchFormat.PATHMAP

    @property
    def point_count(self) -> int:
        return sum(len(p.points) for p in self.paths)
