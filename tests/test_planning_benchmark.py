"""Benchmarks of planner configurations x seeds: rows, summary, CSV, and the OMPL log read
back the way ``ompl_benchmark_statistics.py`` reads it (into SQLite), with failing runs
recorded and the benchmark going on."""

from __future__ import annotations

import csv
import io
import json
import math
import multiprocessing
import os
import signal
import sqlite3
from collections.abc import Callable
from typing import IO, Any

import numpy as np
import pytest
import trimesh
from pydantic import ValidationError

from vizmo.model import Body, Boundary, Environment, Mesh, MultiBody, Query, QuerySet, Transform
from vizmo.planning.benchmark import (
    CSV_COLUMNS,
    RUN_PROPERTIES,
    STATUSES,
    BenchmarkRequest,
    BenchmarkResult,
    run_benchmark,
)
from vizmo.planning.request import PlanRequest


def box(*extents: float) -> Mesh:
    shape = trimesh.creation.box(extents=extents)
    return Mesh(vertices=shape.vertices, faces=shape.faces)


def gap_problem() -> tuple[Environment, QuerySet]:
    """A planar cube and a wall across x = 0 with a gap from y = 2 to 3.5."""

    def wall(y: float) -> MultiBody:
        place = Transform(position=(0.0, y, 0.0))
        return MultiBody(kind="passive", bodies=[Body(mesh="wall", transform=place)])

    robot = MultiBody(
        kind="active",
        bodies=[Body(mesh="cube", base_type="planar", base_motion="rotational")],
    )
    environment = Environment(
        boundary=Boundary(shape="box", ranges=[(-5, 5), (-5, 5)]),
        multibodies=[robot, wall(0.0), wall(-4.0), wall(5.5)],
        meshes={"cube": box(0.5, 0.5, 0.5), "wall": box(1.0, 4.0, 1.0)},
    )
    queries = QuerySet(
        queries=[Query(waypoints={0: np.array([[-3.0, 0.0, 0.0], [3.0, 0.5, math.pi / 2]])})]
    )
    return environment, queries


REQUEST = BenchmarkRequest(
    runs=[
        PlanRequest(planner="rrtconnect", time_limit=5.0),
        PlanRequest(planner="PRM", time_limit=5.0, params={"max_nearest_neighbors": 8}),
    ],
    seeds=[3, 14, 15],
)


@pytest.fixture(scope="module")
def benchmark() -> tuple[BenchmarkResult, list[tuple[int, int]]]:
    environment, queries = gap_problem()
    calls: list[tuple[int, int]] = []
    result = run_benchmark(
        environment, queries, REQUEST, progress=lambda done, total: calls.append((done, total))
    )
    return result, calls


def test_every_configuration_runs_once_per_seed(benchmark) -> None:
    result, calls = benchmark
    assert calls == [(k, 6) for k in range(1, 7)]
    assert [(r.config, r.seed) for r in result.rows] == [
        (c, s) for c in (0, 1) for s in (3, 14, 15)
    ]
    assert [r.planner for r in result.rows] == ["RRTConnect"] * 3 + ["PRM"] * 3
    for row in result.rows:
        assert row.error is None
        assert row.solved and row.exact
        assert 0 < row.time < 5.0
        assert row.path_length >= row.simplified_length > 6.0
        assert row.nodes >= 2 and row.edges >= 1 and row.collision_checks > row.nodes
    assert result.rows[3].params == {"max_nearest_neighbors": 8}
    assert result.duration > sum(r.time for r in result.rows)


def test_summary_per_configuration(benchmark) -> None:
    result, _ = benchmark
    summary = result.summary()
    assert [(s.label, s.runs, s.solved, s.errors) for s in summary] == [
        ("RRTConnect", 3, 3, 0),
        ("PRM", 3, 3, 0),
    ]
    for s, rows in zip(summary, (result.rows[:3], result.rows[3:]), strict=True):
        times = [r.time for r in rows]
        assert s.success_rate == 1.0
        assert s.time_median == pytest.approx(float(np.median(times)))
        assert min(times) <= s.time_q1 <= s.time_median <= s.time_q3 <= max(times)
        assert s.path_length_median == pytest.approx(
            float(np.median([r.path_length for r in rows]))
        )
        assert s.collision_checks_median == float(np.median([r.collision_checks for r in rows]))


def test_csv_has_one_line_per_run(benchmark) -> None:
    result, _ = benchmark
    reader = csv.DictReader(io.StringIO(result.to_csv()))
    assert tuple(reader.fieldnames or ()) == CSV_COLUMNS
    lines = list(reader)
    assert len(lines) == 6
    for line, row in zip(lines, result.rows, strict=True):
        assert line["planner"] == row.planner
        assert int(line["seed"]) == row.seed
        assert line["solved"] == "1" and line["error"] == ""
        assert float(line["time"]) == row.time
        assert int(line["collision_checks"]) == row.collision_checks
        assert json.loads(line["params"]) == row.params


