"""Queries (``.query``, formats.md 1.4): cfg lines, the first the start and the rest goals.

Cfg lines are read until one fails to parse; the rest of the query is ignored (real files
carry junk such as ``// three extra fields``). Vizmo Web keeps several queries in one file,
separated by ``#VIZMO_QUERY`` lines (a comment to PMPL, which therefore reads the first
query, and stops at the directive as at any junk); a file without the directive is one query.

With several robots, a query's lines are interleaved by waypoint (every robot's start, then
every robot's first goal, ...); each robot's first line is its start. Units: see
:mod:`vizmo.formats.cfg` (without an environment, values are kept as the file has them).
"""

from __future__ import annotations

import os
from collections.abc import Sequence

from vizmo.errors import FormatError
from vizmo.formats.cfg import (
    CfgLine,
    CfgLineReader,
    CfgUnits,
    detect_indexed,
    group_by_robot,
    interleave,
    is_numeric_line,
    token_lines,
)
from vizmo.formats.textio import read_text, write_text_atomic
from vizmo.formats.tokens import Token
from vizmo.model import Environment, Query, QuerySet

DIRECTIVE = "#VIZMO_QUERY"


def _blocks(lines: list[list[Token]]) -> list[list[list[Token]]]:
    """The lines of each query: a directive starting a line starts a new query (the rest of
    that line is a label, ignored); elsewhere the directive is a comment like any other."""
    blocks: list[list[list[Token]]] = [[]]
    for line in lines:
        cut = next((i for i, t in enumerate(line) if t.text == DIRECTIVE), len(line))
        if cut == 0:
            blocks.append([])
        else:
            blocks[-1].append(line[:cut])
    return blocks


def _leading_cfg_lines(block: Sequence[Sequence[Token]]) -> list[Sequence[Token]]:
    run: list[Sequence[Token]] = []
    for line in block:
        if not is_numeric_line(line):
            break
        run.append(line)
    return run


def loads(text: str, file: str | None = None, environment: Environment | None = None) -> QuerySet:
    units = CfgUnits(environment)
    blocks = _blocks(token_lines(text, directives=[DIRECTIVE]))
    candidates = [line for block in blocks for line in _leading_cfg_lines(block)]
    reader = CfgLineReader(units, detect_indexed(candidates, units), file)
    queries: list[Query] = []
    first_failure: FormatError | None = None
    for block in blocks:
        cfgs: list[CfgLine] = []
        failure: FormatError | None = None
        for line in block:
            try:
                cfgs.append(reader.parse(line))
            except FormatError as error:
                failure = error
                break
        first_failure = first_failure or failure
        if not cfgs:
            continue
        waypoints = group_by_robot(cfgs, units, reader.indexed)
        short = [r for r, w in waypoints.items() if len(w) < 2]
        if short:
            if failure is not None:
                raise failure
            raise FormatError(
                "a query needs a start and at least one goal",
                file=file,
                line=cfgs[-1].line,
                expected=f"a goal configuration for robot {short[0]}",
                found="end of query",
            )
        queries.append(Query(waypoints=waypoints))
    if not queries:
        if first_failure is not None:
            raise first_failure
        raise FormatError(
            "no configurations",
            file=file,
            line=max(text.count("\n"), 1),
            expected="a start configuration",
            found="end of file",
        )
    return QuerySet(queries=queries)


def read(path: str | os.PathLike[str], environment: Environment | None = None) -> QuerySet:
    name = os.fspath(path)
    try:
        return loads(read_text(name), file=name, environment=environment)
    except FormatError as error:
        raise error.located(name) from None


def dumps(queries: QuerySet, environment: Environment | None = None) -> str:
    """The 2012 form (robot indices), queries separated by ``#VIZMO_QUERY`` lines."""
    units = CfgUnits(environment)
    lines: list[str] = []
    for number, query in enumerate(queries.queries):
        if number:
            lines.append(DIRECTIVE)
        lines += interleave(query.waypoints, units, indexed=True)
    return "".join(line + "\n" for line in lines)


def write(
    queries: QuerySet, path: str | os.PathLike[str], environment: Environment | None = None
) -> None:
    write_text_atomic(path, dumps(queries, environment))
