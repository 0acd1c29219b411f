"""The long fuzz run of every reader (``make fuzz``): 100,000 mutated inputs per format.

Every format that :func:`vizmo.formats.registry.read` reads, and the campus maps
(``.osm``, ``.geojson``, through :func:`vizmo.navigator.importing.load_campus`), gets
``--inputs`` mutants of its valid samples (tests/samples_*.py, mutated by
tests/mutations.py). Each format's inputs are split into chunks, each run in a fresh worker
process (``--workers`` at a time), so that a chunk's peak memory is its own.

Guidance: one input in ``--trace-every`` is run under a line-arc tracer of vizmo's and
trimesh's code; an input that reaches an arc not seen before joins the chunk's corpus, and
later inputs are mutants (or splices) of the corpus, not only of the samples. Tracing every
input would take two to three times the CPU.

A failure (exit 1), with the input saved under ``--failures``:

- any exception but a FormatError that names its file (a crash);
- an input read in over 1 s (timed again twice, untraced; the quickest counts; tracemalloc
  on, so the bound is a little stricter than it says), or still running after 10 s (a hang,
  interrupted; one stuck in C code, where no signal reaches Python, ends its worker after
  30 s, with the stacks written to ``--failures``, and the run fails naming the chunk);
- an input that allocated over 256 MiB at once (tracemalloc's peak: Python's and numpy's
  memory, touched or not), or took the worker's peak resident memory (lxml's too) over
  256 MiB above what it held after reading the valid samples: a lying header that allocated
  for its claimed count. The workers' address space is also limited to 1 GiB above that, so
  that such an allocation fails rather than filling the machine.

    .venv/bin/python bench/fuzz_readers.py [--inputs N] [--workers W] [--formats .stl,.osm]
        [--seconds S]   # start no chunk after S s: a shorter run, reported as incomplete
"""

from __future__ import annotations

import argparse
import faulthandler
import functools
import logging
import math
import multiprocessing
import os
import random
import resource
import signal
import sys
import tempfile
import time
import traceback
import tracemalloc
import warnings
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from pathlib import Path
from types import CodeType, FrameType
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import trimesh

import vizmo
from tests.mutations import Target, mutate, reader_targets
from vizmo.errors import FormatError

SLOW = 1.0
"""Seconds an input may take."""
HANG = 10.0
"""Seconds after which an input is interrupted."""
STUCK = 3 * HANG
"""Seconds after which a worker whose input no signal interrupts (stuck in C code) ends."""
MEMORY = 256 * 1024**2
"""Bytes an input may allocate at once, or add to the peak resident memory."""
ADDRESS_SPACE = 1024**3
"""Bytes of address space a worker may add (a safety net: MemoryError instead of swapping)."""
CORPUS = 1000
"""Inputs a chunk keeps for the new arcs they reached."""
SAVED = 20
"""Failing inputs a chunk saves."""
SCRATCH = "/dev/shm" if os.path.isdir("/dev/shm") else None
"""Where the mutants are written: in memory, since rewriting a file on ext4 flushes it."""
TRACED = tuple(str(Path(module.__file__ or "").parent) for module in (vizmo, trimesh))
FIRST = (".osm", ".geojson", ".xml", ".urdf", ".robot", ".env")
"""The slowest formats, started first so that the workers finish together."""


class Hang(BaseException):
    """Raised by the alarm in an input still running after :data:`HANG` seconds (a
    BaseException, so that no reader's ``except Exception`` takes it for a bad file)."""


@dataclass
class Chunk:
    """What one worker did with part of one format's inputs."""

    format: str
    inputs: int = 0
    read: int = 0
    refused: int = 0
    failures: list[str] = field(default_factory=list)
    slowest_ms: float = 0.0
    peak_bytes: int = 0
    """The most one input allocated at once (tracemalloc: Python's and numpy's memory)."""
    rss_bytes: int = 0
    """The worker's peak resident memory above its baseline (lxml's memory too)."""
    corpus: int = 0
    arcs: int = 0
    seconds: float = 0.0
    """CPU time."""


