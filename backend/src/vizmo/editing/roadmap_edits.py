"""Edits of a roadmap's arrays: nodes put and removed by id, edges put and removed by pairs
of ids, nodes merged. Whole-array numpy operations, so an edit of a map of a million edges
costs a few copies of its arrays, not a loop over them."""

from __future__ import annotations

import numpy as np

from vizmo.editing.configs import configuration_rows
from vizmo.editing.edits import (
    Batch,
    EdgeRow,
    Edit,
    MergeNodes,
    PutEdges,
    PutNodes,
    RemoveEdges,
    RemoveNodes,
)
from vizmo.editing.errors import EditError
from vizmo.model.arrays import IntArray
from vizmo.model.roadmap import Roadmap

Applied = tuple[Roadmap, Edit, Edit]
"""The roadmap after an edit, the edit as applied (ids and weights filled in), its inverse."""


def rows_of(roadmap: Roadmap, ids: list[int] | IntArray) -> IntArray:
    """The node rows of ``ids``; an unknown id is an :class:`EditError`."""
    wanted = np.asarray(ids, np.int64).reshape(-1)
    order = np.argsort(roadmap.ids, kind="stable")
    sorted_ids = roadmap.ids[order]
    at = np.minimum(np.searchsorted(sorted_ids, wanted), max(len(sorted_ids) - 1, 0))
    found = (sorted_ids[at] == wanted) if len(sorted_ids) else np.zeros(len(wanted), bool)
    if not found.all():
        raise EditError(f"the roadmap has no node {int(wanted[~found][0])}")
    rows: IntArray = order[at]
    return rows


def _known(roadmap: Roadmap, ids: IntArray) -> np.ndarray:
    return np.isin(ids, roadmap.ids)


def lists_both_ways(roadmap: Roadmap) -> bool:
    """Does the map list every pair in both directions (as PRM maps do)? An edgeless one
    counts as such. (By sorting: numpy's hashing ``isin`` takes seconds at a million edges.)"""
    if len(roadmap.edges) == 0:
        return True
    n = max(len(roadmap.ids), 1)
    forward = np.sort(roadmap.edges[:, 0] * n + roadmap.edges[:, 1])
    backward = roadmap.edges[:, 1] * n + roadmap.edges[:, 0]
    at = np.minimum(np.searchsorted(forward, backward), len(forward) - 1)
    return bool((forward[at] == backward).all())


def _put_nodes(roadmap: Roadmap, edit: PutNodes) -> Applied:
    configs = configuration_rows(edit.configs, roadmap.configs.shape[1], "this roadmap")
    if edit.ids is None:
        start = int(roadmap.ids.max()) + 1 if len(roadmap.ids) else 0
        ids = np.arange(start, start + len(configs), dtype=np.int64)
    else:
        ids = np.asarray(edit.ids, np.int64)
    if len(ids) != len(configs):
        raise EditError(f"{len(ids)} node ids for {len(configs)} configurations")
    if len(np.unique(ids)) != len(ids):
        raise EditError("a node id is given twice")
    info = None
    if edit.info is not None:
        width = 0 if roadmap.node_info is None else roadmap.node_info.shape[1]
        if len(edit.info) != len(ids) or any(len(row) != width for row in edit.info):
            raise EditError(f"give {width} info integers for each of the {len(ids)} nodes")
        info = np.asarray(edit.info, np.int64).reshape(len(ids), width)
    known = _known(roadmap, ids)
    old = rows_of(roadmap, ids[known])
    new_configs = roadmap.configs.copy()
    new_configs[old] = configs[known]
    undo: list[Edit] = []
    if known.any():
        old_info = None if roadmap.node_info is None else roadmap.node_info[old].tolist()
        undo.append(
            PutNodes(ids=ids[known].tolist(), configs=roadmap.configs[old].tolist(), info=old_info)
        )
    node_info = roadmap.node_info
    if node_info is not None:
        node_info = node_info.copy()
        if info is not None:
            node_info[old] = info[known]
        added = np.zeros((int((~known).sum()), node_info.shape[1]), np.int64)
        if info is not None:
            added = info[~known]
        node_info = np.concatenate([node_info, added])
    if (~known).any():
        undo.append(RemoveNodes(ids=ids[~known].tolist()))
    changed = roadmap.model_copy(
        update={
            "ids": np.concatenate([roadmap.ids, ids[~known]]),
            "configs": np.concatenate([new_configs, configs[~known]]),
            "node_info": node_info,
        }
    )
    applied = edit.model_copy(update={"ids": ids.tolist()})
    return changed, applied, _one(undo)


