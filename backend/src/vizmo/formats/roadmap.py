"""PMPL roadmaps (``.map``, ``.cfgmap``; formats.md 1.5), read fast into arrays.

Current files: an ENVFILE section naming the environment (the first line before the graph
that does not start with ``#``), then ``#####GRAPHSTART#####``, the header ``nV nE maxVID``,
one vertex per line ``VID cfg nAdj (target nIntermediates cfg*nIntermediates weight)*`` and
``#####GRAPHSTOP#####``. Legacy files (``Roadmap Version Number 061300|041805``) carry
PREAMBLE, ENVFILE, LP, CD, DM (a count, then that many lines) and RNGSEED sections, and
vertices ``VID cfg obst tag clearance nAdj (target lpIndex weight)*`` (legacy cfgs, the
three InfoCfg integers kept as :attr:`Roadmap.node_info`).

The cfg width comes from the environment when one is given, else from the environment the
header names (if it reads and fits the first vertex line), else from the vertex lines: the
smallest DOF count that makes each of the first lines parse exactly (if none does, the one
that fits most of them, and the error is then reported where a line does not fit). Cfgs
start with a robot index when every one of those lines has an integer literal after the
VID. Without an environment values are not converted (see :mod:`vizmo.formats.cfg`).

Reading: every number of the graph section is parsed at once (``np.fromstring``); a walk
over the vertex blocks finds where each field is, and the fields are then gathered and
validated as arrays. Any failure is reported at the token where it happens. Edges stay as
directed in the file; an edge to an id that no vertex has is an error. ``nE`` and
``maxVID`` are not checked against the graph (the writer recomputes them; PMPL writes nV
as maxVID). Integer fields take any number with an integral value.
"""

from __future__ import annotations

import os
import re
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
import numpy.typing as npt

from vizmo.errors import FormatError
from vizmo.formats.cfg import LARGEST, MAX_ROBOT_INDEX, CfgUnits, format_cfgs
from vizmo.formats.textio import read_text, write_text_atomic
from vizmo.formats.tokens import is_integer, is_number
from vizmo.model import Environment, LegacyMapHeader, Roadmap
from vizmo.model.arrays import FloatArray, IntArray

MapVariant = Literal["current", "legacy"]
MAP_VARIANTS: tuple[MapVariant, ...] = ("current", "legacy")

LEGACY_VERSION = "041805"
COUNTED_SECTIONS = ("LP", "CD", "DM")
"""Legacy sections that start with the number of lines that follow."""
_SAMPLE_LINES = 8
"""Vertex lines used to infer the cfg width."""
_INFERENCE_STEPS = 1_000_000
"""Edges that width inference may walk in all: hostile lines cannot make it quadratic."""
_EXACT = 2.0**53
"""Integer fields at or above this are junk (float64 holds every integer below it)."""
_LEGACY_START = re.compile(r"\s*roadmap\s+version\s+number\s+(\S+)", re.IGNORECASE)
_SECTION = re.compile(r"#####([A-Za-z]+?)(START|STOP)#####", re.IGNORECASE)
_COMMENT = re.compile(r"(^|\s)#[^\n]*")


def _marker(text: str, name: str, start: int) -> tuple[int, int] | None:
    """(start, end) of the first line from ``start`` whose first token is ``#####NAME#####``
    (one look per line, so long lines of ``#`` cost no more than other text)."""
    want = f"#####{name}#####"
    at = text.find("#", start)
    while at >= 0:
        line_start = max(text.rfind("\n", 0, at) + 1, start)
        line_end = text.find("\n", at)
        line_end = len(text) if line_end < 0 else line_end
        if not text[line_start:at].strip() and text[at : at + len(want)].upper() == want:
            return line_start, line_end
        at = text.find("#", line_end)
    return None


def _line_number(text: str, offset: int) -> int:
    return text.count("\n", 0, offset) + 1


def _last_line(text: str) -> int:
    return max(_line_number(text, len(text)) - text.endswith("\n"), 1)


# --- header -------------------------------------------------------------------------------


@dataclass
class _Header:
    env_file: str | None
    legacy: LegacyMapHeader | None


