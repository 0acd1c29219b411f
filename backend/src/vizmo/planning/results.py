"""A run's output files, and the ``vizmo plan`` command line that makes them again.

The ``.map`` starts with comment lines naming the planner, its parameters, the sampler,
the seed and the other settings of the request, and the run's statistics; the ``.path``
ends with the same lines (PMPL's readers take the first lines of a path by position). Our
readers skip them, so the files read back as the models written.
"""

from __future__ import annotations

import json
from pathlib import Path

from vizmo.formats import path as path_format
from vizmo.formats import roadmap as roadmap_format
from vizmo.model import Environment
from vizmo.planning.request import ParamValue, PlanRequest
from vizmo.planning.run import PlanResult

PROGRAM = ("vizmo", "plan")


def preamble(result: PlanResult, request: PlanRequest) -> list[str]:
    """The comment lines (without ``#``) that record the request and the result."""
    queries = "all" if request.query is None else str(request.query)
    lines = [
        "Planned by vizmo plan",
        f"planner: {request.planner}",
        f"params: {json.dumps(request.params, sort_keys=True)}",
        f"sampler: {request.sampler or 'uniform'}",
        f"sampler_params: {json.dumps(request.sampler_params, sort_keys=True)}",
        f"seed: {'none' if request.seed is None else request.seed}",
        f"time_limit: {request.time_limit!r}",
        f"resolution: {request.resolution!r}",
        f"query: {queries}",
        f"simplify: {str(request.simplify).lower()}",
        f"solved: {str(result.solved).lower()}, exact: {str(result.exact).lower()}, "
        f"time: {result.time:.3f} s, nodes: {result.nodes}, edges: {result.edges}, "
        f"collision_checks: {result.collision_checks}",
    ]
    lines += [f"note: {note}" for note in result.notes]
    return lines


def query_path_file(path_file: Path, index: int) -> Path:
    """Where the path of the ``index``-th query of a run of several goes: ``NAME.path``
    for the first, ``NAME.<index>.path`` for the others."""
    if index == 0:
        return path_file
    return path_file.with_name(f"{path_file.stem}.{index}{path_file.suffix}")


def write_results(
    result: PlanResult,
    environment: Environment,
    request: PlanRequest,
    *,
    map_file: Path | None,
    path_file: Path | None,
    env_name: str,
) -> list[Path]:
    """Write the roadmap (naming ``env_name`` as its environment) to ``map_file`` and the
    paths to ``path_file``: the first query's there, each further query's with its index
    (:func:`query_path_file`); a query without a solution writes no path. Both carry the
    :func:`preamble`. The files written, in order."""
    notes = preamble(result, request)
    written: list[Path] = []
    if map_file is not None:
        graph = result.roadmap.model_copy(update={"env_file": env_name})
        roadmap_format.write(graph, map_file, environment, comments=notes)
        written.append(map_file)
    if path_file is not None:
        for position, path in enumerate(result.paths):
            if path is None:
                continue
            target = query_path_file(path_file, position)
            path_format.write(path, target, environment, comments=notes)
            written.append(target)
    return written


def _value(value: ParamValue) -> str:
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, float):
        return repr(value)
    return str(value)


def command_line(
    request: PlanRequest,
    *,
    env: str,
    query: str | None,
    map_in: str | None,
    out_map: str | None,
    out_path: str | None,
) -> list[str]:
    """The ``vizmo plan`` argv that runs ``request`` on these files (``shlex.join`` it for a
    shell). Settings at their defaults are left out, except planner, time and seed."""
    defaults = PlanRequest()
    argv = [*PROGRAM, env]
    if query is not None:
        argv += ["--query", query]
    argv += ["--planner", request.planner]
    if request.sampler is not None:
        argv += ["--sampler", request.sampler]
    argv += ["--time", repr(float(request.time_limit))]
    if request.seed is not None:
        argv += ["--seed", str(request.seed)]
    for key, value in request.params.items():
        argv += ["--param", f"{key}={_value(value)}"]
    for key, value in request.sampler_params.items():
        argv += ["--sampler-param", f"{key}={_value(value)}"]
    if request.resolution != defaults.resolution:
        argv += ["--resolution", repr(float(request.resolution))]
    if request.query is None:
        argv.append("--all-queries")
    elif request.query != defaults.query:
        argv += ["--query-index", str(request.query)]
    if not request.simplify:
        argv.append("--no-simplify")
    if map_in is not None:
        argv += ["--map", map_in]
    if out_map is not None:
        argv += ["--out-map", out_map]
    if out_path is not None:
        argv += ["--out-path", out_path]
    return argv
