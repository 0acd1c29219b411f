"""Region files (``.regions``, formats.md 1.8): a ``#####RegionFile#####`` header, then one
region per line, ``type shape values``.

- type: 0 attract, 1 avoid, 2 non-commit;
- ``BOX minx miny minz maxx maxy maxz`` | ``BOX2D minx miny maxx maxy`` |
  ``SPHERE cx cy cz r`` | ``SPHERE2D cx cy cz r`` (2D spheres keep their z).

Values are workspace coordinates (no unit conversion). Boxes need min <= max and spheres a
radius >= 0. As everywhere, line breaks carry no meaning: the shape says how many numbers
follow. ``.vd`` replays use the same region syntax (:func:`parse_region`).
"""

from __future__ import annotations

import os

from vizmo.errors import FormatError
from vizmo.formats.numbers import fmt
from vizmo.formats.textio import read_text, write_text_atomic
from vizmo.formats.tokens import TokenStream
from vizmo.model import Region, RegionSet, RegionShape, RegionType
from vizmo.model.regions import REGION_VALUE_COUNTS, region_problem

HEADER = "#####RegionFile#####"
_SHAPES = {shape.value.lower(): shape for shape in RegionShape}


def parse_region(stream: TokenStream) -> Region:
    """One ``type shape values`` region from the stream."""
    type_token = stream.peek()
    kind = RegionType(stream.integer("a region type (0 attract, 1 avoid, 2 non-commit)", 0, 2))
    shape = _SHAPES[stream.keyword(*(s.value for s in RegionShape))]
    values = tuple(stream.numbers(REGION_VALUE_COUNTS[shape], f"a {shape.value} value"))
    problem = region_problem(shape, values)
    if problem is not None:
        raise stream.error(problem, "min <= max and radius >= 0", type_token)
    return Region(type=kind, shape=shape, values=values)


def format_region(region: Region) -> str:
    return " ".join([str(int(region.type)), region.shape.value, *map(fmt, region.values)])


def loads(text: str, file: str | None = None) -> RegionSet:
    stream = TokenStream.from_text(text, file, directives=[HEADER])
    if stream.peek_text() != HEADER.upper():
        raise stream.error("not a region file", repr(HEADER))
    stream.next()
    regions = []
    while not stream.at_end:
        regions.append(parse_region(stream))
    return RegionSet(regions=regions)


def read(path: str | os.PathLike[str]) -> RegionSet:
    name = os.fspath(path)
    try:
        return loads(read_text(name), file=name)
    except FormatError as error:
        raise error.located(name) from None


def dumps(regions: RegionSet) -> str:
    return "".join(line + "\n" for line in [HEADER, *map(format_region, regions.regions)])


def write(regions: RegionSet, path: str | os.PathLike[str]) -> None:
    write_text_atomic(path, dumps(regions))
