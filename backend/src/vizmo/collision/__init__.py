"""Collision checking with python-fcl: validity, clearance and straight-line edges."""

from vizmo.collision.clearance import Clearance, clearance
from vizmo.collision.local_planner import (
    EdgeCheck,
    EdgeValidity,
    check_edge,
    check_edges,
    interpolate,
    segment_counts,
)
from vizmo.collision.validity import BatchValidity, Validity, check, check_batch
from vizmo.collision.world import BOUNDARY, CollisionWorld

__all__ = [
    "BOUNDARY",
    "BatchValidity",
    "Clearance",
    "CollisionWorld",
    "EdgeCheck",
    "EdgeValidity",
    "Validity",
    "check",
    "check_batch",
    "check_edge",
    "check_edges",
    "clearance",
    "interpolate",
    "segment_counts",
]