def _sections(lines: list[str], file: str | None) -> dict[str, tuple[int, list[str]]]:
    """``#####NAMESTART#####`` ... ``#####NAMESTOP#####`` blocks: name -> (line of the start
    marker, the stripped non-empty lines inside)."""
    sections: dict[str, tuple[int, list[str]]] = {}
    open_name: str | None = None
    for number, raw in enumerate(lines, start=1):
        line = raw.strip()
        match = _SECTION.fullmatch(line)
        if open_name is None:
            if match and match.group(2).upper() == "START":
                open_name = match.group(1).upper()
                sections[open_name] = (number, [])
        elif match and match.group(2).upper() == "STOP" and match.group(1).upper() == open_name:
            open_name = None
        elif line:
            sections[open_name][1].append(line)
    if open_name is not None:
        raise FormatError(
            f"unterminated {open_name} section",
            file=file,
            line=sections[open_name][0],
            expected=f"#####{open_name}STOP#####",
            found="#####GRAPHSTART#####",
        )
    return sections


def _header(head: str, file: str | None) -> _Header:
    lines = head.split("\n")
    first = next((line for line in lines if line.strip()), "")
    legacy = _LEGACY_START.match(first)
    if legacy is None:
        env = next((s for s in (line.strip() for line in lines) if s and s[0] != "#"), None)
        return _Header(env, None)
    sections = _sections(lines, file)
    env_lines = sections.pop("ENVFILE", (0, []))[1]
    kept: dict[str, list[str]] = {}
    for name, (number, body) in sections.items():
        if name in COUNTED_SECTIONS:
            count = body[0] if body else ""
            if not is_integer(count) or int(count) != len(body) - 1:
                raise FormatError(
                    f"bad {name} section",
                    file=file,
                    line=number + 1,
                    expected=f"the number of {name} lines that follow ({max(len(body) - 1, 0)})",
                    found=count or "#####" + name + "STOP#####",
                )
            body = body[1:]
        kept[name] = body
    return _Header(
        env_lines[0] if env_lines else None,
        LegacyMapHeader(version=legacy.group(1), sections=kept),
    )


# --- graph section ------------------------------------------------------------------------


@dataclass
class _Section:
    """The text between the graph markers, and how to point at one of its tokens."""

    text: str
    first_line: int
    file: str | None

    @property
    def end_line(self) -> int:
        """The line of the GRAPHSTOP marker."""
        return self.first_line + self.text.count("\n")

    def lines(self) -> Iterator[str]:
        start = 0
        while start < len(self.text):
            end = self.text.find("\n", start)
            end = len(self.text) if end < 0 else end
            yield self.text[start:end]
            start = end + 1

    def words(self) -> Iterator[tuple[str, int, int]]:
        """(token, line, column) in order, comments left out."""
        for offset, line in enumerate(self.lines()):
            column = 0
            for word in line.split():
                column = line.index(word, column)
                if word.startswith("#"):
                    break
                yield word, self.first_line + offset, column + 1
                column += len(word)

    def error(self, index: int, message: str, expected: str) -> FormatError:
        """An error at the ``index``-th number (the GRAPHSTOP line past the last one)."""
        for k, (word, line, column) in enumerate(self.words()):
            if k == index:
                return FormatError(
                    message, file=self.file, line=line, column=column, expected=expected, found=word
                )
        return FormatError(
            message,
            file=self.file,
            line=self.end_line,
            expected=expected,
            found="#####GRAPHSTOP#####",
        )

    def numbers(self) -> FloatArray:
        text = _COMMENT.sub(r"\1", self.text) if "#" in self.text else self.text
        values: FloatArray | None = np.zeros(0)
        if text and not text.isspace():  # numpy reads blank text as [-1.0]
            try:
                values = np.fromstring(text, sep=" ")
            except ValueError:
                values = None
        if values is None:
            values = self._numbers_one_by_one()
        bad = ~(np.abs(values) <= LARGEST)
        if bad.any():
            raise self.error(int(bad.argmax()), "number out of range", f"at most {LARGEST:g}")
        return values

    def _numbers_one_by_one(self) -> FloatArray:
        values: list[float] = []
        for word, line, column in self.words():
            if not is_number(word):
                raise FormatError(
                    "bad number",
                    file=self.file,
                    line=line,
                    column=column,
                    expected="a decimal number",
                    found=word,
                )
            values.append(float(word))
        return np.array(values, dtype=np.float64)

    def sample_lines(self, count: int) -> list[list[tuple[str, int, int]]]:
        """The first ``count`` lines that hold tokens."""
        lines: list[list[tuple[str, int, int]]] = []
        for word in self.words():
            if lines and lines[-1][0][1] == word[1]:
                lines[-1].append(word)
            elif len(lines) == count:
                break
            else:
                lines.append([word])
        return lines


