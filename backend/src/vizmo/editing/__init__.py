"""Edits of a motion-planning problem's files (environment, roadmap, path, queries) as small
serializable operations, each applied to the domain model with the edit that undoes it.
Pure domain code: the service keeps drafts, checks validity and broadcasts (``vizmo.api``)."""

from vizmo.editing.apply import apply_edit
from vizmo.editing.edits import (
    Batch,
    EdgeRow,
    Edit,
    MergeNodes,
    PutEdges,
    PutFrames,
    PutMultibody,
    PutNodes,
    PutQuery,
    RemoveEdges,
    RemoveFrames,
    RemoveMultibody,
    RemoveNodes,
    RemoveQuery,
    SetBoundary,
)
from vizmo.editing.errors import EditError

__all__ = [
    "Batch",
    "EdgeRow",
    "Edit",
    "EditError",
    "MergeNodes",
    "PutEdges",
    "PutFrames",
    "PutMultibody",
    "PutNodes",
    "PutQuery",
    "RemoveEdges",
    "RemoveFrames",
    "RemoveMultibody",
    "RemoveNodes",
    "RemoveQuery",
    "SetBoundary",
    "apply_edit",
]
