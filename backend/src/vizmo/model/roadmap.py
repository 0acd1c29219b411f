"""Roadmaps (graphs of configurations) stored as numpy arrays."""

from __future__ import annotations

import numpy as np
import scipy.sparse
import scipy.sparse.csgraph
from pydantic import Field, model_validator

from vizmo.model.arrays import DomainModel, Floats, Ints


class LegacyMapHeader(DomainModel):
    """What a ``Roadmap Version Number`` map carries besides the graph, kept for rewriting it
    in its own variant: the version and each preamble section's lines."""

    version: str
    sections: dict[str, list[str]] = Field(default_factory=dict)
    """PREAMBLE, LP, CD, DM and RNGSEED, each as its lines (without the count line)."""


class Roadmap(DomainModel):
    """A roadmap of one robot.

    Nodes are rows: ``ids`` (N,) their vertex ids, ``configs`` (N, D) configurations in the
    robot's DOF layout (radians). Edges are rows too: ``edges`` (E, 2) *row indices* of the
    nodes (as directed in the file; PRM maps list each pair both ways), ``weights`` (E,),
    ``planner_ids`` (E,) the local-planner index of legacy maps (-1 where none), and the
    intermediate configurations of edge e are ``intermediates[offsets[e]:offsets[e+1]]``.
    """

    compare_exclude = frozenset({"legacy"})

    robot: int = 0
    ids: Ints
    configs: Floats
    edges: Ints
    weights: Floats
    planner_ids: Ints
    intermediate_offsets: Ints
    intermediates: Floats
    node_info: Ints | None = None
    """Legacy maps only: the three InfoCfg integers of each node, (N, 3)."""
    env_file: str | None = None
    legacy: LegacyMapHeader | None = None

    @model_validator(mode="after")
    def _check_shapes(self) -> Roadmap:
        n, e = len(self.ids), len(self.edges)
        if self.configs.ndim != 2 or len(self.configs) != n:
            raise ValueError("configs must be (N, D) with one row per id")
        if self.edges.shape != (e, 2) or self.weights.shape != (e,):
            raise ValueError("edges must be (E, 2) with one weight per edge")
        if self.planner_ids.shape != (e,) or self.intermediate_offsets.shape != (e + 1,):
            raise ValueError("planner_ids and intermediate_offsets must match the edges")
        if e and (self.edges.min() < 0 or self.edges.max() >= n):
            raise ValueError("edge endpoints must be node rows")
        return self

    @classmethod
    def from_arrays(
        cls,
        ids: np.ndarray,
        configs: np.ndarray,
        edges: np.ndarray | None = None,
        weights: np.ndarray | None = None,
        **extra: object,
    ) -> Roadmap:
        """A roadmap with defaults for what is not given (unit weights, no intermediates)."""
        configs = np.asarray(configs, dtype=np.float64)
        edge_rows = np.zeros((0, 2), np.int64) if edges is None else np.asarray(edges)
        e = len(edge_rows)
        fields: dict[str, object] = {
            "ids": ids,
            "configs": configs if configs.ndim == 2 else configs.reshape(len(configs), -1),
            "edges": edge_rows.reshape(e, 2),
            "weights": np.ones(e) if weights is None else weights,
            "planner_ids": np.full(e, -1, np.int64),
            "intermediate_offsets": np.zeros(e + 1, np.int64),
            "intermediates": np.zeros((0, configs.shape[1] if configs.ndim == 2 else 0)),
        }
        fields.update(extra)
        return cls(**fields)

    @property
    def node_count(self) -> int:
        return len(self.ids)

    @property
    def dof_count(self) -> int:
        return int(self.configs.shape[1])

    def undirected_edges(self) -> np.ndarray:
        """(K, 2) sorted node-row pairs, each connected pair once (self-loops kept once)."""
        if len(self.edges) == 0:
            return np.zeros((0, 2), np.int64)
        pairs = np.sort(self.edges, axis=1)
        return np.unique(pairs, axis=0)

    @property
    def edge_count(self) -> int:
        """Connected pairs: an edge listed in both directions counts once."""
        return len(self.undirected_edges())

    def connected_components(self) -> np.ndarray:
        """(N,) component label of each node, numbered by first appearance (0, 1, ...)."""
        n = self.node_count
        if n == 0:
            return np.zeros(0, np.int64)
        graph = scipy.sparse.coo_matrix(
            (np.ones(len(self.edges)), (self.edges[:, 0], self.edges[:, 1])), shape=(n, n)
        )
        _, labels = scipy.sparse.csgraph.connected_components(graph, directed=False)
        _, first, inverse = np.unique(labels, return_index=True, return_inverse=True)
        order = np.argsort(np.argsort(first))
        return np.asarray(order[inverse], dtype=np.int64)

    @property
    def component_count(self) -> int:
        return int(self.connected_components().max() + 1) if self.node_count else 0

    def edge_intermediates(self, edge: int) -> np.ndarray:
        lo, hi = self.intermediate_offsets[edge], self.intermediate_offsets[edge + 1]
        return self.intermediates[lo:hi]
