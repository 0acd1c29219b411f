"""The edit operations on the domain model: every edit, followed by the edit it yields as its
inverse, gives back what was there (nodes and edges by id, frames, queries, multibodies),
for random roadmaps and random edits; and misfits are EditErrors that change nothing."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from vizmo.demo.scenes import narrow
from vizmo.editing import (
    EdgeRow,
    Edit,
    EditError,
    MergeNodes,
    PutEdges,
    PutFrames,
    PutMultibody,
    PutNodes,
    PutQuery,
    RemoveEdges,
    RemoveFrames,
    RemoveMultibody,
    RemoveNodes,
    RemoveQuery,
    SetBoundary,
    apply_edit,
)
from vizmo.editing.apply import T
from vizmo.model import Boundary, BoundaryShape, Path, Query, QuerySet, Roadmap


def canonical(roadmap: Roadmap) -> tuple[Any, ...]:
    """A roadmap as sets keyed by node id (row order is not part of it)."""
    nodes = sorted(zip(roadmap.ids.tolist(), map(tuple, roadmap.configs.tolist()), strict=True))
    offsets = roadmap.intermediate_offsets
    edges = sorted(
        (
            int(roadmap.ids[u]),
            int(roadmap.ids[v]),
            float(roadmap.weights[e]),
            int(roadmap.planner_ids[e]),
            tuple(map(tuple, roadmap.intermediates[offsets[e] : offsets[e + 1]].tolist())),
        )
        for e, (u, v) in enumerate(roadmap.edges.tolist())
    )
    return nodes, edges


@st.composite
def roadmaps(draw: st.DrawFn) -> Roadmap:
    n = draw(st.integers(2, 8))
    ids = np.array(draw(st.permutations(range(20)))[:n])
    configs = np.array(
        draw(st.lists(st.lists(st.floats(-5, 5), min_size=2, max_size=2), min_size=n, max_size=n))
    )
    pairs = draw(
        st.sets(
            st.tuples(st.integers(0, n - 1), st.integers(0, n - 1)).filter(lambda p: p[0] < p[1]),
            max_size=6,
        )
    )
    edges = np.array([e for u, v in sorted(pairs) for e in ((u, v), (v, u))], np.int64).reshape(
        -1, 2
    )
    lengths = draw(st.lists(st.integers(0, 2), min_size=len(edges), max_size=len(edges)))
    offsets = np.concatenate([[0], np.cumsum(lengths)]).astype(np.int64)
    return Roadmap.from_arrays(
        ids,
        configs,
        edges,
        np.arange(len(edges), dtype=np.float64),
        intermediate_offsets=offsets,
        intermediates=np.arange(2.0 * offsets[-1]).reshape(-1, 2),
    )


@st.composite
def roadmap_edits(draw: st.DrawFn, roadmap: Roadmap) -> Edit:
    ids = roadmap.ids.tolist()
    config = st.lists(st.floats(-5, 5), min_size=2, max_size=2)
    if len(ids) < 2:
        return PutNodes(configs=draw(st.lists(config, min_size=1, max_size=3)))
    some = st.lists(st.sampled_from(ids), min_size=1, max_size=3, unique=True)
    kind = draw(st.sampled_from(["add", "move", "remove", "edge", "unedge", "merge"]))
    if kind == "add":
        return PutNodes(configs=draw(st.lists(config, min_size=1, max_size=3)))
    if kind == "move":
        moved = draw(some)
        return PutNodes(ids=moved, configs=[draw(config) for _ in moved])
    if kind == "remove":
        return RemoveNodes(ids=draw(some))
    u, v = roadmap.edges.T.tolist() if len(roadmap.edges) else ([], [])
    joined = {(int(roadmap.ids[a]), int(roadmap.ids[b])) for a, b in zip(u, v, strict=True)}
    if kind == "unedge" and joined:
        return RemoveEdges(pairs=[draw(st.sampled_from(sorted(joined)))])
    if kind == "merge":
        return MergeNodes(keep=ids[0], ids=ids[1:2])
    free = [(a, b) for a in ids for b in ids if a != b and (a, b) not in joined]
    if not free:
        return PutNodes(configs=[draw(config)])
    a, b = draw(st.sampled_from(free))
    return PutEdges(edges=[EdgeRow(source=a, target=b, intermediates=[[0.5, 0.5]])])


@given(st.data())
def test_every_roadmap_edit_is_undone_by_its_inverse(data: st.DataObject) -> None:
    roadmap = data.draw(roadmaps())
    states = [roadmap]
    undo: list[Edit] = []
    for _ in range(data.draw(st.integers(1, 4))):
        edit = data.draw(roadmap_edits(states[-1]))
        after, applied, inverse = apply_edit(states[-1], edit)
        again, _, _ = apply_edit(states[-1], applied)
        assert canonical(again) == canonical(after), "the applied edit replays the same"
        states.append(after)
        undo.append(inverse)
    for state, inverse in zip(reversed(states[:-1]), reversed(undo), strict=True):
        current, _, _ = apply_edit(states.pop(), inverse)
        assert canonical(current) == canonical(state)
        states[-1] = current


def test_new_edges_of_a_two_way_map_go_both_ways_with_their_length() -> None:
    roadmap = Roadmap.from_arrays(np.array([4, 7]), np.array([[0.0, 0.0], [3.0, 4.0]]))
    after, applied, inverse = apply_edit(roadmap, PutEdges(edges=[EdgeRow(source=4, target=7)]))
    assert isinstance(applied, PutEdges)
    assert [(r.source, r.target, r.weight) for r in applied.edges] == [(4, 7, 5.0), (7, 4, 5.0)]
    assert inverse == RemoveEdges(pairs=[(4, 7)])
    with pytest.raises(EditError, match="joined already"):
        apply_edit(after, PutEdges(edges=[EdgeRow(source=7, target=4)]))


def test_merged_nodes_hand_their_neighbours_to_the_kept_one() -> None:
    roadmap = Roadmap.from_arrays(
        np.array([0, 1, 2, 3]), np.zeros((4, 2)), np.array([[1, 2], [2, 1], [2, 3], [3, 2]])
    )
    after, _, _ = apply_edit(roadmap, MergeNodes(keep=0, ids=[2]))
    pairs = {(int(after.ids[u]), int(after.ids[v])) for u, v in after.edges.tolist()}
    assert after.ids.tolist() == [0, 1, 3]
    assert pairs == {(0, 1), (1, 0), (0, 3), (3, 0)}


@pytest.mark.parametrize(
    "edit, message",
    [
        (RemoveNodes(ids=[9]), "no node 9"),
        (PutNodes(configs=[[1.0, 2.0, 3.0]]), "2 values, not 3"),
        (PutNodes(ids=[5, 5], configs=[[0.0, 0.0]] * 2), "twice"),
        (PutEdges(edges=[EdgeRow(source=0, target=0)]), "two nodes"),
        (RemoveEdges(pairs=[(0, 1)]), "no edge"),
        (PutFrames(index=0, configs={0: [[0.0, 0.0]]}), "cannot take"),
    ],
)
def test_roadmap_misfits_are_edit_errors(edit: Edit, message: str) -> None:
    roadmap = Roadmap.from_arrays(np.array([0, 1]), np.zeros((2, 2)))
    with pytest.raises(EditError, match=message):
        apply_edit(roadmap, edit)


def _undone(value: T, edit: Edit) -> T:
    after, _, inverse = apply_edit(value, edit)
    back, _, _ = apply_edit(after, inverse)
    return back


def test_path_frames_put_inserted_and_removed_are_undone() -> None:
    path = Path(
        configs={0: np.arange(8.0).reshape(4, 2), 1: np.arange(4.0).reshape(4, 1)},
        node_ids={0: np.array([3, -1, -1, 5])},
    )
    two = {0: [[9.0, 9.0], [8.0, 8.0]], 1: [[7.0], [6.0]]}
    for edit in (
        PutFrames(index=1, configs=two),
        PutFrames(index=4, configs=two, insert=True),
        RemoveFrames(index=0, count=3),
    ):
        back = _undone(path, edit)
        assert back == path and back.node_ids is not None and path.node_ids is not None
        assert back.node_ids[0].tolist() == path.node_ids[0].tolist()
    inserted, _, _ = apply_edit(path, PutFrames(index=0, configs=two, insert=True))
    assert inserted.frame_count == 6 and inserted.node_ids is not None
    assert inserted.node_ids[0].tolist() == [-1, -1, 3, -1, -1, 5]
    with pytest.raises(EditError, match="every robot"):
        apply_edit(path, PutFrames(index=0, configs={0: two[0]}))
    with pytest.raises(EditError, match="4 frames"):
        apply_edit(path, RemoveFrames(index=3, count=2))


def test_queries_put_inserted_and_removed_are_undone() -> None:
    queries = QuerySet(queries=[Query(waypoints={0: np.zeros((2, 3))})])
    waypoints = {0: [[1.0, 1, 1], [2, 2, 2], [3, 3, 3]]}
    for edit in (
        PutQuery(index=0, waypoints=waypoints),
        PutQuery(index=1, waypoints=waypoints, insert=True),
        RemoveQuery(index=0),
    ):
        assert _undone(queries, edit) == queries
    with pytest.raises(EditError, match="start and a goal"):
        apply_edit(queries, PutQuery(index=0, waypoints={0: [[1.0, 1, 1]]}))


def test_environment_multibodies_and_boundary_are_undone() -> None:
    environment = narrow().environment
    plate = environment.multibodies[1]
    box = Boundary(shape=BoundaryShape.BOX, ranges=[(0, 1), (0, 1), (0, 1)])
    for edit in (
        PutMultibody(index=2, multibody=plate.model_copy(update={"label": "moved"})),
        PutMultibody(index=3, multibody=plate, insert=True),
        RemoveMultibody(index=0),
        SetBoundary(boundary=box),
        SetBoundary(boundary=None),
    ):
        assert _undone(environment, edit) == environment
    after, _, _ = apply_edit(environment, RemoveMultibody(index=1))
    assert len(after.multibodies) == 2 and len(environment.multibodies) == 3
    with pytest.raises(EditError, match="3 multibodies"):
        apply_edit(environment, RemoveMultibody(index=3))
