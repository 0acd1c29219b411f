"""Benchmarks: K planner configurations x N seeds on one problem, with per-run rows, a summary
per configuration, CSV, and OMPL's benchmark log (what ``ompl_benchmark_statistics.py`` turns
into the database that Planner Arena shows).

**Isolation.** Runs go, one after another, to a worker process started with ``spawn``: a run
that crashes it (a segfault in OMPL, the OOM killer) or outlives its time limit by ``grace``
seconds is killed and recorded as an unsolved run with an error, and the next run gets a new
worker. One worker serves every run until then, so a benchmark pays the start of a process
(importing OMPL, fcl and trimesh: about a second) once, not per run; each run builds its
problem (collision world, planner) afresh and reseeds OMPL, as a new process would. With
``isolate=False`` the runs go in the calling process instead (no protection from a crash).

**The log** follows ``ompl::tools::Benchmark::saveResultsToStream`` (OMPL 1.5+): version,
experiment name and properties, host, date, the setup and CPU blocks, seed, time and memory
limits, run count, total time, the status enum, then per planner its name, common
properties (the configuration's parameters), the run properties with their types (sorted by
name, as OMPL sorts them) and one line per run, values followed by ``"; "``, and a ``.``.
Property names and meanings are OMPL's where it has them: ``solved`` is an *exact*
solution, ``graph states``/``graph motions`` the roadmap's nodes and (undirected) edges.
"""

from __future__ import annotations

import contextlib
import csv
import io
import json
import math
import multiprocessing
import os
import platform
import socket
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from datetime import datetime
from importlib import metadata
from multiprocessing.connection import Connection
from multiprocessing.process import BaseProcess
from typing import Any

import numpy as np
from pydantic import BaseModel, Field, field_validator

from vizmo.model import Environment, QuerySet
from vizmo.planning.catalog import CatalogError
from vizmo.planning.request import ParamValue, PlanRequest
from vizmo.planning.run import find_planner, plan_request

GRACE = 10.0
"""Seconds a run may take beyond its time limit (building the problem, simplifying the path)
before it counts as hung and is killed."""
STARTUP = 120.0
"""Seconds a new worker may take to import what it needs and say it is ready."""

_CONTEXT = multiprocessing.get_context("spawn")

STATUSES = (
    "Unknown status",
    "Invalid start",
    "Invalid goal",
    "Unrecognized goal type",
    "Timeout",
    "Approximate solution",
    "Exact solution",
    "Crash",
    "Abort",
    "Infeasible",
)
"""OMPL's ``PlannerStatus`` values (2.0) in enum order, as ``asString`` names them."""
_TIMEOUT, _APPROXIMATE, _EXACT, _CRASH = 4, 5, 6, 7

RUN_PROPERTIES = {
    "time REAL": "time",
    "solved BOOLEAN": "exact",
    "approximate solution BOOLEAN": "approximate",
    "status ENUM": "status",
    "solution length REAL": "path_length",
    "simplified solution length REAL": "simplified_length",
    "graph states INTEGER": "nodes",
    "graph motions INTEGER": "edges",
    "collision checks INTEGER": "collision_checks",
    "seed INTEGER": "seed",
}
"""Log property (name and type) -> the run's field it holds."""

CSV_COLUMNS = (
    "config",
    "label",
    "planner",
    "params",
    "seed",
    "solved",
    "exact",
    "time",
    "path_length",
    "simplified_length",
    "nodes",
    "edges",
    "collision_checks",
    "error",
)


