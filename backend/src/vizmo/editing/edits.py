"""The edit operations. Each says *what* changes in one file, in values rather than deltas,
so that applying an edit and then the inverse it yields gives the file back, whatever others
did in between to other parts. Configurations are in the robot's DOF layout (radians)."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BaseModel, Field

from vizmo.model.environment import Boundary, MultiBody

Value = Annotated[float, Field(allow_inf_nan=False)]
Rows = list[list[Value]]
NodeId = Annotated[int, Field(ge=0, lt=2**32)]
"""Roadmap node ids: what the map files and the viewer's buffers hold."""
Pair = tuple[NodeId, NodeId]


class PutMultibody(BaseModel):
    """Replace multibody ``index`` of the environment (moving, recoloring or rescaling an
    obstacle, say), or insert one there (``insert``: adding an obstacle or a built robot)."""

    op: Literal["put_multibody"] = "put_multibody"
    index: int = Field(ge=0)
    multibody: MultiBody
    insert: bool = False


class RemoveMultibody(BaseModel):
    op: Literal["remove_multibody"] = "remove_multibody"
    index: int = Field(ge=0)


class SetBoundary(BaseModel):
    """Set the environment's bounding box (or sphere); null removes it."""

    op: Literal["set_boundary"] = "set_boundary"
    boundary: Boundary | None


class PutNodes(BaseModel):
    """Set the configurations of roadmap nodes: those with an existing id move, the others
    are added. ``ids`` null: new nodes, numbered after the largest id."""

    op: Literal["put_nodes"] = "put_nodes"
    ids: list[NodeId] | None = None
    configs: Rows
    info: list[list[Annotated[int, Field(ge=-(2**31), lt=2**31)]]] | None = Field(
        default=None, description="legacy maps: the InfoCfg integers of each node"
    )


class RemoveNodes(BaseModel):
    """Delete roadmap nodes and every edge that touches them."""

    op: Literal["remove_nodes"] = "remove_nodes"
    ids: list[NodeId] = Field(min_length=1)


class EdgeRow(BaseModel):
    """One directed edge of a roadmap, between node ids."""

    source: NodeId
    target: NodeId
    weight: Value | None = Field(
        default=None, description="null: the distance between the two configurations"
    )
    planner: int = Field(default=-1, description="the local planner's index (legacy maps)")
    intermediates: Rows = Field(default_factory=list)


class PutEdges(BaseModel):
    """Add edges. ``both_ways`` null: each pair is listed in both directions when the map
    lists its pairs so (as PRM maps do), else once."""

    op: Literal["put_edges"] = "put_edges"
    edges: list[EdgeRow] = Field(min_length=1)
    both_ways: bool | None = None
    check: bool = Field(
        default=True,
        description="refuse edges the local planner finds colliding (undoing a removal: false)",
    )


class RemoveEdges(BaseModel):
    """Delete every edge between each pair of node ids, in either direction."""

    op: Literal["remove_edges"] = "remove_edges"
    pairs: list[Pair] = Field(min_length=1)


class MergeNodes(BaseModel):
    """Merge nodes into ``keep``: it takes over their neighbours, and they go."""

    op: Literal["merge_nodes"] = "merge_nodes"
    keep: NodeId
    ids: list[NodeId] = Field(min_length=1)


class PutFrames(BaseModel):
    """Replace the path's frames from ``index`` on, or insert frames before ``index``;
    ``configs`` gives rows for every robot the path moves."""

    op: Literal["put_frames"] = "put_frames"
    index: int = Field(ge=0)
    configs: dict[int, Rows]
    insert: bool = False
    node_ids: dict[int, list[Annotated[int, Field(ge=-1, lt=2**32)]]] | None = Field(
        default=None, description="the roadmap nodes the frames stand on (-1: none)"
    )


class RemoveFrames(BaseModel):
    op: Literal["remove_frames"] = "remove_frames"
    index: int = Field(ge=0)
    count: int = Field(ge=1)


class PutMotion(BaseModel):
    """Give moving obstacle ``obstacle`` (its index among the obstacles, as in
    ``obstacle/k``) its own frames in the path, in place of any it had; no rows take them
    away. The robots' frames stay as they are."""

    op: Literal["put_motion"] = "put_motion"
    obstacle: int = Field(ge=0, lt=2**16)
    configs: Rows


class PutQuery(BaseModel):
    """Replace query ``index`` (its waypoints per robot, start first) or insert one there."""

    op: Literal["put_query"] = "put_query"
    index: int = Field(ge=0)
    waypoints: dict[int, Rows]
    insert: bool = False


class RemoveQuery(BaseModel):
    op: Literal["remove_query"] = "remove_query"
    index: int = Field(ge=0)


class Batch(BaseModel):
    """Several edits of one file as one step (one undo)."""

    op: Literal["batch"] = "batch"
    edits: list[Edit] = Field(min_length=1)


Edit = Annotated[
    PutMultibody
    | RemoveMultibody
    | SetBoundary
    | PutNodes
    | RemoveNodes
    | PutEdges
    | RemoveEdges
    | MergeNodes
    | PutFrames
    | RemoveFrames
    | PutMotion
    | PutQuery
    | RemoveQuery
    | Batch,
    Field(discriminator="op"),
]
Batch.model_rebuild()

ENVIRONMENT_EDITS = (PutMultibody, RemoveMultibody, SetBoundary)
ROADMAP_EDITS = (PutNodes, RemoveNodes, PutEdges, RemoveEdges, MergeNodes)
PATH_EDITS = (PutFrames, RemoveFrames, PutMotion)
QUERY_EDITS = (PutQuery, RemoveQuery)