def _one(edits: list[Edit]) -> Edit:
    return edits[0] if len(edits) == 1 else Batch(edits=edits)


def _edge_rows(roadmap: Roadmap, mask: np.ndarray) -> list[EdgeRow]:
    """The edges of ``mask`` as rows between node ids, exactly as stored."""
    offsets = roadmap.intermediate_offsets
    return [
        EdgeRow(
            source=int(roadmap.ids[roadmap.edges[e, 0]]),
            target=int(roadmap.ids[roadmap.edges[e, 1]]),
            weight=float(roadmap.weights[e]),
            planner=int(roadmap.planner_ids[e]),
            intermediates=roadmap.intermediates[offsets[e] : offsets[e + 1]].tolist(),
        )
        for e in np.flatnonzero(mask)
    ]


def _keep_edges(roadmap: Roadmap, keep: np.ndarray) -> dict[str, np.ndarray]:
    lengths = np.diff(roadmap.intermediate_offsets)
    offsets = np.concatenate([[0], np.cumsum(lengths[keep])]).astype(np.int64)
    return {
        "edges": roadmap.edges[keep],
        "weights": roadmap.weights[keep],
        "planner_ids": roadmap.planner_ids[keep],
        "intermediate_offsets": offsets,
        "intermediates": roadmap.intermediates[np.repeat(keep, lengths)],
    }


def _pair_mask(roadmap: Roadmap, rows: IntArray) -> np.ndarray:
    """Edges between the node rows of each pair (R, 2), in either direction."""
    n = max(len(roadmap.ids), 1)
    u, v = roadmap.edges[:, 0], roadmap.edges[:, 1]
    keys = np.concatenate([rows[:, 0] * n + rows[:, 1], rows[:, 1] * n + rows[:, 0]])
    return np.isin(u * n + v, keys)


def _remove_edges(roadmap: Roadmap, edit: RemoveEdges) -> Applied:
    pairs = rows_of(roadmap, [i for pair in edit.pairs for i in pair]).reshape(-1, 2)
    mask = _pair_mask(roadmap, pairs)
    if not mask.any():
        raise EditError("no edge joins the nodes given")
    removed = _edge_rows(roadmap, mask)
    changed = roadmap.model_copy(update=_keep_edges(roadmap, ~mask))
    return changed, edit, PutEdges(edges=removed, both_ways=False, check=False)


def _put_edges(roadmap: Roadmap, edit: PutEdges) -> Applied:
    both = lists_both_ways(roadmap) if edit.both_ways is None else edit.both_ways
    rows: list[EdgeRow] = []
    for row in edit.edges:
        if row.source == row.target:
            raise EditError(f"an edge needs two nodes, not node {row.source} twice")
        ends = rows_of(roadmap, [row.source, row.target])
        weight = row.weight
        if weight is None:
            weight = float(np.linalg.norm(roadmap.configs[ends[1]] - roadmap.configs[ends[0]]))
        filled = row.model_copy(update={"weight": weight})
        rows.append(filled)
        if both:
            backward = list(reversed(row.intermediates))
            rows.append(
                filled.model_copy(
                    update={"source": row.target, "target": row.source, "intermediates": backward}
                )
            )
    if not rows:
        raise EditError("no edges given")
    ends = rows_of(roadmap, [i for r in rows for i in (r.source, r.target)]).reshape(-1, 2)
    if _pair_mask(roadmap, ends).any():
        raise EditError("those nodes are joined already")
    if len({(r.source, r.target) for r in rows}) < len(rows):
        raise EditError("an edge is given twice")
    width = roadmap.configs.shape[1]
    middles = [
        configuration_rows(r.intermediates, width, "an intermediate")
        if r.intermediates
        else np.zeros((0, width))
        for r in rows
    ]
    lengths = np.array([len(m) for m in middles], np.int64)
    offsets = roadmap.intermediate_offsets
    changed = roadmap.model_copy(
        update={
            "edges": np.concatenate([roadmap.edges, ends]),
            "weights": np.concatenate([roadmap.weights, [r.weight or 0.0 for r in rows]]),
            "planner_ids": np.concatenate([roadmap.planner_ids, [r.planner for r in rows]]),
            "intermediate_offsets": np.concatenate([offsets, offsets[-1] + np.cumsum(lengths)]),
            "intermediates": np.concatenate([roadmap.intermediates, *middles]),
        }
    )
    pairs = list(dict.fromkeys(tuple(sorted((r.source, r.target))) for r in rows))
    applied = PutEdges(edges=rows, both_ways=False, check=edit.check)
    return changed, applied, RemoveEdges(pairs=[(a, b) for a, b in pairs])


