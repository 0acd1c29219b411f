"""``.query`` files: starts and goals, trailing junk, several queries, units, round trips."""

from __future__ import annotations

import math
import pathlib

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from tests.samples_cfg import (
    JUNK_QUERY,
    LEGACY_QUERY,
    MULTI_QUERY,
    NARROW_QUERY,
    planar_environment,
    volumetric_environment,
)
from vizmo.errors import FormatError
from vizmo.formats import query
from vizmo.model import Environment, Query, QuerySet


def test_narrow_plates_query_in_radians() -> None:
    queries = query.loads(NARROW_QUERY, environment=volumetric_environment())
    (only,) = queries.queries
    start, goal = only.waypoints[0]
    assert start.tolist() == [0, 0, 8, 0, 0, 0]
    assert goal.tolist() == [0, 0, -8, math.pi / 2, 0, -math.pi / 4]


def test_without_environment_values_are_kept() -> None:
    (only,) = query.loads(NARROW_QUERY).queries
    assert only.waypoints[0][1].tolist() == [0, 0, -8, 0.5, 0, -0.25]


def test_trailing_junk_is_ignored() -> None:
    (only,) = query.loads(JUNK_QUERY, environment=planar_environment()).queries
    assert only.waypoints[0].tolist() == [[-5.5, 2, 0], [5.5, -2, math.pi / 2]]


def test_several_queries() -> None:
    queries = query.loads(MULTI_QUERY)
    assert [q.waypoint_count for q in queries.queries] == [2, 3]
    assert queries.configuration_count == 5
    text = query.dumps(queries)
    assert text.splitlines()[2] == "#VIZMO_QUERY"
    assert query.loads(text) == queries


def test_pmpl_reads_the_first_query_only() -> None:
    """What PMPL sees: cfg lines until the first one that fails (the directive)."""
    first = query.dumps(query.loads(MULTI_QUERY)).split("#VIZMO_QUERY")[0]
    assert query.loads(first) == QuerySet(queries=query.loads(MULTI_QUERY).queries[:1])


def test_legacy_query_has_turns() -> None:
    queries = query.loads(LEGACY_QUERY, environment=planar_environment())
    assert queries.queries[0].waypoints[0][:, 2].tolist() == [math.pi / 2, 3 * math.pi / 2]
    assert query.loads(LEGACY_QUERY).queries[0].waypoints[0][0].tolist() == [-5.5, 2, 0.25]


def test_environment_disambiguates_a_legacy_file_of_whole_numbers() -> None:
    text = "0 5 2\n1 4 3\n"
    guessed = query.loads(text + "0 1 1\n1 2 2\n").queries[0]
    assert sorted(guessed.waypoints) == [0, 1]
    legacy = query.loads(text, environment=planar_environment()).queries[0]
    assert legacy.waypoints[0][:, :2].tolist() == [[0, 5], [1, 4]]


def test_multi_robot_query_is_interleaved() -> None:
    environment = planar_environment(robots=2)
    text = "0 0 0 0\n1 1 1 0\n0 2 2 0.5\n1 3 3 1\n"
    queries = query.loads(text, environment=environment)
    waypoints = queries.queries[0].waypoints
    assert waypoints[0][:, 0].tolist() == [0, 2]
    assert waypoints[1][:, 0].tolist() == [1, 3]
    assert [line.split()[0] for line in query.dumps(queries, environment).splitlines()] == [
        "0",
        "1",
        "0",
        "1",
    ]


def test_dumps_is_pmpl_layout() -> None:
    text = query.dumps(
        query.loads(JUNK_QUERY, environment=planar_environment()), planar_environment()
    )
    assert text == (
        "   0 -5.50000000000000000e+00 2.00000000000000000e+00 0.00000000000000000e+00\n"
        "   0 5.50000000000000000e+00 -2.00000000000000000e+00 5.00000000000000000e-01\n"
    )


@pytest.mark.parametrize(
    ("text", "line", "column", "message"),
    [
        ("0 1 2\n", 1, None, "needs a start and at least one goal"),
        ("0 1 2\n0 1 2 3\n", 2, 7, "wrong number of configuration values"),
        ("0 1 2\n0 1 x\n", 2, 5, "bad number"),
        ("junk\n", 1, 1, "bad robot index"),
        ("", 1, None, "no configurations"),
        ("# only a comment\n\n", 2, None, "no configurations"),
    ],
)
def test_errors_say_where(text: str, line: int, column: int | None, message: str) -> None:
    with pytest.raises(FormatError, match=message) as error:
        query.loads(text, file="x.query")
    assert (error.value.file, error.value.line, error.value.column) == ("x.query", line, column)


def test_robot_missing_from_the_environment() -> None:
    with pytest.raises(FormatError, match="no such robot") as error:
        query.loads("0 0 0 0\n1 0 0 0\n0 1 1 0\n1 1 1 0\n", environment=planar_environment())
    assert (error.value.line, error.value.column) == (2, 1)


def test_read_and_write_files(tmp_path: pathlib.Path) -> None:
    source = tmp_path / "narrow.query"
    source.write_text(NARROW_QUERY)
    queries = query.read(source, environment=volumetric_environment())
    target = tmp_path / "out" / "copy.query"
    query.write(queries, target, environment=volumetric_environment())
    assert query.read(target, environment=volumetric_environment()) == queries
    (tmp_path / "bad.query").write_text("0 1\n")
    with pytest.raises(FormatError) as error:
        query.read(tmp_path / "bad.query")
    assert error.value.file == str(tmp_path / "bad.query")
    with pytest.raises(FormatError, match="no such file"):
        query.read(tmp_path / "missing.query")


VALUES = st.floats(-1e3, 1e3, allow_nan=False, allow_infinity=False)


@st.composite
def query_sets(draw: st.DrawFn, robots: int, dofs: int | None) -> QuerySet:
    """Queries of up to ``robots`` robots, each robot with one width (``dofs`` or drawn)."""
    widths = [dofs or draw(st.integers(1, 6)) for _ in range(robots)]
    queries = []
    for _ in range(draw(st.integers(1, 3))):
        count = draw(st.integers(2, 4))
        waypoints = {}
        for robot in range(draw(st.integers(1, robots))):
            row = st.lists(VALUES, min_size=widths[robot], max_size=widths[robot])
            waypoints[robot] = np.array(draw(st.lists(row, min_size=count, max_size=count)))
        queries.append(Query(waypoints=waypoints))
    return QuerySet(queries=queries)


def _round_trip(queries: QuerySet, environment: Environment | None) -> None:
    text = query.dumps(queries, environment)
    once = query.loads(text, environment=environment)
    again = query.dumps(once, environment)
    assert query.loads(again, environment=environment) == once
    assert query.dumps(query.loads(again, environment=environment), environment) == again
    for a, b in zip(once.queries, queries.queries, strict=True):
        for robot, values in b.waypoints.items():
            assert np.allclose(a.waypoints[robot], values, rtol=1e-15, atol=1e-12)


@given(query_sets(robots=2, dofs=None))
def test_round_trip_without_environment(queries: QuerySet) -> None:
    _round_trip(queries, None)


@given(query_sets(robots=2, dofs=3))
def test_round_trip_with_environment(queries: QuerySet) -> None:
    _round_trip(queries, planar_environment(robots=2))
