"""Edits of an environment: a multibody put (replaced or inserted) or removed, the bounding
box set. Meshes the new multibodies name are loaded by the caller (the service knows where
the files are)."""

from __future__ import annotations

import math

from vizmo.editing.edits import Edit, PutMultibody, RemoveMultibody, SetBoundary
from vizmo.editing.errors import EditError
from vizmo.model.environment import Boundary, BoundaryShape, Environment


def _check_boundary(boundary: Boundary) -> None:
    numbers = [v for r in boundary.ranges for v in r] + [*boundary.center, boundary.radius]
    if not all(math.isfinite(v) for v in numbers):
        raise EditError("the boundary's numbers must be finite")
    if boundary.shape is BoundaryShape.BOX:
        if len(boundary.ranges) not in (2, 3) or any(lo >= hi for lo, hi in boundary.ranges):
            raise EditError("a box boundary has 2 or 3 ranges, each low < high")
    elif boundary.radius <= 0 or len(boundary.center) not in (2, 3):
        raise EditError("a sphere boundary has a centre of 2 or 3 numbers and a radius > 0")


def finite(value: object) -> bool:
    """Are all the numbers in a model's JSON form finite (no NaN or infinity)?"""
    if isinstance(value, float):
        return math.isfinite(value)
    if isinstance(value, dict):
        return all(finite(v) for v in value.values())
    if isinstance(value, list | tuple):
        return all(finite(v) for v in value)
    return True


def apply_environment_edit(environment: Environment, edit: Edit) -> tuple[Environment, Edit, Edit]:
    bodies = list(environment.multibodies)
    undo: Edit
    if isinstance(edit, PutMultibody):
        if not finite(edit.multibody.model_dump()):
            raise EditError("the multibody's numbers must be finite")
        limit = len(bodies) if edit.insert else len(bodies) - 1
        if edit.index > limit:
            raise EditError(f"the environment has {len(bodies)} multibodies")
        if edit.insert:
            bodies.insert(edit.index, edit.multibody)
            undo = RemoveMultibody(index=edit.index)
        else:
            undo = PutMultibody(index=edit.index, multibody=bodies[edit.index])
            bodies[edit.index] = edit.multibody
    elif isinstance(edit, RemoveMultibody):
        if edit.index >= len(bodies):
            raise EditError(f"the environment has {len(bodies)} multibodies")
        undo = PutMultibody(index=edit.index, multibody=bodies.pop(edit.index), insert=True)
    elif isinstance(edit, SetBoundary):
        if edit.boundary is not None:
            _check_boundary(edit.boundary)
        undo = SetBoundary(boundary=environment.boundary)
        return environment.model_copy(update={"boundary": edit.boundary}), edit, undo
    else:
        raise EditError(f"an environment cannot take the edit {edit.op!r}")
    return environment.model_copy(update={"multibodies": bodies}), edit, undo
