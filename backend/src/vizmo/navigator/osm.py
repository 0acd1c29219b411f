"""The reader of OpenStreetMap XML (``.osm``, as JOSM saves it and ``osmium`` or Overpass
write it): its ``<node>``, ``<way>`` and ``<relation>`` elements become
:class:`~vizmo.navigator.mapdata.MapData`.

The file is parsed as it streams, each element of ``<osm>`` dropped once read (whatever it
is), so that a large extract takes little memory; numbers are parsed by numpy, all at once.
Ways must be complete (every node they name in the file), and ids must not repeat. The file
is read as UTF-8, as OpenStreetMap XML is, and a DOCTYPE or entity declaration is refused
outright, so no entity is ever expanded. Elements JOSM saves as deleted are skipped. Bad input
is a :class:`~vizmo.errors.FormatError` with the file and line.
"""

from __future__ import annotations

import io
import re
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt
from lxml import etree

from vizmo.errors import FormatError
from vizmo.navigator.mapdata import (
    MAX_NODES,
    MapData,
    MapNode,
    MapRelation,
    MapWay,
    Tags,
    check_positions,
)

MAX_WAYS = 500_000
MAX_RELATIONS = 50_000
MAX_WAY_NODES = 2000
"""OpenStreetMap's own limit on the nodes of one way."""
MAX_MEMBERS = 32_000
"""OpenStreetMap's own limit on the members of one relation."""
MAX_CHILDREN = 50_000
"""The most elements one element of ``<osm>`` may hold: its nodes, members and tags."""
_INTEGER = re.compile(r"-?\d{1,19}")


def _numbers(
    texts: list[str], kind: type[np.int64] | type[np.float64], what: str, line: Callable[[int], int]
) -> npt.NDArray[Any]:
    """Number texts as an array at numpy's speed; the first bad one an error at its line."""
    try:
        return np.array(texts, dtype=kind)
    except (ValueError, OverflowError):
        for at, text in enumerate(texts):
            try:
                np.array([text], dtype=kind)
            except (ValueError, OverflowError):
                raise FormatError(
                    f"bad {what}", line=line(at), expected="a number", found=text
                ) from None
        raise


@dataclass
class _OsmReader:
    """The ``<node>``, ``<way>`` and ``<relation>`` elements of an .osm file, as they end
    (those JOSM saves as deleted skipped)."""

    file: str
    ids: list[str] = field(default_factory=list)
    lats: list[str] = field(default_factory=list)
    lons: list[str] = field(default_factory=list)
    lines: list[int] = field(default_factory=list)
    tagged: dict[int, MapNode] = field(default_factory=dict)
    refs: list[str] = field(default_factory=list)
    ways: list[tuple[str, int, Tags, int]] = field(default_factory=list)
    """(key, number of refs, tags, line)."""
    way_lines: dict[str, int] = field(default_factory=dict)
    relations: list[MapRelation] = field(default_factory=list)

    def error(self, message: str, line: int, found: str | None = None) -> FormatError:
        return FormatError(message, file=self.file, line=line, found=found)

    def _tags(self, element: Any) -> Tags:
        tags: Tags = {}
        for tag in element.iterchildren("tag"):
            key, value = tag.get("k"), tag.get("v")
            if key is None or value is None:
                raise self.error("a <tag> needs k and v", tag.sourceline)
            tags[key] = value
        return tags

    def _id(self, element: Any, what: str) -> str:
        found = element.get("id")
        if found is None or not _INTEGER.fullmatch(found):
            raise self.error(f"a <{what}> needs an integer id", element.sourceline, found)
        return str(found)

    def take(self, element: Any) -> None:
        """Read an element of ``<osm>``: a node, way or relation (others are no map data)."""
        if element.get("action") == "delete" or element.get("visible") == "false":
            return
        kind, line = element.tag, element.sourceline
        if kind == "node":
            self._node(element, line)
        elif kind == "way":
            self._way(element, line)
        elif kind == "relation":
            self._relation(element, line)

    def _node(self, element: Any, line: int) -> None:
        if len(self.ids) >= MAX_NODES:
            raise self.error(f"more than {MAX_NODES} nodes: cut the extract smaller", line)
        node_id = self._id(element, "node")
        lat, lon = element.get("lat"), element.get("lon")
        if lat is None or lon is None:
            raise self.error("a <node> needs lat and lon", line)
        if len(element):
            tags = self._tags(element)
            if tags:
                self.tagged[len(self.ids)] = MapNode(f"node/{node_id}", tags)
        self.ids.append(node_id)
        self.lats.append(lat)
        self.lons.append(lon)
        self.lines.append(line)

    def _way(self, element: Any, line: int) -> None:
        if len(self.ways) >= MAX_WAYS:
            raise self.error(f"more than {MAX_WAYS} ways: cut the extract smaller", line)
        way_id = self._id(element, "way")
        key = f"way/{way_id}"
        if key in self.way_lines:
            raise self.error(f"way {way_id} again (first on line {self.way_lines[key]})", line)
        self.way_lines[key] = line
        refs = [nd.get("ref") for nd in element.iterchildren("nd")]
        if len(refs) > MAX_WAY_NODES:
            raise self.error(f"way {way_id} has {len(refs)} nodes (at most {MAX_WAY_NODES})", line)
        if None in refs:
            raise self.error(f"way {way_id}: an <nd> needs a ref", line)
        self.refs += refs
        self.ways.append((key, len(refs), self._tags(element), line))

    def _relation(self, element: Any, line: int) -> None:
        if len(self.relations) >= MAX_RELATIONS:
            raise self.error(f"more than {MAX_RELATIONS} relations: cut the extract smaller", line)
        relation_id = self._id(element, "relation")
        members = [
            (f"way/{m.get('ref')}", m.get("role") or "")
            for m in element.iterchildren("member")
            if m.get("type") == "way"
        ]
        if len(members) > MAX_MEMBERS:
            raise self.error(f"relation {relation_id} has more than {MAX_MEMBERS} members", line)
        self.relations.append(
            MapRelation(f"relation/{relation_id}", self._tags(element), tuple(members))
        )

    def finish(self) -> MapData:
        lines = np.array(self.lines, dtype=np.int64)
        ids = _numbers(self.ids, np.int64, "node id", lambda at: self.lines[at])
        lat = _numbers(self.lats, np.float64, "latitude", lambda at: self.lines[at])
        lon = _numbers(self.lons, np.float64, "longitude", lambda at: self.lines[at])
        check_positions(self.file, lon, lat, lambda at: (self.lines[at], f"node {self.ids[at]}"))
        order = np.argsort(ids, kind="stable")
        ordered = ids[order]
        twice = np.flatnonzero(ordered[1:] == ordered[:-1])
        if len(twice):
            first, second = order[twice[0]], order[twice[0] + 1]
            raise self.error(
                f"node {ids[second]} again (first on line {self.lines[first]})", self.lines[second]
            )
        counts = np.array([count for _, count, _, _ in self.ways], dtype=np.int64)
        way_of = np.repeat(np.arange(len(self.ways)), counts)
        refs = _numbers(self.refs, np.int64, "node ref", lambda at: self.ways[way_of[at]][3])
        found = np.clip(np.searchsorted(ordered, refs), 0, max(len(ordered) - 1, 0))
        missing = np.flatnonzero(ordered[found] != refs) if len(ordered) else np.arange(len(refs))
        if len(missing):
            key, _, _, line = self.ways[way_of[missing[0]]]
            raise self.error(
                f"{key} names node {refs[missing[0]]}, which is not in the file (extract with "
                "complete ways: osmium extract -s complete_ways, or Overpass (._;>;))",
                line,
            )
        nodes = np.split(order[found], np.cumsum(counts)[:-1]) if len(self.ways) else []
        ways = [
            MapWay(key, indices.astype(np.int64), tags)
            for (key, _, tags, _), indices in zip(self.ways, nodes, strict=True)
        ]
        return MapData(self.file, lon, lat, lines, self.tagged, ways, self.relations)


