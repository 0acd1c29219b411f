"""Workspace skeletons (the skeleton-tools branch's ``.graph``): a graph of workspace points
whose edges are polylines, used to guide planners along free-space corridors."""

from __future__ import annotations

import numpy as np
from pydantic import model_validator

from vizmo.model.arrays import DomainModel, Floats, Ints


class Skeleton(DomainModel):
    """Vertices are rows: ``ids`` (V,) unique vertex ids and ``points`` (V, 3). Edges are
    rows of ``edges`` (E, 2), *row indices* of their endpoints; the intermediate points of
    edge e are ``intermediates[intermediate_offsets[e]:intermediate_offsets[e+1]]``."""

    ids: Ints
    points: Floats
    edges: Ints
    intermediate_offsets: Ints
    intermediates: Floats

    @model_validator(mode="after")
    def _check(self) -> Skeleton:
        v, e = len(self.ids), len(self.edges)
        if self.ids.shape != (v,) or self.points.shape != (v, 3):
            raise ValueError("ids must be (V,) and points (V, 3)")
        if len(np.unique(self.ids)) != v:
            raise ValueError("vertex ids must be unique")
        if self.edges.shape != (e, 2) or (e and (self.edges.min() < 0 or self.edges.max() >= v)):
            raise ValueError("edges must be (E, 2) vertex rows")
        offsets = self.intermediate_offsets
        if offsets.shape != (e + 1,) or offsets[0] != 0 or (np.diff(offsets) < 0).any():
            raise ValueError("intermediate_offsets must be (E + 1,), from 0, non-decreasing")
        if self.intermediates.shape != (int(offsets[-1]), 3):
            raise ValueError("intermediates must be (K, 3) with K the last offset")
        if not (np.isfinite(self.points).all() and np.isfinite(self.intermediates).all()):
            raise ValueError("points must be finite")
        return self

    @classmethod
    def from_polylines(
        cls, ids: np.ndarray, points: np.ndarray, edges: np.ndarray, polylines: list[np.ndarray]
    ) -> Skeleton:
        """A skeleton from each edge's (k, 3) intermediate points."""
        counts = [len(p) for p in polylines]
        return cls(
            ids=ids,
            points=np.asarray(points, dtype=np.float64).reshape(-1, 3),
            edges=np.asarray(edges, dtype=np.int64).reshape(-1, 2),
            intermediate_offsets=np.concatenate([[0], np.cumsum(counts, dtype=np.int64)]),
            intermediates=(
                np.concatenate(polylines).reshape(-1, 3) if polylines else np.zeros((0, 3))
            ),
        )

    @property
    def vertex_count(self) -> int:
        return len(self.ids)

    @property
    def edge_count(self) -> int:
        return len(self.edges)

    def edge_polyline(self, edge: int) -> np.ndarray:
        """(k + 2, 3) points of an edge: its source, intermediates, target."""
        lo, hi = self.intermediate_offsets[edge], self.intermediate_offsets[edge + 1]
        source, target = self.edges[edge]
        return np.vstack([self.points[source], self.intermediates[lo:hi], self.points[target]])