class ArcTracer:
    """The (code, line, next line) arcs run in the files under :data:`TRACED`."""

    def __init__(self) -> None:
        self.arcs: set[tuple[CodeType, int, int]] = set()
        self._traced: dict[str, bool] = {}

    def run(self, outcome: Callable[[], str]) -> tuple[str, int]:
        """``outcome()`` traced, and how many arcs it reached that no earlier run had."""
        before = len(self.arcs)
        sys.settrace(self._call)
        try:
            result = outcome()
        finally:
            sys.settrace(None)
        return result, len(self.arcs) - before

    def _call(self, frame: FrameType, event: str, arg: Any) -> Any:
        code = frame.f_code
        traced = self._traced.get(code.co_filename)
        if traced is None:
            traced = self._traced[code.co_filename] = code.co_filename.startswith(TRACED)
        if not traced:
            return None
        arcs = self.arcs
        last = -1

        def line(frame: FrameType, event: str, arg: Any) -> Any:
            nonlocal last
            if event == "line":
                arcs.add((code, last, frame.f_lineno))
                last = frame.f_lineno
            return line

        return line


def _peak_rss() -> int:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024


def _address_space() -> int:
    for row in Path("/proc/self/status").read_text().splitlines():
        if row.startswith("VmSize:"):
            return int(row.split()[1]) * 1024
    raise RuntimeError("no VmSize in /proc/self/status")


def _on_alarm(signum: int, frame: FrameType | None) -> None:
    raise Hang


def _outcome(read: Callable[[Path], object], path: Path) -> str:
    """``read``, ``refused`` or what went wrong."""
    refusal: FormatError | None = None
    try:
        signal.setitimer(signal.ITIMER_REAL, HANG)
        try:
            read(path)
        except FormatError as error:
            refusal = error
        finally:
            signal.setitimer(signal.ITIMER_REAL, 0)
    except Hang:  # however late the alarm came
        return f"still running after {HANG:.0f} s"
    except Exception as error:
        return "".join(traceback.format_exception(error, limit=-3)).strip()
    if refusal is None:
        return "read"
    if refusal.file is None or not str(refusal).startswith(refusal.file):
        return f"a FormatError that does not name its file: {refusal!r}"
    return "refused"


def _untraced_seconds(read: Callable[[Path], object], path: Path) -> float:
    """The quicker of two more untraced runs' seconds."""
    times = []
    for _ in range(2):
        start = time.perf_counter()
        _outcome(read, path)
        times.append(time.perf_counter() - start)
    return min(times)


def _splice(first: bytes, second: bytes, rng: random.Random) -> bytes:
    return first[: rng.randint(0, len(first))] + second[rng.randint(0, len(second)) :]


Task = tuple[str, int, int, int, Path, float]
"""A chunk's format, input count, seed, tracing rate, failures folder and stop time."""


