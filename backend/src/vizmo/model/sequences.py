"""Paths and queries: per-robot sequences of configurations."""

from __future__ import annotations

from enum import StrEnum

import numpy as np
from pydantic import Field, field_validator

from vizmo.model.arrays import DomainModel, Floats, Ints

RobotSequences = dict[int, Floats]
"""Robot index -> (T, D) configurations of that robot, in its DOF layout (radians)."""


def _check_sequences(value: dict[int, np.ndarray]) -> dict[int, np.ndarray]:
    for key, configs in value.items():
        if configs.ndim != 2:
            raise ValueError(f"sequence {key}: configurations must be a (T, D) array")
    return value


class PathVariant(StrEnum):
    V2012 = "2012"  # robot index first on each line
    V20001125 = "20001125"  # no robot index
    V20001022 = "20001022"  # per-link poses


class Path(DomainModel):
    """A motion: for each robot a sequence of configurations, frame by frame.

    ``link_poses`` (T, B, 6) holds per-link poses (x y z rx ry rz, radians) where the file gave
    those instead of configurations (version 20001022, used for closed chains): they are kept
    as given and shown without solving the closure. ``node_ids`` optionally names the roadmap
    node each frame stands on (-1 for frames between nodes).
    """

    compare_exclude = frozenset({"variant"})

    configs: RobotSequences = Field(default_factory=dict)
    link_poses: Floats | None = None
    node_ids: dict[int, Ints] | None = None
    obstacles: RobotSequences = Field(default_factory=dict)
    """Moving obstacle index (among the obstacles) -> (T, D) configurations: the obstacle's
    own path, played on the same clock as the robots' (a shorter one holds its last
    configuration)."""
    variant: PathVariant = PathVariant.V2012

    _v = field_validator("configs", "obstacles")(_check_sequences)

    @property
    def frame_count(self) -> int:
        sequences = [len(c) for c in self.obstacles.values()]
        if self.link_poses is not None:
            return max([int(self.link_poses.shape[0]), *sequences])
        return max([len(c) for c in self.configs.values()] + sequences, default=0)


class Query(DomainModel):
    """One query: 2+ waypoints per robot; the first is the start, the others goals in order."""

    waypoints: RobotSequences

    _v = field_validator("waypoints")(_check_sequences)

    @property
    def waypoint_count(self) -> int:
        return max((len(c) for c in self.waypoints.values()), default=0)


class QuerySet(DomainModel):
    """The queries of a .query file (Vizmo Web keeps several in one file)."""

    queries: list[Query] = Field(default_factory=list)

    @property
    def configuration_count(self) -> int:
        return sum(len(c) for q in self.queries for c in q.waypoints.values())
