"""A job as a pure function: :func:`run_spec` writes the spec's files into a temporary folder,
reads the problem from there, runs the planner (:func:`run_job`) or the benchmark
(:func:`run_benchmark_job`) reporting progress, and returns the statistics and the files it
wrote. It touches no database and no workspace: the caller decides where the output goes."""

from __future__ import annotations

import posixpath
import tempfile
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

from vizmo.errors import FormatError
from vizmo.formats import env as env_format
from vizmo.formats import ompl_problem
from vizmo.formats import query as query_format
from vizmo.formats.registry import extension, read_environment, read_roadmap
from vizmo.jobs.spec import (
    BenchmarkSpec,
    BenchmarkStats,
    JobOutput,
    JobProgress,
    JobSpec,
    JobStats,
    Spec,
)
from vizmo.model import Environment, QuerySet
from vizmo.planning.benchmark import run_benchmark
from vizmo.planning.catalog import CatalogError
from vizmo.planning.request import Progress
from vizmo.planning.results import command_line, write_results
from vizmo.planning.run import PlanningError, plan_request
from vizmo.planning.space import SpaceError
from vizmo.scene import roadmap_buffer
from vizmo.store.errors import StoreError
from vizmo.store.names import workspace_path

PROGRESS_EVERY = 0.5
"""Seconds between the planner's progress reports."""
EXPECTED_ERRORS = (PlanningError, CatalogError, SpaceError, FormatError, StoreError)
"""Failures that are the problem's, not the code's: reported by their message alone."""


def failure_message(error: BaseException) -> tuple[str, bool]:
    """What to tell of a job that raised ``error``, and whether it was an expected failure
    (bad input: no traceback is worth logging)."""
    if isinstance(error, EXPECTED_ERRORS):
        return str(error), True
    return f"{type(error).__name__}: {error}", False


def _write_files(root: Path, files: dict[str, bytes]) -> None:
    for name, content in files.items():
        target = root / workspace_path(name)
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_bytes(content)


def load_problem(root: Path, spec: Spec) -> tuple[Environment, QuerySet]:
    """The environment (geometry loaded) and the queries of a spec whose files are in
    ``root``; without a query file the environment must be a problem that holds one."""
    env_file = root / workspace_path(spec.env)
    if spec.query is not None:
        environment = read_environment(env_file)
        queries = query_format.read(root / workspace_path(spec.query), environment=environment)
        return environment, queries
    if extension(env_file) != ".cfg":
        raise PlanningError(f"{spec.env} holds no query: name a query file")
    environment, queries = ompl_problem.problem_to_environment(ompl_problem.read(env_file))
    env_format.load_geometry(environment)
    return environment, queries


def _relative(target: str, start_file: str) -> str:
    """``target`` as a file next to ``start_file`` names it (both workspace paths)."""
    return posixpath.relpath(workspace_path(target), posixpath.dirname(workspace_path(start_file)))


def run_spec(spec: Spec, report: Callable[[JobProgress], None]) -> JobOutput:
    """Run a job of either kind."""
    if isinstance(spec, BenchmarkSpec):
        return run_benchmark_job(spec, report)
    return run_job(spec, report)


@contextmanager
def _unpacked(spec: Spec, names: list[str | None]) -> Iterator[Path]:
    """A temporary folder holding the spec's files, which must include ``names``."""
    given = {workspace_path(name) for name in spec.files}
    for name in names:
        if name is not None and workspace_path(name) not in given:
            raise PlanningError(f"the job was given no file {name}")
    with tempfile.TemporaryDirectory(prefix="vizmo-job-") as folder:
        root = Path(folder)
        _write_files(root, spec.files)
        yield root


def run_benchmark_job(spec: BenchmarkSpec, report: Callable[[JobProgress], None]) -> JobOutput:
    """Run the spec's benchmark, its runs one after another in this process (the job's own:
    a run that crashes it fails the benchmark job; a run that raises is a row with its
    error); ``report`` gets the progress after each run. The output holds the rows as CSV
    and OMPL's benchmark log."""
    began = time.perf_counter()
    with _unpacked(spec, [spec.env, spec.query]) as root:
        environment, queries = load_problem(root, spec)
        if spec.benchmark.query >= len(queries.queries):
            raise PlanningError(
                f"no query {spec.benchmark.query}: the problem has {len(queries.queries)}"
            )
        report(JobProgress(runs_total=len(spec.benchmark.runs) * len(spec.benchmark.seeds)))

        def progress(done: int, total: int) -> None:
            report(
                JobProgress(elapsed=time.perf_counter() - began, runs_done=done, runs_total=total)
            )

        result = run_benchmark(
            environment, queries, spec.benchmark, progress=progress, isolate=False
        )
    name = posixpath.splitext(posixpath.basename(spec.out_log))[0]
    log = result.to_ompl_log(name, posixpath.basename(spec.env))
    summary = result.summary()
    return JobOutput(
        stats=BenchmarkStats(
            runs=len(result.rows),
            errors=sum(s.errors for s in summary),
            duration=result.duration,
            summary=summary,
        ),
        files={spec.out_csv: result.to_csv().encode(), spec.out_log: log.encode()},
    )


def run_job(spec: JobSpec, report: Callable[[JobProgress], None]) -> JobOutput:
    """Run the spec's planner request on its files; ``report`` gets the progress at least
    every :data:`PROGRESS_EVERY` seconds while the planner runs (with the roadmap so far as
    a VZRM buffer when the planner gives a snapshot)."""
    with _unpacked(spec, [spec.env, spec.query, spec.map]) as root:
        environment, queries = load_problem(root, spec)
        start_map = None
        if spec.map is not None:
            start_map = read_roadmap(root / workspace_path(spec.map), environment=environment)

        def progress(state: Progress) -> None:
            snapshot = state.snapshot
            report(
                JobProgress(
                    elapsed=state.elapsed,
                    nodes=state.nodes,
                    edges=state.edges,
                    components=state.components,
                    collision_checks=state.collision_checks,
                    roadmap=None if snapshot is None else roadmap_buffer(environment, snapshot),
                )
            )

        result = plan_request(
            environment,
            queries,
            spec.request,
            roadmap=start_map,
            progress=progress,
            progress_every=PROGRESS_EVERY,
        )
        map_file = root / workspace_path(spec.out_map)
        path_file = root / workspace_path(spec.out_path)
        for target in (map_file, path_file):
            target.parent.mkdir(parents=True, exist_ok=True)
        outputs = write_results(
            result,
            environment,
            spec.request,
            map_file=map_file,
            path_file=path_file,
            env_name=_relative(spec.env, spec.out_map),
        )
        written = {file.relative_to(root).as_posix(): file.read_bytes() for file in outputs}
        command = command_line(
            spec.request,
            env=spec.env,
            query=spec.query,
            map_in=spec.map,
            out_map=spec.out_map,
            out_path=spec.out_path,
        )
        return JobOutput(
            stats=JobStats.model_validate(result, from_attributes=True),
            files=written,
            roadmap=roadmap_buffer(environment, result.roadmap),
            command=command,
        )