@dataclass(frozen=True)
class _Layout:
    dofs: int
    indexed: bool
    legacy: bool

    @property
    def cfg_width(self) -> int:
        return int(self.indexed) + self.dofs

    @property
    def head(self) -> int:
        """Tokens of a vertex before its adjacency count."""
        return 1 + self.cfg_width + (3 if self.legacy else 0)


def _is_count(value: float) -> bool:
    return 0.0 <= value < _EXACT and value == int(value)


def _integral(values: FloatArray) -> npt.NDArray[np.bool_]:
    return np.asarray((np.abs(values) < _EXACT) & (values == np.floor(values)), dtype=bool)


@dataclass
class _Budget:
    steps: int = _INFERENCE_STEPS


def _fits(values: Sequence[float], layout: _Layout, budget: _Budget) -> bool:
    """Whether one line is exactly one vertex in ``layout`` (False once the budget is spent)."""
    at = layout.head
    if at >= len(values) or not _is_count(values[at]):
        return False
    at += 1
    for _ in range(int(values[at - 1])):
        budget.steps -= 1
        if budget.steps < 0:
            return False
        if layout.legacy:
            at += 3
        else:
            if at + 1 >= len(values) or not _is_count(values[at + 1]):
                return False
            at += 3 + int(values[at + 1]) * layout.cfg_width
        if at > len(values):
            return False
    return at == len(values)


def _robot_token(line: list[tuple[str, int, int]]) -> int | None:
    if len(line) < 2 or not is_integer(line[1][0]) or len(line[1][0]) > 8:
        return None
    value = int(line[1][0])
    return value if value <= MAX_ROBOT_INDEX else None


def _environment_layout(
    vertices: list[list[tuple[str, int, int]]], units: CfgUnits, legacy: bool, file: str | None
) -> _Layout:
    indexed = not legacy and all(_robot_token(v) is not None for v in vertices)
    robot = (_robot_token(vertices[0]) or 0) if indexed else 0
    dofs = units.dofs(robot)
    if dofs is None:
        word, line, column = vertices[0][1]
        raise FormatError(
            "no such robot",
            file=file,
            line=line,
            column=column,
            expected=f"a robot index below {units.robot_count}",
            found=word,
        )
    layout = _Layout(dofs, indexed, legacy)
    unindexed = _Layout(units.dofs(0) or 0, False, legacy)
    first = [float(w[0]) for w in vertices[0]]
    budget = _Budget()
    if indexed and not _fits(first, layout, budget) and _fits(first, unindexed, budget):
        return unindexed
    return layout


def _inferred_layout(
    vertices: list[list[tuple[str, int, int]]], legacy: bool, file: str | None
) -> _Layout:
    """The first layout (indexed first, then by DOF count) that fits every sample line, or
    else the one that fits most of them, so that the walk then points at a line that does
    not fit."""
    rows = [[float(w[0]) for w in line] for line in vertices]
    indexed = not legacy and all(_robot_token(v) is not None for v in vertices)
    best: tuple[int, _Layout] | None = None
    budget = _Budget()
    for flag in (True, False) if indexed else (False,):
        for dofs in range(1, max(len(r) for r in rows)):
            layout = _Layout(dofs, flag, legacy)
            fitting = sum(_fits(row, layout, budget) for row in rows)
            if fitting == len(rows):
                return layout
            if fitting and (best is None or fitting > best[0]):
                best = (fitting, layout)
    if best is not None:
        return best[1]
    _, line, column = vertices[0][0]
    raise FormatError(
        "cannot tell the configuration width from the vertex lines (give the environment)",
        file=file,
        line=line,
        column=column,
        expected="one vertex per line: VID cfg nAdj, then each edge",
        found=" ".join(w[0] for w in vertices[0][:6]) + " ...",
    )


