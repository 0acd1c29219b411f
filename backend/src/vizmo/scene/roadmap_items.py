"""What the viewer shows of a roadmap node or edge the user picks: the node by its row in
the roadmap, the edge by its row in the roadmap buffer's edge pairs (see
:mod:`vizmo.scene.roadmap_index` for which listing of the file describes a pair)."""

from __future__ import annotations

import math
from typing import Literal

from pydantic import BaseModel, Field

from vizmo.model.roadmap import Roadmap
from vizmo.scene.roadmap_index import RoadmapIndex

MAX_NEIGHBORS = 1000
"""The most neighbor rows a node's info lists."""


class RoadmapNodeInfo(BaseModel):
    """One roadmap node."""

    row: int = Field(description="Its row in the roadmap (and its buffers).")
    id: int = Field(description="Its vertex id in the file.")
    configuration: list[float] = Field(description="Radians, the robot's DOF order.")
    component: int = Field(
        description="Its connected component, numbered by decreasing size (0 = largest) as "
        "in the roadmap buffer."
    )
    degree: int = Field(description="How many connected pairs it is in (a self-loop once).")
    neighbors: list[int] = Field(
        description="Sorted rows of the nodes it shares a pair with (itself for a "
        "self-loop); the first 1000 when there are more."
    )
    neighbors_truncated: bool = Field(description="Whether neighbors lists only the first.")


class RoadmapEdgeInfo(BaseModel):
    """One connected pair of roadmap nodes (an edge row of the roadmap buffer)."""

    row: int = Field(description="Its row in the roadmap buffer's edges.")
    from_row: int = Field(description="The node row of its first (lower) end.")
    to_row: int = Field(description="The node row of its second end.")
    from_id: int = Field(description="The vertex id of its first end.")
    to_id: int = Field(description="The vertex id of its second end.")
    weight: float | None = Field(
        description="Its weight in the file (listed both ways: the listing from the lower "
        "row); null when not a finite number."
    )
    intermediates: int = Field(description="How many intermediate configurations it has.")
    planner_id: int | None = Field(description="Its local planner index (legacy maps).")
    directions: int = Field(description="1 if the file lists it one way, 2 if both ways.")


def check_row(
    roadmap: Roadmap, index: RoadmapIndex, what: Literal["node", "edge"], row: int
) -> None:
    """A ValueError naming the valid rows unless ``row`` is a row of ``what`` ("node" or
    "edge")."""
    count = roadmap.node_count if what == "node" else len(index.pairs)
    if not 0 <= row < count:
        rows = f" (rows 0 to {count - 1})" if count else ""
        raise ValueError(f"no {what} row {row}: the roadmap has {count} {what}s{rows}")


def node_info(roadmap: Roadmap, index: RoadmapIndex, row: int) -> RoadmapNodeInfo:
    check_row(roadmap, index, "node", row)
    neighbors = index.neighbors_of(row)
    return RoadmapNodeInfo(
        row=row,
        id=int(roadmap.ids[row]),
        configuration=roadmap.configs[row].tolist(),
        component=int(index.components[row]),
        degree=len(neighbors),
        neighbors=neighbors[:MAX_NEIGHBORS].tolist(),
        neighbors_truncated=len(neighbors) > MAX_NEIGHBORS,
    )


def edge_info(roadmap: Roadmap, index: RoadmapIndex, row: int) -> RoadmapEdgeInfo:
    """The pair's weight, planner id and intermediates are those of the listing that
    describes it: from its lower row when the file lists it that way."""
    check_row(roadmap, index, "edge", row)
    first, second = index.pairs[row].tolist()
    edge = int(index.edge_rows[row])
    weight = float(roadmap.weights[edge])
    planner = int(roadmap.planner_ids[edge])
    offsets = roadmap.intermediate_offsets
    return RoadmapEdgeInfo(
        row=row,
        from_row=first,
        to_row=second,
        from_id=int(roadmap.ids[first]),
        to_id=int(roadmap.ids[second]),
        weight=weight if math.isfinite(weight) else None,
        intermediates=int(offsets[edge + 1] - offsets[edge]),
        planner_id=None if planner < 0 else planner,
        directions=int(index.directions[row]),
    )