class BenchmarkRequest(BaseModel):
    """Every configuration of ``runs`` run once per seed of ``seeds`` on query ``query``."""

    runs: list[PlanRequest] = Field(
        min_length=1, description="planner configurations; each run replaces seed and query"
    )
    seeds: list[int] = Field(min_length=1, description="OMPL's random seeds, one run each")
    query: int = Field(default=0, ge=0, description="the query of the query set to solve")
    grace: float = Field(
        default=GRACE, ge=0, description="seconds past a run's time limit before it is killed"
    )

    @field_validator("seeds")
    @classmethod
    def _seeds_in_range(cls, seeds: list[int]) -> list[int]:
        for seed in seeds:
            if not 0 < seed < 2**32:
                raise ValueError(f"seed {seed} is out of range: OMPL takes 1 to 2**32 - 1")
        return seeds

    def labels(self) -> list[str]:
        """A name per configuration: its planner's (as the catalog spells it), with the
        configuration's index appended where several configurations share a planner."""
        names = [planner_name(r.planner) for r in self.runs]
        return [name if names.count(name) == 1 else f"{name}_{i}" for i, name in enumerate(names)]

    def jobs(self) -> Iterator[tuple[int, PlanRequest]]:
        """(configuration index, the request of one run) in run order: configuration by
        configuration, seed by seed."""
        for i, run in enumerate(self.runs):
            for seed in self.seeds:
                yield i, run.model_copy(update={"seed": seed, "query": self.query})


class BenchmarkRun(BaseModel):
    """One run's row."""

    config: int
    label: str
    planner: str
    params: dict[str, ParamValue]
    seed: int
    solved: bool = False
    exact: bool = False
    time: float = 0.0
    path_length: float = math.nan
    """NaN without a solution."""
    simplified_length: float = math.nan
    nodes: int = 0
    edges: int = 0
    collision_checks: int = 0
    error: str | None = None
    """Why the run gave no result: the planner refused the problem, the worker crashed, or
    the run outlived its time limit and was killed."""

    @property
    def status(self) -> int:
        if self.error is not None:
            return _CRASH
        if self.exact:
            return _EXACT
        return _APPROXIMATE if self.solved else _TIMEOUT

    @property
    def approximate(self) -> bool:
        return self.solved and not self.exact


class PlannerSummary(BaseModel):
    """One configuration's runs in figures (medians and quartiles of all its runs' times, the
    median length over its solved runs, the median checks over runs without an error)."""

    config: int
    label: str
    planner: str
    params: dict[str, ParamValue]
    runs: int
    solved: int
    success_rate: float
    errors: int
    time_median: float
    time_q1: float
    time_q3: float
    path_length_median: float | None
    collision_checks_median: float | None


def _text(value: object) -> str:
    """A log or CSV value: booleans as 1/0 (as OMPL writes them), floats round-tripping,
    NaN left empty."""
    if isinstance(value, bool):
        return "1" if value else "0"
    if isinstance(value, float):
        return "" if math.isnan(value) else repr(value)
    return "" if value is None else str(value)


