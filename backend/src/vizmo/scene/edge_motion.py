"""The motion along a roadmap edge as the local planner makes it: from the pair's first node
through the edge's intermediate configurations to its second node, each stretch between two
consecutive configurations split into the local planner's steps (at its resolution) and
interpolated as it interpolates. A longer motion than ``MAX_FRAMES`` frames is sampled at
evenly spaced steps along it, both ends kept."""

from __future__ import annotations

import numpy as np

from vizmo.collision.local_planner import RESOLUTION, interpolate, segment_counts
from vizmo.collision.world import CollisionWorld
from vizmo.model.arrays import FloatArray
from vizmo.model.dofs import dof_layout
from vizmo.model.roadmap import Roadmap
from vizmo.model.sequences import Path
from vizmo.scene.positions import robot_multibody
from vizmo.scene.roadmap_index import RoadmapIndex
from vizmo.scene.roadmap_items import check_row

MAX_FRAMES = 2000


def edge_waypoints(roadmap: Roadmap, index: RoadmapIndex, row: int) -> FloatArray:
    """(M + 2, D) the first node's configuration, the M intermediates, the second node's."""
    check_row(roadmap, index, "edge", row)
    first, second = index.pairs[row]
    rows, _counts = index.intermediate_rows(roadmap, [row])
    return np.concatenate(
        [roadmap.configs[[first]], roadmap.intermediates[rows], roadmap.configs[[second]]]
    )


def edge_motion(
    world: CollisionWorld,
    roadmap: Roadmap,
    index: RoadmapIndex,
    row: int,
    *,
    max_frames: int = MAX_FRAMES,
    resolution: float = RESOLUTION,
) -> Path:
    """The path of the roadmap's robot along edge ``row`` (at most ``max_frames`` frames, at
    least 2)."""
    environment = world.environment
    robot = roadmap.robot
    layout = dof_layout(robot_multibody(environment, robot), environment.boundary)
    points = edge_waypoints(roadmap, index, row)
    if points.shape[1] != layout.size:
        raise ValueError(
            f"the roadmap's configurations have {points.shape[1]} values, robot {robot} "
            f"has {layout.size} DOFs"
        )
    starts, goals = points[:-1], points[1:]
    steps = segment_counts(world, {robot: starts}, {robot: goals}, resolution)
    marks = np.concatenate([[0], np.cumsum(steps)])  # the step at which it reaches each point
    total = int(marks[-1]) + 1
    frames = np.linspace(0, total - 1, min(total, max(max_frames, 2))).round().astype(np.int64)
    stretch = np.minimum(np.searchsorted(marks, frames, side="right") - 1, len(steps) - 1)
    fraction = (frames - marks[stretch]) / steps[stretch]
    configs = interpolate(layout, starts[stretch], goals[stretch], fraction)
    return Path(configs={robot: configs})