def _header_environment(env_file: str | None, file: str | None) -> Environment | None:
    """The environment a map's header names, when it is a readable file next to the map."""
    if env_file is None or file is None or os.path.isabs(env_file):
        return None
    candidate = os.path.join(os.path.dirname(os.path.abspath(file)), env_file)
    if not os.path.isfile(candidate):
        return None
    from vizmo.formats import env as env_format

    try:
        return env_format.read(candidate, load_geometry=False)
    except FormatError:
        return None


def _layout(
    section: _Section,
    legacy: bool,
    vertex_count: int,
    environment: Environment | None,
    env_file: str | None,
) -> tuple[_Layout, CfgUnits]:
    """The cfg layout of the vertices, and the units to convert their values with."""
    units = CfgUnits(environment)
    sample = section.sample_lines(_SAMPLE_LINES + 1)
    vertices = sample[1:] if len(sample[0]) == 3 else []
    if vertex_count == 0 or (environment is not None and not vertices):
        return _Layout(units.dofs(0) or 0, not legacy, legacy), units
    if environment is not None:
        return _environment_layout(vertices, units, legacy, section.file), units
    if not vertices:
        word, line, column = sample[0][min(3, len(sample[0]) - 1)]
        raise FormatError(
            "the graph header must be alone on its line (or give the environment)",
            file=section.file,
            line=line,
            column=column,
            expected="nV nE maxVID on one line",
            found=word,
        )
    named = _header_environment(env_file, section.file)
    if named is not None:
        units = CfgUnits(named)
        try:
            layout = _environment_layout(vertices, units, legacy, section.file)
        except FormatError:
            layout = None
        first = [float(w[0]) for w in vertices[0]]
        if layout is not None and _fits(first, layout, _Budget()):
            return layout, units
    return _inferred_layout(vertices, legacy, section.file), CfgUnits()


# --- structure ----------------------------------------------------------------------------


@dataclass
class _Structure:
    """Where each vertex's VID and each edge's target are among the section's numbers."""

    vertex_starts: IntArray
    degrees: IntArray
    edge_starts: IntArray
    intermediate_counts: IntArray


def _edge_starts_simple(vertex_starts: IntArray, degrees: IntArray, head: int) -> IntArray:
    """Edge positions when every edge takes 3 numbers."""
    first = np.cumsum(degrees) - degrees
    within = np.arange(int(degrees.sum())) - np.repeat(first, degrees)
    return np.asarray(np.repeat(vertex_starts + head + 1, degrees) + 3 * within, dtype=np.int64)


def _walk_simple(values: FloatArray, layout: _Layout, vertex_count: int) -> _Structure | None:
    """The structure if no edge has intermediates (always so in legacy maps), else None
    (also for anything malformed, which :func:`_walk` then reports)."""
    view = values.data
    end = len(values)
    head = layout.head
    starts = [0] * vertex_count
    at = 3
    for vertex in range(vertex_count):
        count_at = at + head
        if count_at >= end:
            return None
        degree = view[count_at]
        if not 0.0 <= degree <= end:
            return None
        starts[vertex] = at
        at = count_at + 1 + 3 * int(degree)
    if at != end:
        return None
    vertex_starts = np.array(starts, dtype=np.int64)
    degree_values = values[vertex_starts + head]
    if not _integral(degree_values).all():
        return None
    degrees = degree_values.astype(np.int64)
    edge_starts = _edge_starts_simple(vertex_starts, degrees, head)
    if not layout.legacy and (values[edge_starts + 1] != 0).any():
        return None
    return _Structure(vertex_starts, degrees, edge_starts, np.zeros(len(edge_starts), np.int64))


