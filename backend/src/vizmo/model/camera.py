"""A saved camera view (Vizmo's ``.camera``): where the eye is, what it looks at, and up."""

from __future__ import annotations

import math

from pydantic import model_validator

from vizmo.model.arrays import DomainModel

Vec3 = tuple[float, float, float]


def camera_problem(eye: Vec3, at: Vec3, up: Vec3) -> str | None:
    """Why the three vectors are no usable view (a view direction and an up), or None."""
    if not all(math.isfinite(v) for v in (*eye, *at, *up)):
        return "camera vectors must be finite"
    if not any(up):
        return "the up vector is zero"
    if eye == at:
        return "the eye is at the point it looks at"
    return None


class CameraView(DomainModel):
    eye: Vec3
    at: Vec3
    up: Vec3

    @model_validator(mode="after")
    def _check(self) -> CameraView:
        problem = camera_problem(self.eye, self.at, self.up)
        if problem is not None:
            raise ValueError(problem)
        return self
