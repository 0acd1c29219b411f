"""Planner jobs below the API: a job runs in a process of its own, reports progress at least
every 0.5 s, stops within 1 s of a cancel, and a crash, a hang or a run past its time limit
fails that job alone, with a reason that says what happened. Real processes throughout."""

from __future__ import annotations

import functools
import os
import signal
import tempfile
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest

from vizmo.collision import CollisionWorld, check_batch, check_edges
from vizmo.demo.scenes import Demo, maze, narrow, write_demo
from vizmo.formats import query as query_format
from vizmo.formats.registry import read_environment, read_path, read_roadmap
from vizmo.jobs.process import Limits, death_message, run_isolated
from vizmo.jobs.run import failure_message, run_job
from vizmo.jobs.runners import JobCallbacks, LocalRunner
from vizmo.jobs.spec import (
    BenchmarkSpec,
    BenchmarkStats,
    Ending,
    JobProgress,
    JobSpec,
    JobStats,
    Outcome,
    Spec,
)
from vizmo.model import Environment
from vizmo.planning.benchmark import BenchmarkRequest
from vizmo.planning.request import PlanRequest
from vizmo.planning.run import PlanningError
from vizmo.scene import decode_roadmap

PROGRESS_INTERVAL = 0.5
CANCEL_LATENCY = 1.0


@functools.cache
def demo_files(name: str) -> dict[str, bytes]:
    """A demo's files (environment, meshes, query) under ``<name>/``."""
    demo: Demo = {"maze": maze, "narrow": narrow}[name]()
    with tempfile.TemporaryDirectory() as folder:
        written = write_demo(demo, Path(folder))
        return {f"{name}/{path.name}": path.read_bytes() for path in written}


def solvable(**request: object) -> JobSpec:
    """The maze: RRTConnect solves it in well under a second."""
    return JobSpec(
        files=demo_files("maze"),
        env="maze/maze.env",
        query="maze/maze.query",
        request=PlanRequest(planner="RRTConnect", seed=7, time_limit=10, **request),
        out_map="runs/maze.map",
        out_path="runs/maze.path",
    )


def endless(time_limit: float = 20.0) -> JobSpec:
    """The narrow plates: PRM (seed 7) finds no way out of the slot in this time, so the job
    runs until its time limit (RRTConnect, RRT and KPIECE1 get out in under a second)."""
    return JobSpec(
        files=demo_files("narrow"),
        env="narrow/narrow.env",
        query="narrow/narrow.query",
        request=PlanRequest(planner="PRM", seed=7, time_limit=time_limit),
        out_map="narrow/out.map",
        out_path="narrow/out.path",
    )


@dataclass
class Watched:
    """What one job told: when it started, each progress report (arrival time, report),
    its outcome."""

    began: float = field(default_factory=time.monotonic)
    pid: int | None = None
    reports: list[tuple[float, JobProgress]] = field(default_factory=list)
    outcome: Outcome | None = None
    ended: float | None = None
    running: threading.Event = field(default_factory=threading.Event)
    done: threading.Event = field(default_factory=threading.Event)

    def on_start(self, pid: int) -> None:
        self.pid = pid

    def on_progress(self, report: JobProgress) -> None:
        self.reports.append((time.monotonic(), report))
        self.running.set()

    def finish(self, outcome: Outcome) -> None:
        self.outcome, self.ended = outcome, time.monotonic()
        self.done.set()

    def callbacks(self, runner: LocalRunner, job_id: str) -> JobCallbacks:
        def started() -> None:
            self.began = time.monotonic()

        def progress(report: JobProgress) -> None:
            self.pid = runner.pid(job_id)
            self.on_progress(report)

        return JobCallbacks(started=started, progress=progress, finished=self.finish)

    def wait_running(self, timeout: float = 20.0) -> None:
        assert self.running.wait(timeout), "the job reported no progress"

    def wait_done(self, timeout: float = 30.0) -> Outcome:
        assert self.done.wait(timeout), "the job did not end"
        assert self.outcome is not None
        return self.outcome