def _elements(events: Iterable[tuple[str, Any]], file: str) -> Iterator[Any]:
    """The elements of the root element, each once it has ended; then it is dropped, and so
    are those before it, so that no more than one stays in memory. None may hold more than
    :data:`MAX_CHILDREN` elements."""
    depth = held = 0
    top: Any = None
    for event, element in events:
        if event == "start":
            depth += 1
            if depth == 2:
                top, held = element, 0
            elif depth > 2:
                held += 1
                if held > MAX_CHILDREN:
                    raise FormatError(
                        f"more than {MAX_CHILDREN} elements in one <{top.tag}>",
                        file=file,
                        line=top.sourceline,
                    )
            continue
        depth -= 1
        if depth == 1:
            yield element
            element.clear()
            parent = element.getparent()
            while element.getprevious() is not None:
                del parent[0]


def read_osm(data: bytes, file: str) -> MapData:
    """An OSM XML document's data."""
    nul = data.find(b"\0")
    if nul >= 0:  # UTF-16 or UTF-32, where a DOCTYPE would not be seen below
        raise FormatError(
            "not UTF-8 (a NUL byte): OpenStreetMap XML is UTF-8",
            file=file,
            line=data.count(b"\n", 0, nul) + 1,
        )
    for marker in (b"<!DOCTYPE", b"<!ENTITY"):
        at = data.find(marker)
        if at >= 0:
            raise FormatError(
                "DTDs and entities are not allowed",
                file=file,
                line=data.count(b"\n", 0, at) + 1,
                expected="XML without a DOCTYPE",
                found=marker.decode(),
            )
    reader = _OsmReader(file)
    events = etree.iterparse(
        io.BytesIO(data),
        events=("start", "end"),
        encoding="utf-8",  # whatever the file declares: what was searched is what is parsed
        remove_comments=True,
        remove_pis=True,
        resolve_entities=False,
        no_network=True,
        load_dtd=False,
        huge_tree=False,
    )
    try:
        for element in _elements(events, file):
            reader.take(element)
    except etree.XMLSyntaxError as error:
        line = error.position[0] if error.position else 1
        raise FormatError(f"bad XML: {error.msg}", file=file, line=max(line, 1)) from None
    root = events.root
    if root is None or root.tag != "osm":
        found = "nothing" if root is None else f"<{root.tag}>"
        line = 1 if root is None else root.sourceline
        raise FormatError("not an OSM file", file=file, line=line, expected="<osm>", found=found)
    try:
        return reader.finish()
    except FormatError as error:
        raise error.located(file) from None
