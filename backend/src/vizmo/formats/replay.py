"""Planner debug replays (``.vd``, formats.md 1.8): one command per line.

- ``AddNode cfg``, ``RemoveNode cfg``, ``AddEdge cfg cfg``, ``RemoveEdge cfg cfg``;
- ``AddTempCfg cfg 0|1`` (1: valid), ``AddTempRay cfg``, ``AddTempEdge cfg cfg``;
- ``ClearAll``, ``ClearLastTemp``, ``ClearComments``, ``Comment text`` (the rest of the line,
  ``#`` included);
- ``AddRegion <region>``, ``RemoveRegion <region>`` in the ``.regions`` syntax;
- ``QueryInstruction cfg cfg``.

PMPL writes ``Query`` lines, which Vizmo does not understand: they are skipped and kept out
of the model, so writing a replay back drops them. Any other command is an error.

A cfg is a cfg line's tokens (formats.md 1.3: a robot index, then the DOFs; pre-2012 files
have no index). Its width comes from the environment's DOF layouts when one is given;
otherwise it is inferred per line (the whole argument list is one cfg, two-cfg commands are
split in half) and every cfg of a robot must then have that robot's first width. Units as in
:mod:`vizmo.formats.cfg` (without an environment, values are kept as the file has them).

Reading checks the syntax only: whether an edge's cfgs are nodes is the replay's business
(:class:`vizmo.model.ReplayState` records such commands as problems and goes on).
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np

from vizmo.errors import FormatError
from vizmo.formats.cfg import (
    CfgLineReader,
    CfgUnits,
    detect_indexed,
    format_cfgs,
    token_error,
    token_lines,
)
from vizmo.formats.regions import format_region, parse_region
from vizmo.formats.textio import read_text, write_text_atomic
from vizmo.formats.tokens import Token, TokenStream
from vizmo.model import Environment, Region, Replay, ReplayCommand, ReplayOp
from vizmo.model.replay import CFG_COUNTS, REGION_OPS

IGNORED = "Query"
"""PMPL's query command, which Vizmo skips."""
_OPS = {op.value.lower(): op for op in ReplayOp}


@dataclass(slots=True)
class _Line:
    op: ReplayOp
    word: Token
    groups: list[list[Token]]
    valid: bool = True
    text: str = ""
    region: Region | None = None


def _parse_line(tokens: list[Token], raw: str, file: str | None) -> _Line | None:
    word, args = tokens[0], tokens[1:]
    if word.text.lower() == IGNORED.lower():
        return None
    op = _OPS.get(word.text.lower())
    if op is None:
        commands = ", ".join(op.value for op in ReplayOp)
        raise token_error(word, "unknown debug command", f"one of {commands}", file)
    line = _Line(op, word, [])
    if op is ReplayOp.COMMENT:
        line.text = raw[word.column - 1 + len(word.text) :].strip()
    elif op in REGION_OPS:
        stream = TokenStream(args, file, end_line=word.line)
        line.region = parse_region(stream)
        if not stream.at_end:
            raise stream.error("unexpected token after the region", "end of line")
    elif op in CFG_COUNTS:
        if op is ReplayOp.ADD_TEMP_CFG:
            if len(args) < 2 or args[-1].text not in ("0", "1"):
                raise token_error(
                    args[-1] if args else word, "bad validity", "a cfg then 0 or 1", file
                )
            line.valid = args.pop().text == "1"
        count = CFG_COUNTS[op]
        if not args or len(args) % count:
            found = args[-1] if args else word
            raise token_error(found, "configurations of unequal width", f"{count} cfgs", file)
        width = len(args) // count
        line.groups = [args[i * width : (i + 1) * width] for i in range(count)]
    elif args:
        raise token_error(args[0], "unexpected token", f"nothing after {op.value}", file)
    return line


def loads(text: str, file: str | None = None, environment: Environment | None = None) -> Replay:
    raw = text.splitlines()
    lines = [
        parsed
        for tokens in token_lines(text)
        if (parsed := _parse_line(tokens, raw[tokens[0].line - 1], file)) is not None
    ]
    units = CfgUnits(environment)
    indexed = detect_indexed([g for line in lines for g in line.groups], units)
    reader = CfgLineReader(units, indexed, file)
    commands = []
    for line in lines:
        cfgs = [reader.parse(group) for group in line.groups]
        robot = cfgs[0].robot if cfgs else 0
        for group, cfg in zip(line.groups, cfgs, strict=True):
            if cfg.robot != robot:
                raise token_error(group[0], "an edge between robots", f"robot {robot}", file)
        values = units.to_model([c.values for c in cfgs], robot, indexed) if cfgs else None
        commands.append(
            ReplayCommand(
                op=line.op,
                robot=robot,
                cfgs=np.zeros((0, 0)) if values is None else values,
                valid=line.valid,
                text=line.text,
                region=line.region,
            )
        )
    return Replay(commands=commands, indexed=indexed)


def read(path: str | os.PathLike[str], environment: Environment | None = None) -> Replay:
    name = os.fspath(path)
    try:
        return loads(read_text(name), file=name, environment=environment)
    except FormatError as error:
        raise error.located(name) from None


def _format_command(command: ReplayCommand, units: CfgUnits, indexed: bool) -> str:
    words = [command.op.value]
    if command.op is ReplayOp.COMMENT and command.text:
        words.append(command.text)
    if command.region is not None:
        words.append(format_region(command.region))
    if len(command.cfgs):
        if not indexed and command.robot:
            raise ValueError("cfgs without a robot index are robot 0's only")
        values = units.to_file(command.cfgs, command.robot, indexed)
        words += format_cfgs(values, command.robot if indexed else None)
    if command.op is ReplayOp.ADD_TEMP_CFG:
        words.append(str(int(command.valid)))
    return " ".join(words)


def dumps(replay: Replay, environment: Environment | None = None, indexed: bool = True) -> str:
    """Cfgs with robot indices unless ``indexed`` is false (pass ``replay.indexed`` to write
    a file back in its own variant)."""
    units = CfgUnits(environment)
    return "".join(_format_command(c, units, indexed) + "\n" for c in replay.commands)


def write(
    replay: Replay,
    path: str | os.PathLike[str],
    environment: Environment | None = None,
    indexed: bool = True,
) -> None:
    write_text_atomic(path, dumps(replay, environment, indexed))