def _walk(values: FloatArray, layout: _Layout, vertex_count: int, section: _Section) -> _Structure:
    """The structure, number by number, with an error at the first thing out of place."""
    view = values.data
    end = len(values)
    head, width = layout.head, layout.cfg_width
    vertex_starts: list[int] = []
    degrees: list[int] = []
    edge_starts: list[int] = []
    intermediates: list[int] = []

    def count(at: int, what: str, item: int) -> int:
        if at >= end:
            raise section.error(end, "graph ends early", what)
        value = view[at]
        if not _is_count(value):
            raise section.error(at, "bad count", f"{what} (a non-negative integer)")
        if value * max(item, 1) > end - at - 1:
            raise section.error(at, "count too large", f"{what} that the graph can hold")
        return int(value)

    at = 3
    for vertex in range(vertex_count):
        where = f"vertex {vertex + 1} of {vertex_count}"
        degree = count(at + head, f"the adjacency count of {where}", 3)
        vertex_starts.append(at)
        degrees.append(degree)
        at += head + 1
        for _ in range(degree):
            edge_starts.append(at)
            if layout.legacy:
                intermediates.append(0)
                at += 3
                continue
            inner = count(at + 1, f"the intermediate count of an edge of {where}", width)
            intermediates.append(inner)
            at += 2 + inner * width
            if at >= end:
                raise section.error(end, "graph ends early", f"the weight of an edge of {where}")
            at += 1
    if at != end:
        raise section.error(at, "unexpected data after the last vertex", "#####GRAPHSTOP#####")
    return _Structure(
        np.array(vertex_starts, dtype=np.int64),
        np.array(degrees, dtype=np.int64),
        np.array(edge_starts, dtype=np.int64),
        np.array(intermediates, dtype=np.int64),
    )


# --- fields -------------------------------------------------------------------------------


class _Problems:
    """Validation failures found as arrays; the one earliest in the file is raised."""

    def __init__(self, section: _Section) -> None:
        self.section = section
        self.first: tuple[int, str, str] | None = None

    def check(self, ok: np.ndarray, positions: np.ndarray, message: str, expected: str) -> None:
        if ok.all():
            return
        at = int(positions[~ok].min())
        if self.first is None or at < self.first[0]:
            self.first = (at, message, expected)

    def raise_first(self) -> None:
        if self.first is not None:
            raise self.section.error(*self.first)


def _graph(
    section: _Section,
    legacy: bool,
    environment: Environment | None,
    env_file: str | None,
) -> dict[str, object]:
    values = section.numbers()
    if len(values) < 3:
        raise section.error(len(values), "missing graph header", "nV nE maxVID")
    for at, what in enumerate(("the vertex count nV", "the edge count nE", "the largest id")):
        if not _is_count(values[at]):
            raise section.error(at, "bad graph header", f"{what} (a non-negative integer)")
    vertex_count = int(values[0])
    if vertex_count > (len(values) - 3) // 2:
        raise section.error(0, "vertex count too large", "a vertex count the graph can hold")
    layout, units = _layout(section, legacy, vertex_count, environment, env_file)
    if vertex_count > (len(values) - 3) // (layout.head + 1):
        raise section.error(0, "vertex count too large", "a vertex count the graph can hold")
    structure = _walk_simple(values, layout, vertex_count) or _walk(
        values, layout, vertex_count, section
    )
    return _fields(values, structure, layout, units, section)