def in_thread(spec: Spec, limits: Limits, cancelled: Callable[[], bool]) -> Watched:
    """``run_isolated`` in a thread of its own, watched."""
    watched = Watched()

    def run() -> None:
        watched.finish(
            run_isolated(
                spec,
                limits=limits,
                cancelled=cancelled,
                on_start=watched.on_start,
                on_progress=watched.on_progress,
            )
        )

    threading.Thread(target=run, daemon=True).start()
    return watched


def alive(pid: int) -> bool:
    """Whether the process exists and is not a zombie."""
    try:
        with open(f"/proc/{pid}/stat") as stat:
            return stat.read().rsplit(")", 1)[1].split()[0] != "Z"
    except FileNotFoundError:
        return False


def test_a_job_solves_its_problem_and_the_path_checks_valid(tmp_path: Path) -> None:
    spec = solvable()
    watched = Watched()
    outcome = run_isolated(spec, on_start=watched.on_start, on_progress=watched.on_progress)
    assert outcome.ending is Ending.SUCCEEDED, (outcome.error, outcome.log)
    output = outcome.output
    assert output is not None
    stats = output.stats
    assert isinstance(stats, JobStats) and stats.solved and stats.exact
    assert stats.nodes >= 2 and stats.collision_checks > 0
    assert 0 < stats.simplified_length <= stats.path_length + 1e-9
    assert set(output.files) == {"runs/maze.map", "runs/maze.path"}
    assert output.command[:2] == ["vizmo", "plan"]
    assert "maze/maze.env" in output.command and "--seed" in output.command
    assert watched.pid is not None and not alive(watched.pid)

    for name, content in {**spec.files, **output.files}.items():
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_bytes(content)
    environment = read_environment(tmp_path / "maze/maze.env")
    path = read_path(tmp_path / "runs/maze.path", environment=environment)
    roadmap = read_roadmap(tmp_path / "runs/maze.map", environment=environment)
    frames = path.configs[0]
    world = CollisionWorld(environment)
    assert check_batch(world, {0: frames}, names=False).valid.all()
    assert check_edges(world, {0: frames[:-1]}, {0: frames[1:]}).valid.all()
    start, goal = demo_query(environment, tmp_path / "maze/maze.query")
    assert np.allclose(frames[0], start) and np.allclose(frames[-1], goal)
    assert roadmap.node_count == stats.nodes
    assert output.roadmap is not None
    positions, _edges, _components = decode_roadmap(output.roadmap)
    assert len(positions) == stats.nodes


def demo_query(environment: Environment, file: Path) -> tuple[np.ndarray, np.ndarray]:
    waypoints = query_format.read(file, environment=environment).queries[0].waypoints[0]
    return waypoints[0], waypoints[-1]


def test_progress_comes_at_least_every_half_second_and_a_cancel_stops_within_a_second() -> None:
    cancel = threading.Event()
    watched = in_thread(endless(), Limits(), cancel.is_set)
    deadline = time.monotonic() + 30

    def first_counted() -> int | None:
        """The first report in which the planner had counted a node."""
        return next((i for i, (_, r) in enumerate(watched.reports) if r.nodes), None)

    def planning() -> int:
        """Reports since the planner counted its first node."""
        first = first_counted()
        return 0 if first is None else len(watched.reports) - first

    while planning() < 6 and time.monotonic() < deadline:
        time.sleep(0.05)
    assert planning() >= 6, "too few progress reports"
    # While it plans (loading the problem before that may take longer on a busy machine).
    arrivals = [at for at, _ in watched.reports[first_counted() :]]
    gaps = np.diff(arrivals)
    assert gaps.max() < PROGRESS_INTERVAL, gaps
    last = watched.reports[-1][1]
    assert last.nodes > 0 and last.collision_checks > 0
    assert any(report.roadmap is not None for _, report in watched.reports)
    asked = time.monotonic()
    cancel.set()
    outcome = watched.wait_done()
    assert watched.ended is not None and watched.ended - asked < CANCEL_LATENCY
    assert outcome.ending is Ending.CANCELLED and outcome.output is None
    assert watched.pid is not None and not alive(watched.pid)