def run_chunk(task: Task) -> Chunk:
    """``count`` inputs of one format, in a fresh worker process; none after ``stop`` (a
    :func:`time.time`)."""
    name, count, seed, trace_every, failures, stop = task
    if time.time() > stop:
        return Chunk(name)
    began = time.process_time()
    logging.disable(logging.CRITICAL)  # trimesh logs the errors it meets, which are expected
    warnings.simplefilter("ignore", RuntimeWarning)  # and numpy warns of hostile numbers
    signal.signal(signal.SIGALRM, _on_alarm)
    failures.mkdir(parents=True, exist_ok=True)
    stacks = (failures / f"{name[1:]}-{seed}-stuck.txt").open("w")
    chunk = Chunk(name)
    with tempfile.TemporaryDirectory(prefix="vizmo-fuzz-", dir=SCRATCH) as folder:
        target: Target = next(t for t in reader_targets(Path(folder)) if t.format == name)
        corpus = [(sample, sample.read_bytes()) for sample in target.samples]
        seeds = len(corpus)
        largest = max(4096, 4 * max(len(data) for _, data in corpus))
        for sample in target.samples:
            target.read(sample)
        baseline = _peak_rss()
        limit = (_address_space() + ADDRESS_SPACE, resource.getrlimit(resource.RLIMIT_AS)[1])
        resource.setrlimit(resource.RLIMIT_AS, limit)
        tracemalloc.start()
        tracer = ArcTracer()
        rng = random.Random(seed)
        rss_failed = False
        for number in range(count):
            sample, data = rng.choice(corpus)
            if len(corpus) > seeds and rng.random() < 0.1:
                data = _splice(data, rng.choice(corpus)[1], rng)
            data = mutate(data, rng)[:largest]
            mutant = sample.with_name("mutant-" + sample.name)
            mutant.write_bytes(data)
            traced = number % trace_every == 0
            tracemalloc.reset_peak()
            held = tracemalloc.get_traced_memory()[0]
            faulthandler.dump_traceback_later(STUCK, exit=True, file=stacks)
            start = time.perf_counter()
            if traced:
                outcome, new = tracer.run(functools.partial(_outcome, target.read, mutant))
                if new and len(corpus) < CORPUS:
                    corpus.append((sample, data))
            else:
                outcome = _outcome(target.read, mutant)
            seconds = time.perf_counter() - start
            faulthandler.cancel_dump_traceback_later()
            allocated = tracemalloc.get_traced_memory()[1] - held
            if seconds > SLOW:  # traced, or a busy moment: timed again, untraced
                seconds = _untraced_seconds(target.read, mutant)
                if seconds > SLOW:
                    outcome = f"took {seconds:.2f} s (over {SLOW:.0f} s)"
            elif traced:
                seconds = 0.0  # the tracer's time, not the reader's
            chunk.slowest_ms = max(chunk.slowest_ms, seconds * 1000)
            rss = _peak_rss() - baseline
            chunk.peak_bytes = max(chunk.peak_bytes, allocated)
            chunk.rss_bytes = max(chunk.rss_bytes, rss)
            if allocated > MEMORY:
                outcome = f"allocated {allocated / 1024**2:.0f} MiB at once; {outcome}"
            if rss > MEMORY and not rss_failed:  # the peak stays: once per worker
                rss_failed = True
                outcome = (
                    f"peak resident memory {rss / 1024**2:.0f} MiB over the baseline; {outcome}"
                )
            chunk.inputs += 1
            if outcome == "read":
                chunk.read += 1
            elif outcome == "refused":
                chunk.refused += 1
            else:
                where = f"input {number} (a mutant of {sample.name})"
                if len(chunk.failures) < SAVED:
                    saved = failures / f"{name[1:]}-{seed}-{number}-{sample.name}"
                    saved.write_bytes(data)
                    where = str(saved)
                chunk.failures.append(f"{where}: {outcome}")
        chunk.corpus = len(corpus) - seeds
        chunk.arcs = len(tracer.arcs)
    stacks.close()
    os.unlink(stacks.name)  # no worker got stuck
    chunk.seconds = time.process_time() - began
    return chunk


def _merge(chunks: list[Chunk]) -> Chunk:
    total = Chunk(chunks[0].format)
    for chunk in chunks:
        total.inputs += chunk.inputs
        total.read += chunk.read
        total.refused += chunk.refused
        total.failures += chunk.failures
        total.slowest_ms = max(total.slowest_ms, chunk.slowest_ms)
        total.peak_bytes = max(total.peak_bytes, chunk.peak_bytes)
        total.rss_bytes = max(total.rss_bytes, chunk.rss_bytes)
        total.corpus += chunk.corpus
        total.arcs = max(total.arcs, chunk.arcs)
        total.seconds += chunk.seconds
    return total