def _remove_nodes(roadmap: Roadmap, edit: RemoveNodes) -> Applied:
    edit = edit.model_copy(update={"ids": list(dict.fromkeys(edit.ids))})
    rows = rows_of(roadmap, edit.ids)
    gone = np.zeros(len(roadmap.ids), bool)
    gone[rows] = True
    touching = gone[roadmap.edges[:, 0]] | gone[roadmap.edges[:, 1]]
    removed = _edge_rows(roadmap, touching)
    edges = _keep_edges(roadmap, ~touching)
    renumber = np.cumsum(~gone) - 1
    edges["edges"] = renumber[edges["edges"]].reshape(-1, 2)
    info = None if roadmap.node_info is None else roadmap.node_info[~gone]
    changed = roadmap.model_copy(
        update={
            "ids": roadmap.ids[~gone],
            "configs": roadmap.configs[~gone],
            "node_info": info,
            **edges,
        }
    )
    old_info = None if roadmap.node_info is None else roadmap.node_info[rows].tolist()
    undo: list[Edit] = [
        PutNodes(ids=list(edit.ids), configs=roadmap.configs[rows].tolist(), info=old_info)
    ]
    if removed:
        undo.append(PutEdges(edges=removed, both_ways=False, check=False))
    return changed, edit, _one(undo)


def _merge_nodes(roadmap: Roadmap, edit: MergeNodes) -> Applied:
    others = [i for i in dict.fromkeys(edit.ids) if i != edit.keep]
    if not others:
        raise EditError("merge needs another node than the one kept")
    keep = int(rows_of(roadmap, [edit.keep])[0])
    rows = rows_of(roadmap, others)
    u, v = roadmap.edges[:, 0], roadmap.edges[:, 1]
    theirs = set(v[np.isin(u, rows)].tolist()) | set(u[np.isin(v, rows)].tolist())
    kept = set(v[u == keep].tolist()) | set(u[v == keep].tolist())
    joined = sorted(theirs - kept - set(rows.tolist()) - {keep})
    applied: list[Edit] = []
    undo: list[Edit] = []
    if joined:
        ids = roadmap.ids[joined].tolist()
        taken = PutEdges(edges=[EdgeRow(source=edit.keep, target=i) for i in ids], check=False)
        roadmap, done, inverse = _put_edges(roadmap, taken)
        applied.append(done)
        undo.append(inverse)
    roadmap, done, inverse = _remove_nodes(roadmap, RemoveNodes(ids=others))
    return roadmap, Batch(edits=[*applied, done]), Batch(edits=[inverse, *undo])


def apply_roadmap_edit(roadmap: Roadmap, edit: Edit) -> Applied:
    """One edit (not a batch) applied."""
    if isinstance(edit, PutNodes):
        return _put_nodes(roadmap, edit)
    if isinstance(edit, RemoveNodes):
        return _remove_nodes(roadmap, edit)
    if isinstance(edit, PutEdges):
        return _put_edges(roadmap, edit)
    if isinstance(edit, RemoveEdges):
        return _remove_edges(roadmap, edit)
    if isinstance(edit, MergeNodes):
        return _merge_nodes(roadmap, edit)
    raise EditError(f"a roadmap cannot take the edit {edit.op!r}")
