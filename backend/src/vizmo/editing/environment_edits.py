"""Edits of an environment: a multibody put (replaced or inserted) or removed, the bounding
box set. Meshes the new multibodies name are loaded by the caller (the service knows where
the files are)."""

from __future__ import annotations

from vizmo.editing.edits import Edit, PutMultibody, RemoveMultibody, SetBoundary
from vizmo.editing.errors import EditError
from vizmo.model.environment import Environment


def apply_environment_edit(environment: Environment, edit: Edit) -> tuple[Environment, Edit, Edit]:
    bodies = list(environment.multibodies)
    undo: Edit
    if isinstance(edit, PutMultibody):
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
        undo = SetBoundary(boundary=environment.boundary)
        return environment.model_copy(update={"boundary": edit.boundary}), edit, undo
    else:
        raise EditError(f"an environment cannot take the edit {edit.op!r}")
    return environment.model_copy(update={"multibodies": bodies}), edit, undo
