"""``vizmo plan``: run a planner of the catalog on an environment and its query (or on an
OMPL.app ``.cfg`` problem), write the roadmap and the path, and print the statistics with
the equivalent command line.

For a ``.cfg`` problem, what the command line leaves out comes from the file when it says:
the planner (the first of its ``[planner]`` section, with its ``name.param`` values), the
time limit (``[benchmark] time_limit``) and the sampler (``[problem] sampler``).
"""

from __future__ import annotations

import argparse
import json
import os
import shlex
import sys
from pathlib import Path
from typing import TypeVar

from vizmo.model import Environment, Problem, QuerySet
from vizmo.planning.request import ParamValue, PlanRequest

EXIT_BAD_INPUT = 2
P = TypeVar("P", bound=argparse.ArgumentParser)

OMPL_APP_NAMES = {
    "kpiece": "KPIECE1",
    "bkpiece": "BKPIECE1",
    "lbkpiece": "LBKPIECE1",
    "fmtstar": "FMT",
    "bfmtstar": "BFMT",
    "informedrrtstar": "InformedRRTstar",
}
"""OMPL.app's ``[planner]`` names that are not the planners' own (in lower case)."""


def _pair(text: str) -> tuple[str, str]:
    key, sep, value = text.partition("=")
    if not sep or not key.strip():
        raise argparse.ArgumentTypeError(f"expected key=value, got {text!r}")
    return key.strip(), value.strip()


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not value > 0:
        raise argparse.ArgumentTypeError(f"must be positive, got {text}")
    return value