def _fields(
    values: FloatArray,
    structure: _Structure,
    layout: _Layout,
    units: CfgUnits,
    section: _Section,
) -> dict[str, object]:
    problems = _Problems(section)
    starts, edge_starts = structure.vertex_starts, structure.edge_starts
    dofs, width = layout.dofs, layout.cfg_width
    id_values = values[starts]
    problems.check(
        _integral(id_values) & (id_values >= 0), starts, "bad vertex id", "a non-negative integer"
    )
    robot = 0
    if layout.indexed and len(starts):
        robots = values[starts + 1]
        first = robots[0]
        valid = _is_count(first) and first <= MAX_ROBOT_INDEX and units.has_robot(int(first))
        problems.check(np.array([valid]), starts[:1] + 1, "bad robot index", "a robot index")
        problems.check(
            np.asarray(robots == first),
            starts + 1,
            "vertex of another robot",
            f"robot index {first:g}",
        )
        robot = int(first) if valid else 0
    ids = np.where(_integral(id_values), id_values, -1).astype(np.int64)
    order = np.argsort(ids, kind="stable")
    sorted_ids = ids[order]
    repeated = np.zeros(len(ids), dtype=bool)
    repeated[order[1:][sorted_ids[1:] == sorted_ids[:-1]]] = True
    problems.check(~repeated, starts, "duplicate vertex id", "an id no other vertex has")

    target_values = values[edge_starts]
    rows = np.searchsorted(sorted_ids, target_values)
    rows = np.minimum(rows, max(len(ids) - 1, 0))
    found = (sorted_ids[rows] == target_values) if len(ids) else np.zeros(0, dtype=bool)
    problems.check(found, edge_starts, "edge to a missing vertex", "the id of a vertex")

    cfg_columns = np.arange(dofs) + 1 + int(layout.indexed)
    configs = values[starts[:, None] + cfg_columns]
    fields: dict[str, object] = {"robot": robot}
    counts = structure.intermediate_counts
    offsets = np.zeros(len(counts) + 1, dtype=np.int64)
    np.cumsum(counts, out=offsets[1:])
    edge_of = np.repeat(np.arange(len(counts)), counts)
    inner_starts = edge_starts[edge_of] + 2 + (np.arange(len(edge_of)) - offsets[edge_of]) * width
    if layout.legacy:
        info_at = starts[:, None] + 1 + dofs + np.arange(3)
        info = values[info_at]
        problems.check(
            _integral(info).ravel(),
            info_at.ravel(),
            "bad InfoCfg field",
            "an integer",
        )
        planners = values[edge_starts + 1]
        problems.check(_integral(planners), edge_starts + 1, "bad local planner", "an integer")
        weights = values[edge_starts + 2]
        fields["node_info"] = np.where(_integral(info), info, 0).astype(np.int64)
        fields["planner_ids"] = np.where(_integral(planners), planners, 0).astype(np.int64)
    else:
        weights = values[edge_starts + 2 + counts * width]
        fields["planner_ids"] = np.full(len(edge_starts), -1, dtype=np.int64)
        if layout.indexed:
            inner_robots = values[inner_starts]
            problems.check(
                inner_robots == robot, inner_starts, "bad robot index", f"robot index {robot}"
            )
    problems.raise_first()
    inner = values[inner_starts[:, None] + np.arange(dofs) + int(layout.indexed)]
    sources = np.repeat(np.arange(len(ids)), structure.degrees)
    fields.update(
        ids=ids,
        configs=units.to_model(configs, robot, layout.indexed),
        edges=np.column_stack([sources, order[rows]]),
        weights=weights,
        intermediate_offsets=offsets,
        intermediates=units.to_model(inner, robot, layout.indexed),
    )
    return fields


# --- reading and writing ------------------------------------------------------------------


def loads(text: str, file: str | None = None, environment: Environment | None = None) -> Roadmap:
    if "\r" in text:
        text = text.replace("\r\n", "\n").replace("\r", "\n")
    start = _marker(text, "GRAPHSTART", 0)
    if start is None:
        raise FormatError(
            "no graph",
            file=file,
            line=_last_line(text),
            expected="#####GRAPHSTART#####",
            found="end of file",
        )
    stop = _marker(text, "GRAPHSTOP", start[1])
    if stop is None:
        raise FormatError(
            "unterminated graph",
            file=file,
            line=_last_line(text),
            expected="#####GRAPHSTOP#####",
            found="end of file",
        )
    header = _header(text[: start[0]], file)
    first_line = _line_number(text, start[1]) + 1
    section = _Section(text[start[1] + 1 : stop[0]], first_line, file)
    fields = _graph(section, header.legacy is not None, environment, header.env_file)
    return Roadmap.model_validate({**fields, "env_file": header.env_file, "legacy": header.legacy})


def read(path: str | os.PathLike[str], environment: Environment | None = None) -> Roadmap:
    name = os.fspath(path)
    try:
        return loads(read_text(name), file=name, environment=environment)
    except FormatError as error:
        raise error.located(name) from None


def _edge_texts(roadmap: Roadmap, order: IntArray, middles: list[str]) -> list[str]:
    targets = roadmap.ids[roadmap.edges[order, 1]].tolist()
    weights = roadmap.weights[order].tolist()
    return [f"{t} {m} {w!r}" for t, m, w in zip(targets, middles, weights, strict=True)]


def _vertex_lines(
    roadmap: Roadmap, heads: list[str], order: IntArray, edges: list[str]
) -> list[str]:
    degrees = np.bincount(roadmap.edges[:, 0], minlength=roadmap.node_count)
    bounds = np.zeros(roadmap.node_count + 1, dtype=np.int64)
    np.cumsum(degrees, out=bounds[1:])
    ids, marks = roadmap.ids.tolist(), bounds.tolist()
    return [
        " ".join(
            [f"{ids[v]} {heads[v]} {marks[v + 1] - marks[v]}", *edges[marks[v] : marks[v + 1]]]
        )
        for v in range(roadmap.node_count)
    ]


