"""Skeleton ``.graph`` files: vertex ids, edges with intermediates, validation, round trips."""

from __future__ import annotations

import pathlib

import numpy as np
import pytest
from hypothesis import given

from tests.samples_vizmo import SKELETON_GRAPH
from tests.strategies_vizmo import skeletons
from vizmo.errors import FormatError
from vizmo.formats import skeleton
from vizmo.model import Skeleton


def test_sample_arrays() -> None:
    graph = skeleton.loads(SKELETON_GRAPH)
    assert graph.ids.tolist() == [10, 11, 12, 13]
    assert graph.points[3].tolist() == [0, 5, 1.5]
    assert graph.edges.tolist() == [[0, 1], [1, 2], [2, 3]]
    assert graph.intermediate_offsets.tolist() == [0, 2, 2, 3]
    assert graph.intermediates.tolist() == [[1.5, 0.25, 0], [3.5, -0.25, 0], [2.5, 5, 0.75]]
    assert graph.edge_polyline(1).tolist() == [[5, 0, 0], [5, 5, 0]]
    assert (graph.vertex_count, graph.edge_count) == (4, 3)
    assert skeleton.dumps(graph) == SKELETON_GRAPH


def test_ids_in_any_order_and_lines_carry_no_meaning() -> None:
    graph = skeleton.loads("2 1 7 0 0 0 -3 1 1 1 -3 7 1 0.5 0.5 0.5")
    assert graph.edges.tolist() == [[1, 0]]
    assert graph.edge_polyline(0).tolist() == [[1, 1, 1], [0.5, 0.5, 0.5], [0, 0, 0]]
    assert skeleton.loads("0 0\n") == Skeleton.from_polylines(
        np.zeros(0, np.int64), np.zeros((0, 3)), np.zeros((0, 2)), []
    )


def test_large_skeleton_reads_in_bulk() -> None:
    count = 20_000
    points = np.arange(3 * count, dtype=np.float64).reshape(count, 3) / 7
    rows = "\n".join(f"{i} {x!r} {y!r} {z!r}" for i, (x, y, z) in enumerate(points.tolist()))
    edges = "\n".join(f"{i} {i + 1} 0" for i in range(count - 1))
    graph = skeleton.loads(f"{count} {count - 1}\n{rows}\n{edges}\n")
    assert np.array_equal(graph.points, points)
    assert graph.edges[-1].tolist() == [count - 2, count - 1]


@pytest.mark.parametrize(
    ("text", "line", "column", "message"),
    [
        ("", 1, None, "unexpected end of file"),
        ("99999 0\n0 0 0 0\n", 1, 1, "ends before its 99999 vertices"),
        ("1 5000\n0 0 0 0\n", 1, 3, "ends before its 5000 edges"),
        ("2 0\n0 0 0 0\n0 1 1 1\n", 3, 1, "repeated vertex id"),
        ("2 1\n0 0 0 0\n1 1 1 1\n0 2 0\n", 4, 3, "no such vertex"),
        ("2 1\n0 0 0 0\n1 1 1 1\n0 1 2 0 0 0\n", 4, 5, "ends before its 2 intermediate points"),
        ("2 0\n0 0 0 0\n1 1 inf 1\n", 3, 5, "bad number"),
        ("2 0\n0 0 0 0\n1.5 1 1 1\n", 3, 1, "bad integer"),
        ("1 0\n9999999999999999999 0 0 0\n", 2, 1, "out of range"),
        ("1 0\n0 0 0 0\n7\n", 3, 1, "after the last edge"),
        ("1 1\n0 0 0 0\n0 0 -1\n", 3, 5, "out of range"),
    ],
)
def test_errors_say_where(text: str, line: int, column: int | None, message: str) -> None:
    with pytest.raises(FormatError, match=message) as error:
        skeleton.loads(text, file="x.graph")
    assert (error.value.file, error.value.line, error.value.column) == ("x.graph", line, column)


def test_model_refuses_inconsistent_arrays() -> None:
    with pytest.raises(ValueError, match="unique"):
        Skeleton.from_polylines(np.array([1, 1]), np.zeros((2, 3)), np.zeros((0, 2)), [])
    with pytest.raises(ValueError, match="vertex rows"):
        Skeleton.from_polylines(
            np.array([1]), np.zeros((1, 3)), np.array([[0, 1]]), [np.zeros((0, 3))]
        )


def test_read_and_write_files(tmp_path: pathlib.Path) -> None:
    source = tmp_path / "a.graph"
    source.write_text(SKELETON_GRAPH)
    target = tmp_path / "out" / "b.graph"
    skeleton.write(skeleton.read(source), target)
    assert target.read_text() == SKELETON_GRAPH
    with pytest.raises(FormatError, match="no such file"):
        skeleton.read(tmp_path / "missing.graph")


@given(skeletons())
def test_round_trip(graph: Skeleton) -> None:
    text = skeleton.dumps(graph)
    once = skeleton.loads(text)
    assert once == graph
    assert skeleton.dumps(once) == text