def _natural(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a whole number: {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be 0 or more, got {value}")
    return value


def register(commands: argparse._SubParsersAction[P]) -> None:
    """Add ``vizmo plan`` to the ``vizmo`` parser's subcommands."""
    plan = commands.add_parser("plan", help="run a planner; write the roadmap and the path")
    plan.description = __doc__
    plan.add_argument("env", metavar="ENV", help="an environment, or an OMPL.app .cfg problem")
    plan.add_argument("--query", metavar="Q", help="the query file (a .cfg holds its own)")
    plan.add_argument("--planner", metavar="NAME", help="a planner of the catalog (any case)")
    plan.add_argument("--sampler", metavar="NAME", help="a valid-state sampler (PRM family)")
    plan.add_argument("--time", type=_positive_float, metavar="S", help="seconds (default 10)")
    plan.add_argument("--seed", type=int, metavar="N", help="OMPL's random seed, 1 to 2**32-1")
    plan.add_argument(
        "--param",
        type=_pair,
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="a planner parameter (repeat for more)",
    )
    plan.add_argument(
        "--sampler-param",
        type=_pair,
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="a sampler parameter (repeat for more)",
    )
    plan.add_argument(
        "--resolution", type=_positive_float, metavar="R", help="local planner step (fraction)"
    )
    which = plan.add_mutually_exclusive_group()
    which.add_argument(
        "--all-queries", action="store_true", help="solve every query, on one roadmap"
    )
    which.add_argument(
        "--query-index", type=_natural, default=0, metavar="I", help="which query (default 0)"
    )
    plan.add_argument("--no-simplify", action="store_true", help="keep the path as found")
    plan.add_argument("--map", metavar="M", help="a roadmap to continue from")
    plan.add_argument("--out-map", metavar="M", help="write the roadmap here")
    plan.add_argument("--out-path", metavar="P", help="write the path here")
    plan.set_defaults(run=run)


def _cfg_planner(problem: Problem) -> tuple[str, dict[str, str]] | None:
    """The first planner of a problem's ``[planner]`` section and its parameters."""
    names = [key for key in problem.planners if "." not in key]
    if not names:
        return None
    first = names[0]
    params = {
        key.split(".", 1)[1]: value
        for key, value in problem.planners.items()
        if key.startswith(first + ".") and key.split(".", 1)[1] not in ("name", "")
    }
    return OMPL_APP_NAMES.get(first.lower(), first), params


def request_from_args(args: argparse.Namespace, problem: Problem | None = None) -> PlanRequest:
    """The request the arguments (and the ``.cfg`` problem, for what they leave out) ask
    for, parameters converted to their types. Raises
    :class:`~vizmo.planning.catalog.CatalogError` for an unknown planner, sampler or
    parameter, :class:`pydantic.ValidationError` for an out-of-range setting."""
    from vizmo.planning import samplers
    from vizmo.planning.run import check_params, find_planner

    planner, params = args.planner, dict(args.param)
    sampler = args.sampler
    time_limit = args.time
    if problem is not None:
        given = _cfg_planner(problem)
        if planner is None and given is not None:
            planner, cfg_params = given
            params = cfg_params | params
        if time_limit is None and "time_limit" in problem.benchmark:
            time_limit = float(problem.benchmark["time_limit"])
        if sampler is None and problem.sampler:
            sampler = problem.sampler
    defaults = PlanRequest()
    spec = find_planner(planner or defaults.planner)
    typed: dict[str, ParamValue] = check_params(spec, params)
    sampler_typed = samplers.validate_sampler_params(
        samplers.sampler_spec(sampler), dict(args.sampler_param)
    )
    return PlanRequest(
        planner=planner or defaults.planner,
        sampler=sampler,
        params=typed,
        sampler_params=sampler_typed,
        time_limit=defaults.time_limit if time_limit is None else time_limit,
        seed=args.seed,
        resolution=defaults.resolution if args.resolution is None else args.resolution,
        query=None if args.all_queries else args.query_index,
        simplify=not args.no_simplify,
    )


def _load(args: argparse.Namespace) -> tuple[Environment, QuerySet, Problem | None]:
    from vizmo.formats import env as env_format
    from vizmo.formats import ompl_problem, query
    from vizmo.formats.registry import extension, read_environment

    problem = None
    if extension(args.env) == ".cfg":
        problem = ompl_problem.read(args.env)
        environment, own = ompl_problem.problem_to_environment(problem)
        env_format.load_geometry(environment)
    else:
        environment, own = read_environment(args.env), None
    if args.query is not None:
        return environment, query.read(args.query, environment=environment), problem
    if own is None:
        raise _InputError(f"{args.env}: the environment holds no query: give --query Q")
    return environment, own, problem


class _InputError(Exception):
    """A complaint about the command's input, printed as it is."""


def _env_name(env: str, out_map: str | None) -> str:
    """The environment as the map names it: relative to the map's folder."""
    if out_map is None:
        return env
    return os.path.relpath(os.path.abspath(env), os.path.dirname(os.path.abspath(out_map)))


def run(args: argparse.Namespace) -> int:
    """``vizmo plan``: exit 0 after a run (solved or not), 2 on bad input."""
    from pydantic import ValidationError

    from vizmo.formats.registry import read_roadmap
    from vizmo.planning.catalog import CatalogError
    from vizmo.planning.results import command_line, write_results
    from vizmo.planning.run import PlanningError, plan_request

    try:
        environment, queries, problem = _load(args)
        request = request_from_args(args, problem)
    except _InputError as error:
        print(error, file=sys.stderr)
        return EXIT_BAD_INPUT
    except CatalogError as error:
        print(f"vizmo plan: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except ValidationError as error:
        first = error.errors()[0]
        where = ".".join(str(part) for part in first["loc"])
        print(f"vizmo plan: {where}: {first['msg']}", file=sys.stderr)
        return EXIT_BAD_INPUT
    start = read_roadmap(args.map, environment) if args.map else None
    try:
        result = plan_request(environment, queries, request, roadmap=start)
    except (CatalogError, PlanningError) as error:
        print(f"{args.query or args.env}: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    written = write_results(
        result,
        environment,
        request,
        map_file=None if args.out_map is None else Path(args.out_map),
        path_file=None if args.out_path is None else Path(args.out_path),
        env_name=_env_name(args.env, args.out_map),
    )
    command = command_line(
        request,
        env=args.env,
        query=args.query,
        map_in=args.map,
        out_map=args.out_map,
        out_path=args.out_path,
    )
    document = {
        "solved": result.solved,
        "exact": result.exact,
        "time": result.time,
        "nodes": result.nodes,
        "edges": result.edges,
        "connected_components": result.connected_components,
        "path_length": result.path_length,
        "simplified_length": result.simplified_length,
        "collision_checks": result.collision_checks,
        "command": shlex.join(command),
        "queries": [
            {
                "index": q.index,
                "solved": q.solved,
                "exact": q.exact,
                "path_length": q.path_length,
                "simplified_length": q.simplified_length,
                "time": q.time,
            }
            for q in result.queries
        ],
        "written": [str(p) for p in written],
        "notes": result.notes,
    }
    print(json.dumps(document, allow_nan=False))
    return 0