def test_a_killed_job_fails_with_the_signal_and_the_next_job_still_runs() -> None:
    runner = LocalRunner(workers=1)
    try:
        first, second = Watched(), Watched()
        runner.submit("first", endless(), first.callbacks(runner, "first"))
        runner.submit("second", solvable(), second.callbacks(runner, "second"))
        first.wait_running()
        assert not second.running.is_set(), "one worker: the second job must wait"
        assert first.pid is not None
        os.kill(first.pid, signal.SIGKILL)
        outcome = first.wait_done(5)
        assert outcome.ending is Ending.FAILED
        assert outcome.error is not None
        assert outcome.error.startswith("the planner process died with signal 9 (SIGKILL)")
        after = second.wait_done()
        assert after.ending is Ending.SUCCEEDED, (after.error, after.log)
        assert first.ended is not None and second.began >= first.ended
    finally:
        runner.close()


def test_a_segfault_fails_the_job_with_its_stack_in_the_log() -> None:
    watched = in_thread(endless(), Limits(), lambda: False)
    watched.wait_running()
    assert watched.pid is not None
    os.kill(watched.pid, signal.SIGSEGV)
    outcome = watched.wait_done(5)
    assert outcome.ending is Ending.FAILED
    assert outcome.error == "the planner process died with signal 11 (SIGSEGV)"
    assert "Fatal Python error: Segmentation fault" in outcome.log


def test_a_hung_job_is_killed_after_its_stall_time() -> None:
    watched = in_thread(endless(), Limits(stall=1.0), lambda: False)
    watched.wait_running()
    assert watched.pid is not None
    stopped = time.monotonic()
    os.kill(watched.pid, signal.SIGSTOP)  # a hang: no heartbeat, no progress
    outcome = watched.wait_done(10)
    assert watched.ended is not None
    assert 0.8 <= watched.ended - stopped < 2.5  # its last heartbeat came before the stop
    assert outcome.ending is Ending.FAILED
    assert outcome.error == "no progress for 1 s: the planner process hung"
    assert not alive(watched.pid)


def test_a_job_running_past_its_time_limit_is_killed() -> None:
    watched = in_thread(endless(time_limit=1.0), Limits(grace=0.5, stall=60), lambda: False)
    watched.wait_running()
    assert watched.pid is not None
    os.kill(watched.pid, signal.SIGSTOP)  # alive, but it will not stop by itself
    outcome = watched.wait_done(10)
    assert outcome.ending is Ending.FAILED
    assert outcome.error is not None and "ran past its time limit (1 s" in outcome.error
    assert watched.ended is not None and watched.ended - watched.began < 1.0 + 0.5 + 1.0
    assert not alive(watched.pid)


def test_the_planner_keeps_to_the_time_limit() -> None:
    began = time.monotonic()
    outcome = run_isolated(endless(time_limit=1.0))
    spent = time.monotonic() - began
    assert outcome.ending is Ending.SUCCEEDED, (outcome.error, outcome.log)
    assert outcome.output is not None
    stats = outcome.output.stats
    assert isinstance(stats, JobStats) and not stats.solved
    assert 0.9 <= stats.time <= 1.5  # OMPL stops on its timed condition
    assert spent < 1.0 + Limits().grace  # the start, the loading and the output: well within


def test_bad_input_fails_the_job_with_the_reason() -> None:
    outcome = run_isolated(solvable(query=5))
    assert outcome.ending is Ending.FAILED
    assert outcome.error == "no query 5: the set has 1"
    assert "Traceback" not in outcome.log  # bad input, not a bug


def test_the_job_function_needs_every_file_it_names() -> None:
    """``run_job`` is a plain function: called here, in this process."""
    spec = solvable().model_copy(update={"env": "maze/missing.env"})
    with pytest.raises(PlanningError, match=r"the job was given no file maze/missing\.env"):
        run_job(spec, lambda report: None)
    assert failure_message(PlanningError("no goal")) == ("no goal", True)
    assert failure_message(KeyError("x")) == ("KeyError: 'x'", False)


def test_out_of_memory_is_named() -> None:
    """1 MiB beyond the loaded code: PRM cannot even start its thread (a MemoryError, if
    Python asks first)."""
    outcome = run_isolated(endless(time_limit=2.0), limits=Limits(memory=1 << 20))
    assert outcome.ending is Ending.FAILED
    assert outcome.error == "out of memory"


