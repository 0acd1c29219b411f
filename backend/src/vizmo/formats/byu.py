"""BYU ``.g`` meshes (formats.md 1.7, thesis Fig. 14).

``nParts nVerts nPolys nEdges``, then nParts lines ``first last``, then the vertices
``x y z``, then the polygons as 1-based vertex indices with the last one of each negated.
Polygons with more than three vertices are split into a fan (they are convex in practice);
degenerate triangles such as the thesis cube's ``8 8 -4`` are kept. ``#`` and ``//`` start
comments (the thesis figure annotates its lines with ``//``). Parsing is vectorized: the
token list is converted by numpy, and token-by-token checks only run to locate an error.
"""

from __future__ import annotations

import os
import re
from collections.abc import Iterator

import numpy as np

from vizmo.errors import FormatError
from vizmo.formats.numbers import fmt
from vizmo.formats.textio import read_text, write_text_atomic
from vizmo.formats.tokens import is_integer, is_number
from vizmo.model.arrays import FloatArray, IntArray
from vizmo.model.geometry import Mesh

_COMMENT = re.compile(r"(?:#|//).*")


class _Words:
    """The whitespace tokens of a comment-stripped text, with lazy line lookup for errors."""

    def __init__(self, text: str, file: str | None) -> None:
        self.text = _COMMENT.sub("", text)
        self.words = self.text.split()
        self.file = file

    def line_of(self, index: int) -> int:
        """The line of word ``index``; past the end, the line of the last word."""
        index = min(index, len(self.words) - 1)
        count = 0
        for number, line in enumerate(self.text.splitlines(), start=1):
            count += len(line.split())
            if count > index:
                return number
        return 1

    def error(self, message: str, index: int, expected: str) -> FormatError:
        if index >= len(self.words):
            return FormatError(
                message,
                file=self.file,
                line=self.line_of(index),
                expected=expected,
                found="end of file",
            )
        return FormatError(
            message,
            file=self.file,
            line=self.line_of(index),
            expected=expected,
            found=self.words[index],
        )

    def chunk(self, start: int, count: int, what: str) -> list[str]:
        chunk = self.words[start : start + count]
        if len(chunk) < count:
            raise self.error("unexpected end of file", len(self.words), what)
        return chunk

    def floats(self, start: int, count: int, what: str) -> FloatArray:
        chunk = self.chunk(start, count, what)
        try:
            values = np.array(chunk, dtype=np.float64)
            good = bool(np.isfinite(values).all()) and "_" not in "".join(chunk)
        except (ValueError, OverflowError):
            good = False
        if not good:
            bad = next((k for k, w in enumerate(chunk) if not _finite_number(w)), 0)
            raise self.error("bad number", start + bad, what)
        return values

    def ints(self, start: int, count: int, what: str) -> IntArray:
        chunk = self.chunk(start, count, what)
        try:
            values = np.array(chunk, dtype=np.int64)
            good = "_" not in "".join(chunk)
        except (ValueError, OverflowError):
            good = False
        if not good:
            bad = next((k for k, w in enumerate(chunk) if not _int64(w)), 0)
            raise self.error("bad integer", start + bad, what)
        return values


def _finite_number(word: str) -> bool:
    return is_number(word) and np.isfinite(float(word))


def _int64(word: str) -> bool:
    return is_integer(word) and -(2**63) <= int(word) < 2**63


def loads(text: str, file: str | None = None) -> Mesh:
    words = _Words(text, file)
    parts, nverts, npolys, _ = (int(v) for v in words.ints(0, 4, "the header integers"))
    for index, (value, what) in enumerate(
        [(parts, "number of parts"), (nverts, "number of vertices"), (npolys, "polygons")]
    ):
        if value < 0:
            raise words.error("negative count", index, what)
    position = 4
    words.ints(position, 2 * parts, "the first and last polygon of a part")
    position += 2 * parts
    vertices = words.floats(position, 3 * nverts, "vertex coordinates").reshape(nverts, 3)
    position += 3 * nverts
    faces = _polygons(words, position, nverts, npolys)
    return Mesh(vertices=vertices, faces=faces)


def _polygons(words: _Words, start: int, nverts: int, npolys: int) -> IntArray:
    """Triangles (F, 3) 0-based from the polygon list at ``start`` (fans for larger ones)."""
    rest = len(words.words) - start
    indices = words.ints(start, rest, "vertex indices")
    ends = np.flatnonzero(indices < 0)
    if len(ends) < npolys:
        raise words.error(
            f"unexpected end of file after {len(ends)} of {npolys} polygons",
            len(words.words),
            "a polygon ending with a negative index",
        )
    used = int(ends[npolys - 1]) + 1 if npolys else 0
    if used < rest:
        raise words.error("unexpected token after the last polygon", start + used, "end of file")
    if npolys == 0:
        return np.zeros((0, 3), np.int64)
    indices, ends = np.abs(indices[:used]), ends[:npolys]
    bad = np.flatnonzero((indices < 1) | (indices > nverts))
    if len(bad):
        raise words.error("vertex index out of range", start + int(bad[0]), f"1 to {nverts}")
    starts = np.concatenate([[0], ends[:-1] + 1]).astype(np.int64)
    sizes = ends - starts + 1
    small = np.flatnonzero(sizes < 3)
    if len(small):
        raise words.error(
            "polygon with fewer than 3 vertices", start + int(starts[small[0]]), "3 or more"
        )
    counts = sizes - 2
    first = np.repeat(starts, counts)
    offsets = np.arange(int(counts.sum())) - np.repeat(np.cumsum(counts) - counts, counts)
    zero_based = indices - 1
    return np.stack(
        [zero_based[first], zero_based[first + offsets + 1], zero_based[first + offsets + 2]],
        axis=1,
    ).astype(np.int64)


def read(path: str | os.PathLike[str]) -> Mesh:
    return loads(read_text(path), os.fspath(path))


def dumps(mesh: Mesh) -> str:
    vertices = np.asarray(mesh.vertices, dtype=np.float64).reshape(-1, 3)
    faces = np.asarray(mesh.faces, dtype=np.int64).reshape(-1, 3) + 1
    faces[:, 2] *= -1
    count = len(faces)
    lines = [f"{1 if count else 0} {len(vertices)} {count} {3 * count}"]
    if count:
        lines.append(f"1 {count}")
    lines += _rows(map(fmt, vertices.ravel().tolist()))
    lines += _rows(map(str, faces.ravel().tolist()))
    return "\n".join(lines) + "\n"


def _rows(values: Iterator[str]) -> list[str]:
    """Consecutive triples of ``values`` as lines."""
    return list(map(" ".join, zip(values, values, values, strict=False)))


def write(mesh: Mesh, path: str | os.PathLike[str]) -> None:
    write_text_atomic(path, dumps(mesh))