# --- the OMPL log, read as ompl_benchmark_statistics.py reads it ---------------------------


def read_value(log: IO[str], index: int, expected: dict[int, str] | None) -> str | None:
    """``readLogValue``: the token at ``index`` of the next line, if its tokens at the
    expected positions match (else the line is put back and None returned)."""
    start = log.tell()
    tokens = log.readline().split()
    for position, token in (expected or {}).items():
        if tokens[position] != token:
            log.seek(start)
            return None
    return tokens[index]


def required(log: IO[str], index: int, expected: dict[int, str] | None = None) -> str:
    value = read_value(log, index, expected)
    assert value is not None, f"expected {expected}"
    return value


def multiline(log: IO[str], optional: bool) -> str | None:
    start = log.tell()
    line = log.readline()
    if not line.startswith("<<<|"):
        assert optional, "expected <<<|"
        log.seek(start)
        return None
    value = ""
    line = log.readline()
    while not line.startswith("|>>>"):
        assert line, "expected |>>>"
        value += line
        line = log.readline()
    return value


def read_log(text: str) -> dict[str, Any]:
    """The log's experiment and planners; the runs also go into SQLite tables built the way
    the script builds them (a column per property, named and typed from the log)."""
    log = io.StringIO(text)
    start = log.tell()
    library = read_value(log, 0, {1: "version"}) or "OMPL"
    log.seek(start)
    version = read_value(log, -1, {1: "version"}) or "0.0.0"
    name = required(log, -1, {0: "Experiment"})
    count = int(read_value(log, 0, {-2: "experiment", -1: "properties"}) or 0)
    properties = {}
    for _ in range(count):
        entry = log.readline().strip().split(" = ")
        name_and_type = entry[0].split(" ")
        properties["".join(name_and_type[:-1]).replace("-", "_")] = (entry[1], name_and_type[-1])
    host = required(log, -1, {0: "Running"})
    line = log.readline()
    assert line.startswith("Starting")
    date = " ".join(line.split()[2:])
    setup = multiline(log, optional=False)
    cpu = multiline(log, optional=True)
    seed = required(log, 0, {-2: "random", -1: "seed"})
    time_limit = float(required(log, 0, {-3: "seconds", -2: "per", -1: "run"}))
    memory_limit = float(required(log, 0, {-3: "MB", -2: "per", -1: "run"}))
    runs_per_planner = int(read_value(log, 0, {-3: "runs", -2: "per", -1: "planner"}) or -1)
    total = float(required(log, 0, {-3: "collect", -2: "the", -1: "data"}))
    enums = []
    for _ in range(int(read_value(log, 0, {-2: "enum"}) or 0)):
        enums.append(log.readline()[:-1].split("|"))
    database = sqlite3.connect(":memory:")
    database.execute("CREATE TABLE runs (id INTEGER PRIMARY KEY AUTOINCREMENT, plannerid INT)")
    planners = []
    for planner_id in range(int(required(log, 0, {-1: "planners"}))):
        planner = log.readline()[:-1]
        common = [log.readline()[:-1] for _ in range(int(log.readline().split()[0]))]
        columns = [c[1] for c in database.execute("PRAGMA table_info(runs)")]
        names = ["plannerid"]
        for _ in range(int(log.readline().split()[0])):
            field = log.readline().split()
            column = "_".join(field[:-1])
            if column not in columns:
                database.execute(f"ALTER TABLE runs ADD {column} {field[-1]}")
            names.append(column)
        insert = f"INSERT INTO runs ({','.join(names)}) VALUES ({','.join('?' * len(names))})"
        rows = []
        for _ in range(int(log.readline().split()[0])):
            values = [
                None if not x or x in ("nan", "inf") else x for x in log.readline().split("; ")[:-1]
            ]
            assert len(values) == len(names) - 1
            database.execute(insert, (planner_id, *values))
            rows.append(dict(zip(names[1:], values, strict=True)))
        assert log.readline().strip() == "."
        planners.append({"name": planner, "common": common, "columns": names[1:], "runs": rows})
    assert log.read() == ""
    return {
        "version": f"{library} {version}",
        "name": name,
        "properties": properties,
        "host": host,
        "date": date,
        "setup": setup,
        "cpu": cpu,
        "seed": seed,
        "time_limit": time_limit,
        "memory_limit": memory_limit,
        "runs_per_planner": runs_per_planner,
        "total": total,
        "enums": enums,
        "planners": planners,
        "database": database,
    }