def _table(totals: list[Chunk]) -> list[str]:
    rows = [
        "| format | inputs | read | refused | failures | slowest (ms) | peak allocated (MiB) "
        "| peak RSS (MiB) | corpus | arcs | CPU (s) |",
        "|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|",
    ]
    for t in totals:
        rows.append(
            f"| {t.format} | {t.inputs:,} | {t.read:,} | {t.refused:,} | {len(t.failures)} "
            f"| {t.slowest_ms:.0f} | {t.peak_bytes / 1024**2:.1f} | {t.rss_bytes / 1024**2:.1f} "
            f"| {t.corpus} | {t.arcs} "
            f"| {t.seconds:.0f} |"
        )
    return rows


def main() -> int:
    parser = argparse.ArgumentParser(description=(__doc__ or "").split("\n\n")[0])
    parser.add_argument("--inputs", type=int, default=100_000, help="inputs per format")
    parser.add_argument("--chunk", type=int, default=20_000, help="inputs per worker process")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--trace-every", type=int, default=8, help="trace one input in N")
    parser.add_argument("--formats", default="", help="comma-separated, e.g. .stl,.osm")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--seconds", type=float, default=math.inf, help="start no chunk after this (incomplete)"
    )
    parser.add_argument(
        "--failures",
        type=Path,
        default=Path(tempfile.gettempdir()) / "vizmo-fuzz-failures",
        help="where failing inputs are saved",
    )
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        known = [target.format for target in reader_targets(Path(folder))]
    chosen = [f for f in known if f in args.formats.split(",")] if args.formats else known
    chosen.sort(key=lambda name: FIRST.index(name) if name in FIRST else len(FIRST))
    stop = time.time() + args.seconds
    tasks: list[Task] = []
    for start in range(0, args.inputs, args.chunk):  # a round of every format, then the next
        count = min(args.chunk, args.inputs - start)
        for name in chosen:
            seed = args.seed + len(tasks)
            tasks.append((name, count, seed, args.trace_every, args.failures, stop))
    print(
        f"{args.inputs:,} inputs per format, {len(chosen)} formats, {len(tasks)} chunks "
        f"on {args.workers} workers",
        flush=True,
    )
    began = time.perf_counter()
    done: dict[str, list[Chunk]] = {name: [] for name in chosen}
    context = multiprocessing.get_context("forkserver")  # fork cannot renew its workers
    pool = ProcessPoolExecutor(args.workers, mp_context=context, max_tasks_per_child=1)
    with pool:
        running = {pool.submit(run_chunk, task): task for task in tasks}
        for future in as_completed(running):
            try:
                chunk = future.result()
            except BrokenProcessPool:  # a worker ended: stuck in C code (or killed)
                name, _count, seed = running[future][:3]
                print(
                    f"a worker ended reading {name} (seed {seed}): see {args.failures}/*stuck.txt"
                )
                pool.shutdown(cancel_futures=True)
                return 1
            done[chunk.format].append(chunk)
            print(
                f"{chunk.format:9s} {chunk.inputs:7,d} inputs, {chunk.seconds:4.0f} s of CPU, "
                f"{len(chunk.failures)} failures, slowest {chunk.slowest_ms:.0f} ms, "
                f"allocated {chunk.peak_bytes / 1024**2:.1f} MiB, "
                f"RSS +{chunk.rss_bytes / 1024**2:.1f} MiB ({time.perf_counter() - began:.0f} s)",
                flush=True,
            )
    totals = [_merge(done[name]) for name in chosen]
    print("\n".join(_table(totals)))
    print(
        f"{sum(t.inputs for t in totals):,} inputs in {time.perf_counter() - began:.0f} s "
        f"wall on {args.workers} workers (os.cpu_count() = {os.cpu_count()})"
    )
    failed = [failure for total in totals for failure in total.failures]
    for failure in failed[:40]:
        print(failure)
    short = [total.format for total in totals if total.inputs < args.inputs]
    if short:
        print(f"incomplete: the time limit came before {args.inputs:,} inputs of {short}")
    return 1 if failed or short else 0


if __name__ == "__main__":
    sys.exit(main())