class BenchmarkResult(BaseModel):
    request: BenchmarkRequest
    rows: list[BenchmarkRun]
    started: datetime
    duration: float
    """Seconds the whole benchmark took (worker starts included)."""
    host: str

    def summary(self) -> list[PlannerSummary]:
        out = []
        labels = self.request.labels()
        for i, run in enumerate(self.request.runs):
            rows = [r for r in self.rows if r.config == i]
            times = np.array([r.time for r in rows])
            lengths = [r.path_length for r in rows if r.solved]
            checks = [r.collision_checks for r in rows if r.error is None]
            solved = sum(r.solved for r in rows)
            out.append(
                PlannerSummary(
                    config=i,
                    label=labels[i],
                    planner=rows[0].planner if rows else run.planner,
                    params=dict(run.params),
                    runs=len(rows),
                    solved=solved,
                    success_rate=solved / len(rows) if rows else 0.0,
                    errors=sum(r.error is not None for r in rows),
                    time_median=float(np.median(times)) if rows else math.nan,
                    time_q1=float(np.percentile(times, 25)) if rows else math.nan,
                    time_q3=float(np.percentile(times, 75)) if rows else math.nan,
                    path_length_median=float(np.median(lengths)) if lengths else None,
                    collision_checks_median=float(np.median(checks)) if checks else None,
                )
            )
        return out

    def to_csv(self) -> str:
        """One line per run under a header of :data:`CSV_COLUMNS` (params as JSON)."""
        out = io.StringIO()
        writer = csv.writer(out, lineterminator="\n")
        writer.writerow(CSV_COLUMNS)
        for row in self.rows:
            values = row.model_dump()
            values["params"] = json.dumps(row.params, sort_keys=True)
            writer.writerow([_text(values[c]) for c in CSV_COLUMNS])
        return out.getvalue()

    def to_ompl_log(self, name: str, environment_name: str) -> str:
        """The benchmark as OMPL writes its log (see the module's docstring). The reader
        takes the experiment's name as one word: spaces in ``name`` become underscores."""
        request = self.request
        lines = [
            f"OMPL version {_ompl_version()}",
            f"Experiment {'_'.join(name.split()) or 'NO_NAME'}",  # the reader takes one word
            "3 experiment properties",
            f"environment TEXT = {_one_line(environment_name)}",
            f"query INTEGER = {request.query}",
            f"planner configurations INTEGER = {len(request.runs)}",
            f"Running on {''.join(self.host.split()) or 'UNKNOWN'}",
            f"Starting at {self.started.strftime('%Y-%b-%d %H:%M:%S.%f')}",
            "<<<|",
            *self._setup_lines(environment_name),
            "|>>>",
            "<<<|",
            f"{platform.processor() or platform.machine()}, {os.cpu_count()} logical cores",
            "|>>>",
            f"{request.seeds[0]} is the random seed",
            f"{max(r.time_limit for r in request.runs)!r} seconds per run",
            "0 MB per run",
            f"{len(request.seeds)} runs per planner",
            f"{self.duration!r} seconds spent to collect the data",
            "1 enum type",
            "|".join(["status", *STATUSES]),
            f"{len(request.runs)} planners",
        ]
        properties = sorted(RUN_PROPERTIES)
        for i, label in enumerate(request.labels()):
            run = request.runs[i]
            common = {
                **{k: _text(v) for k, v in run.params.items()},
                "sampler": run.sampler or "uniform",
                "longest_valid_segment_fraction": repr(run.resolution),
                "simplify": _text(run.simplify),
            }
            rows = [r for r in self.rows if r.config == i]
            lines += [f"geometric_{label}", f"{len(common)} common properties"]
            lines += [f"{k} = {_one_line(common[k])}" for k in sorted(common)]
            lines += [f"{len(properties)} properties for each run", *properties]
            lines.append(f"{len(rows)} runs")
            for row in rows:
                values = [_run_value(row, RUN_PROPERTIES[p]) for p in properties]
                lines.append("".join(f"{v}; " for v in values))
            lines.append(".")
        return "\n".join(lines) + "\n"

    def _setup_lines(self, environment_name: str) -> list[str]:
        out = [f"Environment: {_one_line(environment_name)}", f"Query: {self.request.query}"]
        for label, run in zip(self.request.labels(), self.request.runs, strict=True):
            settings = run.model_dump(exclude={"seed", "query"})
            out.append(f"{label}: {json.dumps(settings, sort_keys=True)}")
        return [line for line in out if not line.startswith("|>>>")]


def _run_value(row: BenchmarkRun, field: str) -> str:
    if field in ("path_length", "simplified_length") and not row.solved:
        return ""
    if field == "status":
        return str(row.status)
    if field == "approximate":
        return _text(row.approximate)
    value: object = getattr(row, field)
    return _text(value)


def _one_line(text: str) -> str:
    """Text for one log line: no line breaks, no ``"; "`` (the run separator)."""
    return " ".join(text.split()).replace("; ", ", ")


def _ompl_version() -> str:
    try:
        return metadata.version("ompl")
    except metadata.PackageNotFoundError:
        return "0.0.0"


# --- running --------------------------------------------------------------------------------


def planner_name(name: str) -> str:
    """The catalog's spelling of a planner name (as given when it is unknown)."""
    try:
        return find_planner(name).name
    except CatalogError:
        return name


def _plan_once(environment: Environment, queries: QuerySet, request: PlanRequest) -> dict[str, Any]:
    """One run's figures, or its error."""
    try:
        result = plan_request(environment, queries, request)
    except Exception as error:  # any failure of one run is that run's result
        return {"error": f"{type(error).__name__}: {error}"}
    return {
        "solved": result.solved,
        "exact": result.exact,
        "time": result.time,
        "path_length": result.path_length if result.solved else math.nan,
        "simplified_length": result.simplified_length if result.solved else math.nan,
        "nodes": result.nodes,
        "edges": result.edges,
        "collision_checks": result.collision_checks,
    }


