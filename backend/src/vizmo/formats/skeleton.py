"""Workspace skeletons (the skeleton-tools branch's ``.graph``, formats.md 1.8): a line
``nV nE``, nV vertices ``VID x y z``, then nE edges ``src tgt k`` each followed by the k
intermediate points ``x y z`` of the edge. Edges name their endpoints by vertex id.

Line breaks carry no meaning. Vertex ids must be unique and edges must name known vertices.
"""

from __future__ import annotations

import os

import numpy as np

from vizmo.errors import FormatError
from vizmo.formats.numbers import fmt_all
from vizmo.formats.points import point_rows
from vizmo.formats.textio import read_text, write_text_atomic
from vizmo.formats.tokens import Token, TokenStream, is_integer, is_number
from vizmo.model import Skeleton
from vizmo.model.arrays import FloatArray, IntArray

_VERTEX_TOKENS = 4
_EDGE_TOKENS = 3
_ID_DIGITS = 18
_MAX_ID = 10**_ID_DIGITS - 1
"""Vertex ids are at most 18 digits, so they fit an int64 array."""


def _vertices(stream: TokenStream, count: int) -> tuple[IntArray, FloatArray, list[Token]]:
    """The vertex block, checked and converted in bulk, token by token where it is bad."""
    tokens = stream.tokens[stream.position : stream.position + _VERTEX_TOKENS * count]
    id_tokens = tokens[::_VERTEX_TOKENS]
    ids = [t.text for t in id_tokens]
    coordinates = [t.text for i, t in enumerate(tokens) if i % _VERTEX_TOKENS]
    if (
        len(tokens) == _VERTEX_TOKENS * count
        and all(is_integer(t) and len(t.lstrip("+-")) <= _ID_DIGITS for t in ids)
        and all(map(is_number, coordinates))
    ):
        points = np.array(coordinates, dtype=np.float64).reshape(count, 3)
        if np.isfinite(points).all():
            stream.position += len(tokens)
            return np.array([int(t) for t in ids], dtype=np.int64), points, id_tokens
    values: list[int] = []
    rows: list[list[float]] = []
    for _ in range(count):
        values.append(stream.integer("a vertex id", -_MAX_ID, _MAX_ID))
        rows.append(stream.numbers(3, "a vertex coordinate"))
    return np.array(values, dtype=np.int64), np.array(rows).reshape(count, 3), id_tokens


def loads(text: str, file: str | None = None) -> Skeleton:
    stream = TokenStream.from_text(text, file)
    vertex_count = stream.count("the number of vertices", item_tokens=_VERTEX_TOKENS)
    edge_count = stream.count("the number of edges", item_tokens=_EDGE_TOKENS)
    ids, points, id_tokens = _vertices(stream, vertex_count)
    order = np.argsort(ids, kind="stable")
    sorted_ids = ids[order]
    repeated = np.flatnonzero(sorted_ids[1:] == sorted_ids[:-1])
    if len(repeated):
        token = id_tokens[int(order[repeated[0] + 1])]
        raise stream.error("repeated vertex id", "a vertex id not used before", token)
    ends: list[int] = []
    end_tokens: list[Token] = []
    polylines: list[FloatArray] = []
    for _ in range(edge_count):
        for role in ("source", "target"):
            ends.append(stream.integer(f"an edge's {role} vertex id", -_MAX_ID, _MAX_ID))
            end_tokens.append(stream.tokens[stream.position - 1])
        points_count = stream.count("the number of intermediate points", item_tokens=3)
        polylines.append(point_rows(stream, points_count, "an intermediate point coordinate"))
    if not stream.at_end:
        raise stream.error("unexpected token after the last edge", "end of file")
    wanted = np.array(ends, dtype=np.int64)
    at = np.minimum(np.searchsorted(sorted_ids, wanted), max(len(ids) - 1, 0))
    known = (sorted_ids[at] == wanted) if len(ids) else np.zeros(len(wanted), dtype=bool)
    if not known.all():
        token = end_tokens[int(np.argmin(known))]
        raise stream.error("no such vertex", "the id of a vertex above", token)
    rows = order[at] if len(ids) else at
    return Skeleton.from_polylines(ids, points, rows.reshape(-1, 2), polylines)


def read(path: str | os.PathLike[str]) -> Skeleton:
    name = os.fspath(path)
    try:
        return loads(read_text(name), file=name)
    except FormatError as error:
        raise error.located(name) from None


def dumps(skeleton: Skeleton) -> str:
    lines = [f"{skeleton.vertex_count} {skeleton.edge_count}"]
    lines += [
        f"{vid} {fmt_all(point)}"
        for vid, point in zip(skeleton.ids.tolist(), skeleton.points, strict=True)
    ]
    ends = skeleton.ids[skeleton.edges].tolist()
    offsets = skeleton.intermediate_offsets.tolist()
    for edge, (source, target) in enumerate(ends):
        between = skeleton.intermediates[offsets[edge] : offsets[edge + 1]]
        lines.append(" ".join([str(source), str(target), str(len(between)), fmt_all(between)]))
    return "".join(line.rstrip() + "\n" for line in lines)


def write(skeleton: Skeleton, path: str | os.PathLike[str]) -> None:
    write_text_atomic(path, dumps(skeleton))
