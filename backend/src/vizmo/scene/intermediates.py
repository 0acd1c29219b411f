"""The ``roadmap_intermediates`` buffer: the roadmap's edges drawn through their intermediate
configurations, as polylines over the roadmap buffer's node positions (see the layout),
made for all edges at once."""

from __future__ import annotations

import numpy as np

from vizmo.model.arrays import FloatArray, IntArray
from vizmo.model.environment import Environment
from vizmo.model.roadmap import Roadmap
from vizmo.scene.buffers import encode_roadmap_intermediates
from vizmo.scene.positions import node_positions
from vizmo.scene.roadmap_index import RoadmapIndex


def roadmap_intermediates(
    environment: Environment, roadmap: Roadmap, index: RoadmapIndex
) -> tuple[FloatArray, IntArray, IntArray]:
    """(K, 3) anchor positions of the intermediates, (S, 2) segments, (S,) their edge rows."""
    rows, counts = index.intermediate_rows(roadmap, np.arange(len(index.pairs)))
    positions = node_positions(environment, roadmap.robot, roadmap.intermediates[rows])
    drawn = np.flatnonzero(counts)
    inner = counts[drawn]
    pieces = inner + 1  # segments of each polyline
    edges = np.repeat(drawn, pieces)
    step = np.arange(pieces.sum()) - np.repeat(np.cumsum(pieces) - pieces, pieces)
    # The index of each polyline's first intermediate point, after the N nodes.
    first = roadmap.node_count + np.repeat(np.cumsum(inner) - inner, pieces)
    start = np.where(step == 0, index.pairs[edges, 0], first + step - 1)
    end = np.where(step == np.repeat(inner, pieces), index.pairs[edges, 1], first + step)
    return positions, np.stack([start, end], axis=1), edges


def roadmap_intermediates_buffer(
    environment: Environment, roadmap: Roadmap, index: RoadmapIndex
) -> bytes:
    """The ``roadmap_intermediates`` buffer (see :func:`roadmap_intermediates`)."""
    positions, segments, edges = roadmap_intermediates(environment, roadmap, index)
    return encode_roadmap_intermediates(positions, segments, edges, nodes=roadmap.node_count)
