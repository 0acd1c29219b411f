"""A picked roadmap node or edge: the index that ties the roadmap buffer's pairs to the file's
listings (by hand and against a plain Python reference), node and edge info by hand, the
motion along an edge by the local planner, and the polylines through intermediates."""

from __future__ import annotations

from collections import defaultdict
from itertools import pairwise

import numpy as np
import pytest

from tests.samples_roadmap import EDGES, IDS, INTERMEDIATES, NODES, PAIRS, hand_roadmap
from vizmo.collision import CollisionWorld
from vizmo.collision.local_planner import interpolate, segment_counts
from vizmo.demo.scenes import narrow
from vizmo.model import Roadmap
from vizmo.model.dofs import dof_layout
from vizmo.scene import (
    MAX_NEIGHBORS,
    RoadmapIndex,
    decode_roadmap_intermediates,
    edge_info,
    edge_motion,
    edge_waypoints,
    node_info,
    roadmap_intermediates,
    roadmap_intermediates_buffer,
)


def test_the_index_ties_each_pair_to_a_listing() -> None:
    roadmap = hand_roadmap()
    index = RoadmapIndex.of(roadmap)
    assert index.pairs.tolist() == roadmap.undirected_edges().tolist() == PAIRS
    assert index.edge_rows.tolist() == [0, 2, 5, 3, 4]
    assert index.directions.tolist() == [2, 1, 1, 1, 2]
    assert [index.neighbors_of(v).tolist() for v in range(5)] == [
        [1],
        [0, 2, 3],
        [1, 2, 3],
        [1, 2],
        [],
    ]
    assert index.components.tolist() == [0, 0, 0, 0, 1]


def test_node_info_by_hand() -> None:
    roadmap = hand_roadmap()
    index = RoadmapIndex.of(roadmap)
    two = node_info(roadmap, index, 2)
    assert two.model_dump() == {
        "row": 2,
        "id": 30,
        "configuration": [0.0, 2.5, -6.0, 0.0, 0.0, 0.0],
        "component": 0,
        "degree": 3,
        "neighbors": [1, 2, 3],
        "neighbors_truncated": False,
    }
    alone = node_info(roadmap, index, 4)
    assert (alone.id, alone.component, alone.degree, alone.neighbors) == (50, 1, 0, [])
    assert node_info(roadmap, index, 0).degree == 1, "listed both ways, one pair"


def test_edge_info_by_hand() -> None:
    roadmap = hand_roadmap()
    index = RoadmapIndex.of(roadmap)
    infos = [edge_info(roadmap, index, row).model_dump() for row in range(5)]
    common = {"planner_id": None}
    assert infos == [
        {"row": 0, "from_row": 0, "to_row": 1, "from_id": 10, "to_id": 20, "weight": 1.0,
         "intermediates": 0, "directions": 2, **common},
        {"row": 1, "from_row": 1, "to_row": 2, "from_id": 20, "to_id": 30, "weight": 2.0,
         "intermediates": 0, "directions": 1, **common},
        {"row": 2, "from_row": 1, "to_row": 3, "from_id": 20, "to_id": 40, "weight": 4.0,
         "intermediates": 2, "directions": 1, **common},
        {"row": 3, "from_row": 2, "to_row": 2, "from_id": 30, "to_id": 30, "weight": 0.5,
         "intermediates": 0, "directions": 1, **common},
        {"row": 4, "from_row": 2, "to_row": 3, "from_id": 30, "to_id": 40, "weight": 3.0,
         "intermediates": 1, "directions": 2, **common},
    ]  # fmt: skip


def test_the_listing_from_the_lower_row_describes_a_pair() -> None:
    """Whatever the edge order (a writer of .map files puts the lower row's first): its
    weight and planner id; a weight that is no number is null."""
    roadmap = Roadmap.from_arrays(
        np.arange(3),
        NODES[:3],
        np.array([[2, 0], [1, 2], [0, 2]]),
        np.array([5.0, np.nan, 7.0]),
        planner_ids=np.array([4, -1, 6]),
    )
    index = RoadmapIndex.of(roadmap)
    first, second = (edge_info(roadmap, index, row) for row in range(2))
    assert (first.from_row, first.to_row, first.weight, first.planner_id) == (0, 2, 7.0, 6)
    assert first.directions == 2
    assert (second.from_row, second.to_row, second.weight, second.planner_id) == (1, 2, None, None)