def _graph_lines(roadmap: Roadmap, units: CfgUnits, legacy: bool) -> list[str]:
    robot = roadmap.robot
    order = np.argsort(roadmap.edges[:, 0], kind="stable")
    configs = units.to_file(roadmap.configs, robot, indexed=not legacy)
    heads = format_cfgs(configs, None if legacy else robot)
    if legacy:
        info = roadmap.node_info
        info_rows = np.full((roadmap.node_count, 3), -1) if info is None else info
        heads = [f"{h} {a} {b} {c}" for h, (a, b, c) in zip(heads, info_rows.tolist(), strict=True)]
        middles = [str(p) for p in roadmap.planner_ids[order].tolist()]
    else:
        counts = np.diff(roadmap.intermediate_offsets)[order]
        middles = [str(c) for c in counts.tolist()]
        inner = format_cfgs(units.to_file(roadmap.intermediates, robot, indexed=True), robot)
        offsets = roadmap.intermediate_offsets[order].tolist()
        for position in np.flatnonzero(counts).tolist():
            lo = offsets[position]
            middles[position] = " ".join([middles[position], *inner[lo : lo + counts[position]]])
    lines = _vertex_lines(roadmap, heads, order, _edge_texts(roadmap, order, middles))
    header = f"{roadmap.node_count} {len(roadmap.edges)} {roadmap.node_count}"
    return ["#####GRAPHSTART#####", header, *lines, "#####GRAPHSTOP#####"]


def _legacy_header(roadmap: Roadmap) -> list[str]:
    header = roadmap.legacy or LegacyMapHeader(version=LEGACY_VERSION)
    sections = dict(header.sections)
    sections["ENVFILE"] = [] if roadmap.env_file is None else [roadmap.env_file]
    names = ["PREAMBLE", "ENVFILE", *COUNTED_SECTIONS]
    if header.version == LEGACY_VERSION or "RNGSEED" in sections:
        names.append("RNGSEED")
    names += [n for n in sections if n not in names]
    lines = [f"Roadmap Version Number {header.version}"]
    for name in names:
        body = sections.get(name, [])
        counted = [str(len(body))] if name in COUNTED_SECTIONS else []
        lines += [f"#####{name}START#####", *counted, *body, f"#####{name}STOP#####"]
    return lines


def comment_lines(comments: Sequence[str]) -> list[str]:
    """``# text`` lines (what the readers skip); a comment must be one line."""
    for text in comments:
        if "\n" in text or "\r" in text:
            raise ValueError(f"a comment must be one line: {text!r}")
    return [f"# {text}".rstrip() for text in comments]


def dumps(
    roadmap: Roadmap,
    environment: Environment | None = None,
    variant: MapVariant = "current",
    comments: Sequence[str] = (),
) -> str:
    """The current variant, or the legacy one (sections from :attr:`Roadmap.legacy`, version
    041805 with empty sections if the roadmap has none; intermediates are dropped).

    ``comments``: lines of text written as ``# text`` before the graph (first in a current
    map, after the version line in a legacy one), which reading skips."""
    if variant not in MAP_VARIANTS:
        raise ValueError(f"unknown map variant {variant!r}: expected one of {MAP_VARIANTS}")
    units = CfgUnits(environment)
    notes = comment_lines(comments)
    if variant == "legacy":
        version, *header = _legacy_header(roadmap)
        lines = [version, *notes, *header, *_graph_lines(roadmap, units, legacy=True)]
    else:
        envfile = [] if roadmap.env_file is None else [roadmap.env_file]
        if envfile:
            envfile = ["#####ENVFILESTART#####", *envfile, "#####ENVFILESTOP#####"]
        lines = [*notes, *envfile, *_graph_lines(roadmap, units, legacy=False)]
    return "".join(line + "\n" for line in lines)


def write(
    roadmap: Roadmap,
    path: str | os.PathLike[str],
    environment: Environment | None = None,
    variant: MapVariant = "current",
    comments: Sequence[str] = (),
) -> None:
    write_text_atomic(path, dumps(roadmap, environment, variant, comments))
