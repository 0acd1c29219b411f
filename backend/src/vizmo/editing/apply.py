"""Applying an edit to the file it edits: by the file's domain type, a batch step by step."""

from __future__ import annotations

from typing import TypeVar, cast

from vizmo.editing.edits import Batch, Edit
from vizmo.editing.environment_edits import apply_environment_edit
from vizmo.editing.errors import EditError
from vizmo.editing.roadmap_edits import apply_roadmap_edit
from vizmo.editing.sequence_edits import apply_path_edit, apply_query_edit
from vizmo.model import Environment, Path, QuerySet, Roadmap

Editable = Environment | Roadmap | Path | QuerySet
T = TypeVar("T", bound=Editable)

__all__ = ["EditError", "Editable", "apply_edit"]


def _apply_one(value: Editable, edit: Edit) -> tuple[Editable, Edit, Edit]:
    if isinstance(value, Environment):
        return apply_environment_edit(value, edit)
    if isinstance(value, Roadmap):
        return apply_roadmap_edit(value, edit)
    if isinstance(value, Path):
        return apply_path_edit(value, edit)
    return apply_query_edit(value, edit)


def apply_edit(value: T, edit: Edit) -> tuple[T, Edit, Edit]:
    """``value`` after ``edit``, the edit as applied (new ids and defaults filled in, so
    applying it again elsewhere gives the same result) and the edit that undoes it. The value
    given is left as it was. A misfit is an :class:`EditError`, and then nothing changed."""
    if not isinstance(edit, Batch):
        changed, applied, inverse = _apply_one(value, edit)
        return cast(T, changed), applied, inverse  # each kind of file edits into its kind
    steps: list[Edit] = []
    undo: list[Edit] = []
    for step in edit.edits:
        value, done, step_inverse = apply_edit(value, step)
        steps.append(done)
        undo.insert(0, step_inverse)
    return value, Batch(edits=steps), Batch(edits=undo)