def test_rows_out_of_range_name_the_valid_ones() -> None:
    roadmap = hand_roadmap()
    index = RoadmapIndex.of(roadmap)
    with pytest.raises(ValueError, match=r"no node row 5: the roadmap has 5 nodes \(rows 0 to 4\)"):
        node_info(roadmap, index, 5)
    with pytest.raises(ValueError, match="no node row -1"):
        node_info(roadmap, index, -1)
    with pytest.raises(ValueError, match=r"no edge row 5: the roadmap has 5 edges \(rows 0 to 4\)"):
        edge_info(roadmap, index, 5)
    empty = Roadmap.from_arrays(np.zeros(0, int), np.zeros((0, 6)))
    with pytest.raises(ValueError, match=r"has 0 edges$"):
        edge_waypoints(empty, RoadmapIndex.of(empty), 0)


def test_a_node_lists_at_most_a_thousand_neighbors() -> None:
    leaves = MAX_NEIGHBORS + 500
    edges = np.stack([np.full(leaves, leaves), np.arange(leaves)], axis=1)[::-1]
    roadmap = Roadmap.from_arrays(np.arange(leaves + 1), np.zeros((leaves + 1, 6)), edges)
    index = RoadmapIndex.of(roadmap)
    hub = node_info(roadmap, index, leaves)
    assert hub.degree == leaves and hub.neighbors_truncated
    assert hub.neighbors == list(range(MAX_NEIGHBORS))
    leaf = node_info(roadmap, index, 7)
    assert (leaf.degree, leaf.neighbors, leaf.neighbors_truncated) == (1, [leaves], False)


def test_the_index_agrees_with_a_plain_reference() -> None:
    rng = np.random.default_rng(11)
    n = 200
    edges = rng.integers(0, n, size=(3000, 2))
    edges[::50, 1] = edges[::50, 0]  # self-loops
    edges = np.concatenate([edges, edges[:700, ::-1], edges[:40]])  # both ways, twice
    roadmap = Roadmap.from_arrays(np.arange(n), rng.normal(size=(n, 6)), edges)
    index = RoadmapIndex.of(roadmap)
    listings: dict[tuple[int, int], list[int]] = defaultdict(list)
    for row, (a, b) in enumerate(edges.tolist()):
        listings[min(a, b), max(a, b)].append(row)
    pairs = sorted(listings)
    assert index.pairs.tolist() == [list(p) for p in pairs]
    expected_rows, expected_directions = [], []
    for pair in pairs:
        rows = listings[pair]
        forward = [r for r in rows if edges[r, 0] == pair[0]]
        expected_rows.append((forward or rows)[0])
        expected_directions.append(len({tuple(edges[r]) for r in rows}))
    assert index.edge_rows.tolist() == expected_rows
    assert index.directions.tolist() == expected_directions
    near: dict[int, set[int]] = defaultdict(set)
    for a, b in pairs:
        near[a].add(b)
        near[b].add(a)
    for v in range(n):
        assert index.neighbors_of(v).tolist() == sorted(near[v])


def test_edge_waypoints_run_along_the_pair() -> None:
    roadmap = hand_roadmap()
    index = RoadmapIndex.of(roadmap)
    reversed_ones = edge_waypoints(roadmap, index, 2)
    assert reversed_ones.tolist() == [
        NODES[1].tolist(),
        INTERMEDIATES[2].tolist(),
        INTERMEDIATES[1].tolist(),
        NODES[3].tolist(),
    ], "listed 3 -> 1: the intermediates run backwards along (1 3)"
    lower = edge_waypoints(roadmap, index, 4)
    assert lower.tolist() == [NODES[2].tolist(), INTERMEDIATES[0].tolist(), NODES[3].tolist()]
    assert edge_waypoints(roadmap, index, 3).tolist() == [NODES[2].tolist()] * 2


