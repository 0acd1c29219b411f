"""User sketch paths (formats.md 1.8), workspace points ``x y z``:

- ``.pathmap``: ``#####PathsFile#####``, ``NumPaths N``, then per path ``Type
  Mouse|CameraPath|Haptic``, ``Validity 0|1``, ``NumPoints n`` and n points;
- ``.userpath`` (what Vizmo prints for one path): ``Workspace Path``, ``1``, n, n points.
  It has no type or validity: it reads as a valid mouse path.

Both read into a :class:`~vizmo.model.SketchSet`, which remembers which kind it came from.
"""

from __future__ import annotations

import os
from pathlib import Path as FilePath

from vizmo.errors import FormatError
from vizmo.formats.numbers import fmt_all
from vizmo.formats.points import point_rows
from vizmo.formats.textio import read_text, write_text_atomic
from vizmo.formats.tokens import TokenStream
from vizmo.model import Sketch, SketchFormat, SketchInput, SketchSet
from vizmo.model.arrays import FloatArray

HEADER = "#####PathsFile#####"
_INPUTS = {kind.value.lower(): kind for kind in SketchInput}
_PATH_TOKENS = 6
"""The fewest tokens a pathmap path takes (its three keywords and values, no points)."""


def _points(stream: TokenStream) -> FloatArray:
    count = stream.count("the number of points", item_tokens=3)
    return point_rows(stream, count, "a point coordinate")


def _pathmap(stream: TokenStream) -> SketchSet:
    stream.keyword("NumPaths")
    paths = []
    for _ in range(stream.count("the number of paths", item_tokens=_PATH_TOKENS)):
        stream.keyword("Type")
        kind = _INPUTS[stream.keyword(*(k.value for k in SketchInput))]
        stream.keyword("Validity")
        valid = bool(stream.integer("a validity (0 or 1)", 0, 1))
        stream.keyword("NumPoints")
        paths.append(Sketch(input=kind, valid=valid, points=_points(stream)))
    return SketchSet(paths=paths, format=SketchFormat.PATHMAP)


def _userpath(stream: TokenStream) -> SketchSet:
    stream.keyword("Workspace")
    stream.keyword("Path")
    stream.integer("the path count 1", 1, 1)
    return SketchSet(paths=[Sketch(points=_points(stream))], format=SketchFormat.USERPATH)


def loads(text: str, file: str | None = None) -> SketchSet:
    """Either kind, told apart by the first token."""
    stream = TokenStream.from_text(text, file, directives=[HEADER])
    if stream.accept(HEADER):
        sketches = _pathmap(stream)
    elif stream.peek_keyword("Workspace"):
        sketches = _userpath(stream)
    else:
        raise stream.error("not a sketch file", f"{HEADER!r} or 'Workspace Path'")
    if not stream.at_end:
        raise stream.error("unexpected token after the last path", "end of file")
    return sketches


def read(path: str | os.PathLike[str]) -> SketchSet:
    name = os.fspath(path)
    try:
        return loads(read_text(name), file=name)
    except FormatError as error:
        raise error.located(name) from None


def dumps(sketches: SketchSet, kind: SketchFormat | None = None) -> str:
    """The paths as ``kind`` of file (default: the kind they were read from). A
    ``.userpath`` holds exactly one path, and keeps neither its type nor its validity."""
    kind = kind or sketches.format
    if kind is SketchFormat.USERPATH:
        if len(sketches.paths) != 1:
            raise ValueError(f"a .userpath holds one path, not {len(sketches.paths)}")
        points = sketches.paths[0].points
        lines = ["Workspace Path", "1", str(len(points))]
    else:
        lines = [HEADER, f"NumPaths {len(sketches.paths)}"]
    for sketch in sketches.paths:
        if kind is SketchFormat.PATHMAP:
            lines += [f"Type {sketch.input.value}", f"Validity {int(sketch.valid)}"]
            lines.append(f"NumPoints {len(sketch.points)}")
        lines += [fmt_all(point) for point in sketch.points]
    return "".join(line + "\n" for line in lines)


def format_for(path: str | os.PathLike[str]) -> SketchFormat | None:
    """The kind a file name asks for (``.userpath`` or ``.pathmap``), None for others."""
    suffix = FilePath(path).suffix.lower().lstrip(".")
    return SketchFormat(suffix) if suffix in set(SketchFormat) else None


def write(
    sketches: SketchSet, path: str | os.PathLike[str], kind: SketchFormat | None = None
) -> None:
    """Write as ``kind``, else as the file name's extension asks, else as read."""
    write_text_atomic(path, dumps(sketches, kind or format_for(path)))
