"""A roadmap's connected pairs tied back to the file's directed edges, and the adjacency of
its nodes: built once per roadmap (vectorized), so that a question about one node or pair
of a large roadmap costs a few array lookups.

A pair is the roadmap buffer's edge row (``Roadmap.undirected_edges()`` order). The file
may list it once or both ways; the listing from the pair's lower row describes it (its
weight, planner id and intermediate configurations) when there is one, else the listing
from the higher row (its intermediates then run backwards along the pair).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from vizmo.model.arrays import IntArray
from vizmo.model.roadmap import Roadmap
from vizmo.scene.positions import components_by_size


@dataclass(frozen=True)
class RoadmapIndex:
    pairs: IntArray
    """(K, 2) node rows of each connected pair, the lower first, in the roadmap buffer's
    order (sorted)."""
    edge_rows: IntArray
    """(K,) the row in ``Roadmap.edges`` of the listing that describes each pair."""
    directions: IntArray
    """(K,) 1 where the file lists the pair one way (a self-loop always), 2 both ways."""
    neighbor_starts: IntArray
    """(N + 1,) node v's neighbors are ``neighbors[neighbor_starts[v]:neighbor_starts[v+1]]``."""
    neighbors: IntArray
    """Rows of the nodes each node shares a pair with, sorted per node (a node with a
    self-loop is its own neighbor): one entry per pair it is in."""
    components: npt.NDArray[np.uint32]
    """(N,) component of each node, numbered by decreasing size (as the roadmap buffer's)."""

    @classmethod
    def of(cls, roadmap: Roadmap) -> RoadmapIndex:
        edges = roadmap.edges
        low, high = edges.min(axis=1), edges.max(axis=1)
        backward = edges[:, 0] > edges[:, 1]
        key = low * roadmap.node_count + high
        # By pair, then the listing from the lower row first, then file order.
        order = np.lexsort((backward, key))
        starts = np.flatnonzero(np.diff(key[order], prepend=-1))
        lasts = starts + np.diff(starts, append=len(order)) - 1
        edge_rows = order[starts]
        both_ways = ~backward[edge_rows] & backward[order[lasts]]
        pairs = np.stack([low[edge_rows], high[edge_rows]], axis=1)
        loop = pairs[:, 0] == pairs[:, 1]
        source = np.concatenate([pairs[:, 0], pairs[~loop, 1]])
        target = np.concatenate([pairs[:, 1], pairs[~loop, 0]])
        neighbor_starts = np.zeros(roadmap.node_count + 1, np.int64)
        np.cumsum(np.bincount(source, minlength=roadmap.node_count), out=neighbor_starts[1:])
        return cls(
            pairs=pairs,
            edge_rows=edge_rows,
            directions=1 + both_ways.astype(np.int64),
            neighbor_starts=neighbor_starts,
            neighbors=target[np.lexsort((target, source))],
            components=components_by_size(roadmap),
        )

    def neighbors_of(self, row: int) -> IntArray:
        """Sorted rows of the nodes node ``row`` shares a pair with."""
        return self.neighbors[self.neighbor_starts[row] : self.neighbor_starts[row + 1]]

    def intermediate_rows(
        self, roadmap: Roadmap, pairs: npt.ArrayLike
    ) -> tuple[IntArray, IntArray]:
        """Rows in ``roadmap.intermediates`` of the intermediate configurations of the given
        pairs, pair after pair, each pair's running from its first node to its second; and
        (len(pairs),) how many each pair has."""
        edge = self.edge_rows[np.asarray(pairs, np.int64)]
        offsets = roadmap.intermediate_offsets
        first, end = offsets[edge], offsets[edge + 1]
        counts = end - first
        along = np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)
        backward = np.repeat(roadmap.edges[edge, 0] > roadmap.edges[edge, 1], counts)
        rows = np.where(
            backward, np.repeat(end - 1, counts) - along, np.repeat(first, counts) + along
        )
        return rows, counts