def _serve(connection: Connection, environment: Environment, queries: QuerySet) -> None:
    """A worker: runs each request it is sent, sends back its figures; stops on None."""
    connection.send("ready")
    while True:
        message = connection.recv()
        if message is None:
            return
        connection.send(_plan_once(environment, queries, PlanRequest.model_validate(message)))


@dataclass
class _Worker:
    process: BaseProcess
    connection: Connection

    @classmethod
    def start(cls, environment: Environment, queries: QuerySet) -> _Worker:
        ours, theirs = _CONTEXT.Pipe()
        process = _CONTEXT.Process(
            target=_serve, args=(theirs, environment, queries), daemon=True, name="benchmark"
        )
        process.start()
        theirs.close()
        worker = cls(process, ours)
        if not ours.poll(STARTUP) or worker.receive() != "ready":
            worker.stop()
            raise RuntimeError(f"a benchmark worker did not start within {STARTUP:g} s")
        return worker

    def receive(self) -> object:
        try:
            return self.connection.recv()
        except (EOFError, OSError):
            return None

    def run(self, request: PlanRequest, timeout: float) -> dict[str, Any] | None:
        """The run's figures, or None when the worker died or ran out of time (it is then
        stopped)."""
        try:
            self.connection.send(request.model_dump())
        except (BrokenPipeError, OSError):
            return None
        if not self.connection.poll(timeout):
            return None
        answer = self.receive()
        return answer if isinstance(answer, dict) else None

    def why(self, timeout: float) -> str:
        """What ended the worker's last run: killed for time, or died (how)."""
        self.process.join(0.2)
        code = self.process.exitcode
        if code is None:
            return f"timed out: no result within {timeout:g} s; the run was killed"
        return f"the run's process died (exit code {code})"

    def stop(self) -> None:
        with contextlib.suppress(OSError):
            self.connection.send(None)
        self.process.join(1.0)
        if self.process.is_alive():
            self.process.kill()
            self.process.join()
        self.connection.close()


def run_benchmark(
    environment: Environment,
    queries: QuerySet,
    request: BenchmarkRequest,
    *,
    progress: Callable[[int, int], None] | None = None,
    isolate: bool = True,
) -> BenchmarkResult:
    """Run every configuration of ``request`` once per seed on query ``request.query`` (the
    environment's meshes loaded). ``progress(done, total)`` is called after each run. A run
    that fails (an error, a crash, a timeout) is an unsolved row with its ``error``; the
    benchmark goes on."""
    labels = request.labels()
    jobs = list(request.jobs())
    started, began = datetime.now(), time.perf_counter()
    rows: list[BenchmarkRun] = []
    worker: _Worker | None = None
    try:
        for config, job in jobs:
            assert job.seed is not None
            base = {
                "config": config,
                "label": labels[config],
                "planner": planner_name(job.planner),
                "params": dict(job.params),
                "seed": job.seed,
            }
            run_began = time.perf_counter()
            if not isolate:
                figures: dict[str, Any] = _plan_once(environment, queries, job)
            else:
                if worker is None:
                    worker = _Worker.start(environment, queries)
                timeout = job.time_limit + request.grace
                answer = worker.run(job, timeout)
                if answer is None:
                    figures = {"error": worker.why(timeout)}
                    worker.process.kill()
                    worker.stop()
                    worker = None
                else:
                    figures = answer
            if "error" in figures:  # the time the run took, as the caller saw it
                figures["time"] = time.perf_counter() - run_began
            rows.append(BenchmarkRun(**base, **figures))
            if progress is not None:
                progress(len(rows), len(jobs))
    finally:
        if worker is not None:
            worker.stop()
    return BenchmarkResult(
        request=request,
        rows=rows,
        started=started,
        duration=time.perf_counter() - began,
        host=socket.gethostname(),
    )