def test_edge_motion_follows_the_local_planner() -> None:
    environment = narrow().environment
    world = CollisionWorld(environment)
    roadmap = hand_roadmap()
    index = RoadmapIndex.of(roadmap)
    points = edge_waypoints(roadmap, index, 2)
    steps = segment_counts(world, {0: points[:-1]}, {0: points[1:]})
    # Box diagonal 24; the rotations (0.5, 1, 0.5 rad) need more steps than the moves.
    assert steps.tolist() == [16, 32, 16], "1 % of pi per step of rotation"
    motion = edge_motion(world, roadmap, index, 2)
    frames = motion.configs[0]
    assert list(motion.configs) == [0] and len(frames) == steps.sum() + 1
    marks = np.concatenate([[0], np.cumsum(steps)])
    np.testing.assert_allclose(frames[marks], points, atol=1e-12)
    layout = dof_layout(environment.robots[0], environment.boundary)
    for k, (start, goal) in enumerate(pairwise(points)):
        fractions = np.arange(steps[k] + 1) / steps[k]
        expected = interpolate(layout, start, goal, fractions)
        np.testing.assert_allclose(frames[marks[k] : marks[k + 1] + 1], expected, atol=1e-12)
    middle = frames[marks[1] : marks[2] + 1, 0]  # x, evenly along the middle stretch
    np.testing.assert_allclose(np.diff(middle), 3.0 / 32)


def test_a_long_edge_motion_is_sampled_evenly() -> None:
    world = CollisionWorld(narrow().environment)
    roadmap = hand_roadmap()
    index = RoadmapIndex.of(roadmap)
    full = edge_motion(world, roadmap, index, 2).configs[0]
    sampled = edge_motion(world, roadmap, index, 2, max_frames=5).configs[0]
    assert len(full) == 65
    np.testing.assert_allclose(sampled, full[[0, 16, 32, 48, 64]], atol=1e-12)
    odd = edge_motion(world, roadmap, index, 2, max_frames=4).configs[0]
    np.testing.assert_allclose(odd, full[[0, 21, 43, 64]], atol=1e-12)
    loop = edge_motion(world, roadmap, index, 3).configs[0]
    assert loop.tolist() == [NODES[2].tolist()] * 2, "a self-loop stands still"


def test_polylines_through_the_intermediates_by_hand() -> None:
    environment = narrow().environment
    roadmap = hand_roadmap()
    index = RoadmapIndex.of(roadmap)
    positions, segments, edges = roadmap_intermediates(environment, roadmap, index)
    np.testing.assert_allclose(
        positions, [[-1.5, 3, -6], [1.5, 3, -6], [1.0, 2, -6]], atol=1e-12
    )  # the free body's origin is its position
    # points 5 6 7 after the 5 nodes: (1 3) through 5 and 6, (2 3) through 7
    assert segments.tolist() == [[1, 5], [5, 6], [6, 3], [2, 7], [7, 3]]
    assert edges.tolist() == [2, 2, 2, 4, 4]
    data = roadmap_intermediates_buffer(environment, roadmap, index)
    decoded = decode_roadmap_intermediates(data)
    np.testing.assert_allclose(decoded[0], positions, atol=1e-6)
    assert decoded[1].tolist() == segments.tolist() and decoded[2].tolist() == edges.tolist()


def test_no_intermediates_no_polylines() -> None:
    environment = narrow().environment
    roadmap = Roadmap.from_arrays(IDS, NODES, EDGES)
    index = RoadmapIndex.of(roadmap)
    positions, segments, edges = decode_roadmap_intermediates(
        roadmap_intermediates_buffer(environment, roadmap, index)
    )
    assert (positions.shape, segments.shape, edges.shape) == ((0, 3), (0, 2), (0,))