def test_ompl_log_reads_back(benchmark) -> None:
    result, _ = benchmark
    parsed = read_log(result.to_ompl_log("gap benchmark", "gap.env"))
    assert str(parsed["version"]).startswith("OMPL ")
    assert parsed["name"] == "gap_benchmark"
    assert parsed["properties"]["environment"] == ("gap.env", "TEXT")
    assert parsed["seed"] == "3"
    assert parsed["time_limit"] == 5.0
    assert parsed["runs_per_planner"] == 3
    assert parsed["total"] == pytest.approx(result.duration)
    assert parsed["enums"] == [["status", *STATUSES]]
    assert "RRTConnect" in str(parsed["setup"])
    planners = parsed["planners"]
    assert isinstance(planners, list)
    assert [p["name"] for p in planners] == ["geometric_RRTConnect", "geometric_PRM"]
    assert "max_nearest_neighbors = 8" in planners[1]["common"]
    for planner, rows in zip(planners, (result.rows[:3], result.rows[3:]), strict=True):
        assert planner["columns"] == sorted("_".join(p.split()[:-1]) for p in RUN_PROPERTIES)
        assert len(planner["runs"]) == len(rows)
        for logged, row in zip(planner["runs"], rows, strict=True):
            assert logged["solved"] == "1" and logged["status"] == str(
                STATUSES.index("Exact solution")
            )
            assert float(logged["time"]) == row.time
            assert int(logged["graph_states"]) == row.nodes
            assert int(logged["seed"]) == row.seed
    database = parsed["database"]
    assert isinstance(database, sqlite3.Connection)
    ((count, solved),) = database.execute("SELECT count(*), sum(solved) FROM runs")
    assert (count, solved) == (6, 6)


# --- failures --------------------------------------------------------------------------------


def kill_worker_after(run: int) -> Callable[[int, int], None]:
    """A progress callback that kills the benchmark's worker process after run ``run``."""

    def progress(done: int, total: int) -> None:
        if done == run:
            for child in multiprocessing.active_children():
                if child.name == "benchmark" and child.pid is not None:
                    os.kill(child.pid, signal.SIGKILL)
                    child.join()

    return progress


def test_failed_runs_are_recorded_and_the_benchmark_goes_on() -> None:
    """An unknown planner (refused), a crashed worker (killed between runs) and a run past its
    time limit (killed) are unsolved rows with errors; the other runs have results."""
    environment, queries = gap_problem()
    request = BenchmarkRequest(
        runs=[
            PlanRequest(planner="RRTConnect", time_limit=3.0),
            PlanRequest(planner="NoSuchPlanner", time_limit=1.0),
            PlanRequest(planner="RRTConnect", time_limit=3.0),
            PlanRequest(planner="RRTstar", time_limit=0.3),
            PlanRequest(planner="RRTConnect", time_limit=3.0),
        ],
        seeds=[7],
        grace=0.0,
    )
    result = run_benchmark(environment, queries, request, progress=kill_worker_after(2))
    errors = [r.error for r in result.rows]
    assert errors[0] is None and errors[4] is None
    assert errors[1] is not None and "NoSuchPlanner" in errors[1]
    assert errors[2] is not None and "died" in errors[2]
    assert errors[3] is not None and "timed out" in errors[3]
    assert [r.solved for r in result.rows] == [True, False, False, False, True]
    assert result.rows[3].time >= 0.3
    assert result.request.labels() == [
        "RRTConnect_0",
        "NoSuchPlanner",
        "RRTConnect_2",
        "RRTstar",
        "RRTConnect_4",
    ]
    summary = result.summary()
    assert [s.errors for s in summary] == [0, 1, 1, 1, 0]
    assert summary[1].path_length_median is None
    parsed = read_log(result.to_ompl_log("failures", "gap"))
    planners = parsed["planners"]
    assert isinstance(planners, list)
    crashed = planners[2]["runs"][0]
    assert crashed["status"] == str(STATUSES.index("Crash"))
    assert crashed["solution_length"] is None


def test_runs_in_the_calling_process_repeat_the_workers_runs(benchmark) -> None:
    """The same configuration and seed in this process: the same tree as the second run of
    the worker gave (a reused worker reseeds OMPL as a new process would)."""
    environment, queries = gap_problem()
    request = BenchmarkRequest(runs=[REQUEST.runs[0]], seeds=[14])
    result = run_benchmark(environment, queries, request, isolate=False)
    (row,) = result.rows
    worker_row = benchmark[0].rows[1]
    assert (row.solved, row.error) == (True, None)
    assert (row.seed, row.nodes, row.edges) == (worker_row.seed, worker_row.nodes, worker_row.edges)
    assert row.path_length == worker_row.path_length


def test_requests_are_checked() -> None:
    with pytest.raises(ValidationError):
        BenchmarkRequest(runs=[PlanRequest()], seeds=[0])
    with pytest.raises(ValidationError):
        BenchmarkRequest(runs=[], seeds=[1])
    with pytest.raises(ValidationError):
        BenchmarkRequest(runs=[PlanRequest()], seeds=[])
    request = BenchmarkRequest(runs=[PlanRequest(planner="prm"), PlanRequest()], seeds=[1, 2])
    assert request.labels() == ["PRM_0", "PRM_1"]
    jobs = list(request.jobs())
    assert [(c, j.seed, j.query) for c, j in jobs] == [(0, 1, 0), (0, 2, 0), (1, 1, 0), (1, 2, 0)]