def test_a_job_cancelled_while_queued_never_starts() -> None:
    runner = LocalRunner(workers=1)
    try:
        first, queued = Watched(), Watched()
        started: list[str] = []
        runner.submit("first", endless(), first.callbacks(runner, "first"))
        callbacks = queued.callbacks(runner, "queued")
        runner.submit(
            "queued",
            solvable(),
            JobCallbacks(
                started=lambda: started.append("queued"),
                progress=callbacks.progress,
                finished=callbacks.finished,
            ),
        )
        first.wait_running()
        runner.cancel("queued")
        runner.cancel("first")
        assert first.wait_done(5).ending is Ending.CANCELLED
        outcome = queued.wait_done(5)
        assert outcome.ending is Ending.CANCELLED
        assert outcome.error == "cancelled before it started"
        assert started == []
    finally:
        runner.close()


def test_closing_the_runner_cancels_its_jobs() -> None:
    runner = LocalRunner(workers=2)
    jobs = [Watched(), Watched()]
    for index, watched in enumerate(jobs):
        runner.submit(str(index), endless(), watched.callbacks(runner, str(index)))
    for watched in jobs:
        watched.wait_running()
    pids = [watched.pid for watched in jobs]
    began = time.monotonic()
    runner.close()
    assert time.monotonic() - began < CANCEL_LATENCY
    for watched in jobs:
        assert watched.wait_done(0).ending is Ending.CANCELLED
    assert all(pid is not None and not alive(pid) for pid in pids)


def test_death_messages() -> None:
    assert death_message(-11) == "the planner process died with signal 11 (SIGSEGV)"
    assert death_message(-9).startswith("the planner process died with signal 9 (SIGKILL)")
    assert death_message(1) == "the planner process exited with code 1"
    assert death_message(0) == "the planner process ended without a result"
    openblas = "OpenBLAS error: Memory allocation still failed after 10 retries, giving up."
    assert death_message(1, openblas) == "out of memory"


def test_a_runner_needs_a_worker() -> None:
    with pytest.raises(ValueError, match="at least 1 worker"):
        LocalRunner(workers=0)


def benchmark(
    *planners: str, seeds: tuple[int, ...] = (1, 2), time_limit: float = 5
) -> BenchmarkSpec:
    """The maze, each planner once per seed."""
    runs = [PlanRequest(planner=name, time_limit=time_limit) for name in planners]
    return BenchmarkSpec(
        files=demo_files("maze"),
        env="maze/maze.env",
        query="maze/maze.query",
        benchmark=BenchmarkRequest(runs=runs, seeds=list(seeds)),
        out_csv="runs/maze.csv",
        out_log="runs/maze.log",
    )


def test_a_benchmark_job_reports_each_run_and_writes_its_csv_and_log() -> None:
    watched = in_thread(benchmark("RRTConnect", "KPIECE1"), Limits(), lambda: False)
    outcome = watched.wait_done(60)
    assert outcome.ending is Ending.SUCCEEDED, (outcome.error, outcome.log)
    assert outcome.output is not None
    stats = outcome.output.stats
    assert isinstance(stats, BenchmarkStats) and stats.runs == 4 and stats.errors == 0
    assert [s.label for s in stats.summary] == ["RRTConnect", "KPIECE1"]
    done = [report.runs_done for _, report in watched.reports if report.runs_total == 4]
    assert done[-1] == 4 and done == sorted(done)
    files = outcome.output.files
    assert set(files) == {"runs/maze.csv", "runs/maze.log"}
    assert len(files["runs/maze.csv"].decode().splitlines()) == 1 + 4
    assert files["runs/maze.log"].decode().startswith("OMPL version")


def test_a_benchmark_job_is_cancelled_within_a_second() -> None:
    cancel = threading.Event()
    watched = in_thread(benchmark("PRM", seeds=(7, 8, 9), time_limit=20), Limits(), cancel.is_set)
    watched.wait_running()
    cancel.set()
    asked = time.monotonic()
    outcome = watched.wait_done(10)
    assert outcome.ending is Ending.CANCELLED
    assert watched.ended is not None and watched.ended - asked < 1.0
