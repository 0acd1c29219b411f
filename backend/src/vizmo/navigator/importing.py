"""A real campus from map data: an OpenStreetMap XML extract (:mod:`vizmo.navigator.osm`) or
a GeoJSON FeatureCollection (:mod:`vizmo.navigator.geojson`), read into
:class:`~vizmo.navigator.mapdata.MapData`, becomes a :class:`~vizmo.navigator.campus.Campus`
by the tag rules of :mod:`vizmo.navigator.osmtags`. This module is the builder and the entry
points (:func:`load_campus`, :func:`read_map`).

- **Positions** are projected to metres around the centre of what the campus is made of (its
  ways and places; equirectangular).
- **Route graph:** ways with a ``highway`` tag of the classes in
  :data:`~vizmo.navigator.osmtags.HIGHWAYS` (not ``area=yes``) that some mode may use, split
  where they share a node with another such way, touch a building or parking outline, or pass
  an entrance or bus-stop node; those nodes and the ends are the junctions. Several bus lines
  on one way are joined with "/"; data without any bus route lets the bus on every road of
  :data:`~vizmo.navigator.osmtags.BUS_ROADS`.
- **Buildings:** closed ways (or multipolygons: their largest closed outer way) tagged
  ``building``; buildings without a name or an address are left out. Entered at an
  ``entrance`` node of the outline that is a walkable junction (``entrance=main`` first), else
  at the walkable junction nearest its entrance nodes (the main ones, if any), else nearest
  its outline. Its bikes are left at the walkable junction reached by a bike way that is
  nearest to where it is entered, within :data:`SNAP` metres (that one, when a bike way
  reaches it).
- **Parking:** ``amenity=parking`` areas (parking garages too) or nodes, at the nearest
  walkable junction on a car way, where the car may be left. **Bus stops:** nodes
  ``highway=bus_stop`` or ``public_transport=platform`` with ``bus=yes``, at the nearest
  walkable junction on a bus way, which gets the bus transfer and the stop's name; stops of
  one name at one junction are one place.
- **Dropped** (and counted): ways not connected to the largest walkable network, places with
  no fitting junction within :data:`SNAP` metres, unnamed buildings, outlines that make no
  polygon.
- **Numbers and ids:** junctions are numbered west to east, ways by their junctions, and a
  place's id is its name's slug (a name that repeats adds the source's key, ``way-12``), so
  the campus does not depend on the order of the file, and both forms of the same data give
  the same campus.

Bad input is a :class:`~vizmo.errors.FormatError` with the file and line.
"""

from __future__ import annotations

import itertools
import os
import re
from collections import Counter
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import shapely

from vizmo.errors import FormatError
from vizmo.formats.textio import reading
from vizmo.navigator import osmtags
from vizmo.navigator.campus import Campus, Junction, Mode, Place, PlaceKind, Point, Way
from vizmo.navigator.geojson import read_geojson
from vizmo.navigator.mapdata import FloatArray, IntArray, MapData, MapWay, Tags, project
from vizmo.navigator.osm import read_osm
from vizmo.navigator.osmtags import BUS_ROADS, HIGHWAYS, LINE_LENGTH, NAME_LENGTH

MAX_BYTES = 128 * 1024 * 1024
"""The largest file read: a campus extract is a few MB."""
TOO_LARGE = f"file too large (over {MAX_BYTES} bytes; a campus extract is a few MB)"
SNAP = 200.0
"""Metres a place may be from the junction it is entered at."""
MIN_AREA = 1.0
"""Square metres below which an outline is no footprint."""
KEY_LENGTH = 100
"""What the database keeps of a place id."""


@dataclass(frozen=True)
class Imported:
    campus: Campus
    dropped: dict[str, int]
    """How many ways, places, unnamed buildings and outlines were left out."""

    def summary(self) -> dict[str, Any]:
        return {
            "campus": self.campus.name,
            "places": len(self.campus.places),
            "ways": len(self.campus.ways),
            "junctions": len(self.campus.junctions),
            "dropped": self.dropped,
        }


def load_campus(path: str | os.PathLike[str], name: str | None = None) -> Imported:
    """The campus of an ``.osm`` or GeoJSON file, named ``name`` or after the file."""
    file = os.fspath(path)
    return build_campus(read_map(file), name or Path(file).name.split(".")[0] or "campus")


def read_map(path: str | os.PathLike[str]) -> MapData:
    """A map file's data (see :func:`parse_map`)."""
    file = os.fspath(path)
    return parse_map(_read_bytes(file), file)


def parse_map(data: bytes, file: str) -> MapData:
    """A map's data from the bytes of ``file`` (what errors name): OSM XML for ``.osm`` or
    ``.xml``, GeoJSON for ``.geojson`` or ``.json``, otherwise by its first character."""
    if len(data) > MAX_BYTES:
        raise FormatError(TOO_LARGE, file=file)
    suffix = Path(file).suffix.lower()
    if suffix == ".pbf":
        raise FormatError(
            "OSM PBF is not read: convert it to XML (osmium cat FILE.pbf -o FILE.osm)", file=file
        )
    first = data.lstrip(b"\xef\xbb\xbf \t\r\n")[:1]
    if suffix in (".osm", ".xml") or (suffix not in (".geojson", ".json") and first == b"<"):
        return read_osm(data, file)
    if suffix in (".geojson", ".json") or first == b"{":
        return read_geojson(data, file)
    raise FormatError(
        "neither OSM XML nor GeoJSON",
        file=file,
        line=1,
        expected="'<' or '{'",
        found=first.decode("latin-1"),
    )


def _read_bytes(file: str) -> bytes:
    """The file's bytes, refused beyond :data:`MAX_BYTES` (no more than that is read). Read a
    MiB at a time: ``read(n)`` takes n bytes of memory before it reads."""
    pieces = []
    left = MAX_BYTES + 1
    with reading(file), open(file, "rb") as handle:
        while left and (piece := handle.read(min(left, 1024**2))):
            pieces.append(piece)
            left -= len(piece)
    return b"".join(pieces)


@dataclass(frozen=True)
class _Segment:
    """A stretch of a highway way from junction node to junction node."""

    nodes: IntArray
    modes: tuple[Mode, ...]
    oneway: bool
    stairs: bool
    speed: float | None
    name: str | None
    line: str | None


def _order(segment: _Segment) -> tuple[Any, ...]:
    """What orders segments between the same junctions along the same bends."""
    s = segment
    return (s.name or "", s.line or "", s.modes, s.oneway, s.stairs, s.speed or 0.0)


@dataclass(frozen=True)
class _Area:
    """A building or parking outline: a closed ring of nodes."""

    key: str
    ring: IntArray
    tags: Tags


def _areas(data: MapData) -> tuple[list[_Area], int]:
    """The building and parking outlines, and how many multipolygons had no closed outer
    way."""

    def wanted(tags: Tags) -> bool:
        return osmtags.is_building(tags) or osmtags.is_parking(tags)

    areas = [_Area(w.key, w.nodes, w.tags) for w in data.ways if w.closed and wanted(w.tags)]
    by_key = {w.key: w for w in data.ways}
    unusable = 0
    for relation in data.relations:
        if relation.tags.get("type") != "multipolygon" or not wanted(relation.tags):
            continue
        outers = [
            by_key[key]
            for key, role in relation.members
            if role in ("outer", "") and key in by_key and by_key[key].closed
        ]
        if not outers:
            unusable += 1
            continue
        largest = max(outers, key=lambda w: abs(_shoelace(data, w.nodes)))
        areas.append(_Area(relation.key, largest.nodes, relation.tags))
    return areas, unusable


def _shoelace(data: MapData, ring: IntArray) -> float:
    lon, lat = data.lon[ring], data.lat[ring]
    return float(np.dot(lon[:-1], lat[1:]) - np.dot(lon[1:], lat[:-1])) / 2


def _roots(count: int, pairs: Iterable[tuple[int, int]]) -> IntArray:
    """Each item's component, named by its smallest member (union-find)."""
    parent = list(range(count))

    def find(item: int) -> int:
        while parent[item] != item:
            parent[item] = parent[parent[item]]
            item = parent[item]
        return item

    for a, b in pairs:
        ra, rb = find(a), find(b)
        if ra != rb:
            parent[max(ra, rb)] = min(ra, rb)
    return np.array([find(i) for i in range(count)], dtype=np.int64)


def _slug(text: str) -> str:
    words = re.findall(r"\w+", text.casefold())
    return "-".join(words)[:60].strip("-_") or "place"


def _footprint(xy: FloatArray) -> list[Point] | None:
    """An outline as a valid counter-clockwise polygon's corners (the largest part of one
    that crosses itself), or None when it encloses no area."""
    polygon: Any = shapely.Polygon(xy)
    if not polygon.is_valid:  # made valid, it may be polygons and lines in a collection
        pieces = shapely.get_parts(shapely.get_parts(shapely.make_valid(polygon)))
        parts = [p for p in pieces if p.geom_type == "Polygon"]
        if not parts:
            return None
        polygon = max(parts, key=lambda p: p.area)
    if polygon.area < MIN_AREA:
        return None
    ring = shapely.orient_polygons(polygon).exterior.coords
    return [(round(x, 3), round(y, 3)) for x, y in list(ring)[:-1]]


class _Builder:
    """One campus from one map's data: its outlines, stops and parking found, its highways
    cut into the route graph's ways, its positions projected, then the network kept and the
    places entered."""

    def __init__(self, data: MapData) -> None:
        self.data = data
        self.file = data.file
        self.highways = [w for w in data.ways if w.tags.get("highway") in HIGHWAYS]
        if not self.highways:
            raise self.error("no ways with a highway tag of a known class: nothing to route on")
        self.areas, unusable = _areas(data)
        self.dropped = {"ways": 0, "places": 0, "unnamed": 0, "footprints": unusable}
        nodes = data.nodes.items()
        self.stops = [i for i, n in nodes if osmtags.is_stop(n.tags)]
        self.lots = [i for i, n in nodes if osmtags.is_parking(n.tags)]
        entrances = [i for i, n in nodes if osmtags.is_entrance(n.tags)]
        outlines = [a.ring for a in self.areas]
        self.special = np.unique(
            np.concatenate([*outlines, self.stops, entrances, self.lots]).astype(np.int64)
        )
        """Nodes where a way is cut when it passes them: outlines, stops, entrances."""
        self.segments = self._segments()
        used = np.unique(np.concatenate([*(s.nodes for s in self.segments), self.special]))
        self.xy = project(data, used)
        """Every position in metres, around what the campus is made of: the ways it routes
        on and its places (not, say, the whole of a boundary that crosses the extract)."""

    def error(self, message: str, line: int = 1) -> FormatError:
        return FormatError(message, file=self.file, line=line)

    def _segments(self) -> list[_Segment]:
        """The highway ways cut at their junction nodes: nodes they share (with each other or
        themselves), their ends, and the special nodes on them. A way that no mode may use
        (not even the bus, off every route) is left out, and cuts no other."""
        lines = osmtags.bus_lines(self.data)
        bus_anywhere = not lines
        kept: list[tuple[MapWay, IntArray, list[Mode]]] = []
        for way in self.highways:
            tags = way.tags
            if tags.get("area") == "yes":
                continue
            modes = osmtags.modes(tags["highway"], tags)
            on_route = way.key in lines or (bus_anywhere and tags["highway"] in BUS_ROADS)
            usable = [m for m in Mode if m in modes and (m is not Mode.BUS or on_route)]
            repeated = np.zeros(len(way.nodes), dtype=bool)
            repeated[1:] = way.nodes[1:] == way.nodes[:-1]
            nodes = way.nodes[~repeated]  # a node twice in a row is once
            if usable and len(nodes) >= 2:
                kept.append((way, nodes, usable))
        if not any(Mode.WALK in usable for _, _, usable in kept):
            raise self.error("no way one may walk on: a campus needs footways or streets")
        used = np.concatenate([n for _, n, _ in kept])
        cut = np.bincount(used, minlength=len(self.data.lon)) > 1
        cut[self.special] = True
        for _, nodes, _ in kept:
            cut[nodes[[0, -1]]] = True
        out = []
        for way, nodes, usable in kept:
            tags, running = way.tags, sorted(lines.get(way.key, ()))
            oneway = osmtags.oneway(tags)
            ordered = nodes[::-1] if oneway < 0 else nodes
            at = np.flatnonzero(cut[ordered])
            speed, name = osmtags.speed(tags), osmtags.way_name(tags)
            line = "/".join(running)[:LINE_LENGTH] if Mode.BUS in usable and running else None
            for a, b in itertools.pairwise(at.tolist()):
                out.append(
                    _Segment(
                        ordered[a : b + 1],
                        tuple(usable),
                        oneway != 0,
                        tags["highway"] == "steps",
                        speed,
                        name,
                        line,
                    )
                )
        return out

    def build(self, name: str) -> Imported:
        network = self.network(self.segments)
        places = self.places(network)
        campus = Campus(
            name=name[:NAME_LENGTH],
            junctions=network.junctions(),
            ways=network.ways,
            places=sorted(places, key=lambda p: p.id),
        )
        return Imported(campus, self.dropped)

    def network(self, segments: list[_Segment]) -> _Network:
        """The junctions and ways of the largest walkable network and of all that is
        connected to it (the rest dropped), junctions numbered west to east so that the
        numbers do not depend on the order of the file."""
        ends = np.array([(s.nodes[0], s.nodes[-1]) for s in segments], dtype=np.int64)
        nodes = np.unique(ends)
        nodes = nodes[np.lexsort((self.xy[nodes, 1], self.xy[nodes, 0]))]
        number = {int(n): i for i, n in enumerate(nodes)}
        pairs = [(number[int(a)], number[int(b)]) for a, b in ends]
        walking = [p for p, s in zip(pairs, segments, strict=True) if Mode.WALK in s.modes]
        walk_roots = _roots(len(nodes), walking)
        on_foot = np.zeros(len(nodes), dtype=bool)
        on_foot[[i for pair in walking for i in pair]] = True
        biggest = int(np.argmax(np.bincount(walk_roots[on_foot], minlength=len(nodes))))
        roots = _roots(len(nodes), pairs)
        keep = roots == roots[biggest]
        ids = np.cumsum(keep) - 1
        kept = []
        for (a, b), segment in zip(pairs, segments, strict=True):
            if keep[a]:
                bends = [(float(x), float(y)) for x, y in self.xy[segment.nodes[1:-1]]]
                kept.append((int(ids[a]), int(ids[b]), bends, segment))
        self.dropped["ways"] = len(segments) - len(kept)
        kept.sort(key=lambda w: (w[0], w[1], w[2], _order(w[3])))
        ways = [
            Way(
                id=i,
                source=a,
                target=b,
                points=bends,
                name=s.name,
                modes=list(s.modes),
                oneway=s.oneway,
                stairs=s.stairs,
                speed=s.speed,
                line=s.line,
            )
            for i, (a, b, bends, s) in enumerate(kept)
        ]
        return _Network(
            nodes[keep], self.xy[nodes[keep]], (on_foot & (walk_roots == biggest))[keep], ways
        )

    def places(self, network: _Network) -> list[Place]:
        data, xy = self.data, self.xy
        drafts: list[_Draft] = []
        for area in self.areas:
            footprint = _footprint(xy[area.ring[:-1]])
            if footprint is None:
                self.dropped["footprints"] += 1
                continue
            tags, outline = area.tags, shapely.Polygon(footprint)
            height = osmtags.height(tags) if osmtags.is_building(tags) else 0.0
            if osmtags.is_parking(tags):  # a lot, or a parking garage
                lot = osmtags.name(tags) or "Parking"
                drafts.append(
                    _Draft(PlaceKind.PARKING, lot, area.key, tags, (outline,), footprint, height)
                )
                continue
            name = osmtags.name(tags) or osmtags.address(tags)
            if name is None:
                self.dropped["unnamed"] += 1
                continue
            entrance, doors = self._entrance(network, area.ring)
            drafts.append(
                _Draft(
                    PlaceKind.BUILDING,
                    name,
                    area.key,
                    tags,
                    () if entrance is not None else (*doors, outline),
                    footprint,
                    height,
                    entrance,
                )
            )
        for kind, indices, unnamed in (
            (PlaceKind.PARKING, self.lots, "Parking"),
            (PlaceKind.BUS_STOP, self.stops, "Bus stop"),
        ):
            for index in indices:
                node = data.nodes[index]
                name = osmtags.name(node.tags) or unnamed
                point = shapely.Point(xy[index])
                drafts.append(_Draft(kind, name, node.key, node.tags, (point,)))
        drafts.sort(key=lambda d: (d.name, d.key))  # so that the order of the file matters not
        return self._placed(network, drafts)

    def _entrance(self, network: _Network, ring: IntArray) -> tuple[int | None, list[Any]]:
        """Where a building is entered: the junction of an entrance node on its outline
        (``main`` first); else its entrances (its main ones, when it has some) to enter it
        at the junction nearest them."""
        doors = []
        for index in ring[:-1].tolist():
            node = self.data.nodes.get(index)
            if node is not None and osmtags.is_entrance(node.tags):
                doors.append((node.tags["entrance"] != "main", index))
        joined = [
            (other, network.number[index])
            for other, index in doors
            if index in network.number and network.walkable[network.number[index]]
        ]
        if joined:
            return min(joined)[1], []
        if not doors:
            return None, []
        rank = min(other for other, _ in doors)
        points = shapely.multipoints(self.xy[[i for other, i in doors if other == rank]])
        return None, [points]

    def _placed(self, network: _Network, drafts: list[_Draft]) -> list[Place]:
        """The drafts entered at their junctions (which get the transfers and names of
        their places), with ids; the drafts without a junction near enough dropped."""
        placed: list[tuple[_Draft, int]] = []
        stops: set[tuple[str, int]] = set()
        nearest = network.nearest([(ENTERED_BY[d.kind], d.geometries) for d in drafts])
        for draft, near in zip(drafts, nearest, strict=True):
            junction = near if draft.entrance is None else draft.entrance
            if junction is None:
                self.dropped["places"] += 1
            elif draft.kind is not PlaceKind.BUS_STOP:
                placed.append((draft, junction))
            elif (draft.name, junction) not in stops:  # a stop's two sides, or two of its nodes
                stops.add((draft.name, junction))
                placed.append((draft, junction))
        for kind, label in (
            (PlaceKind.BUS_STOP, "{}"),
            (PlaceKind.PARKING, "{}"),
            (PlaceKind.BUILDING, "{} entrance"),
        ):
            for draft, junction in placed:
                if draft.kind is kind:
                    if kind in TRANSFER:
                        network.transfers[junction].add(TRANSFER[kind])
                    network.names.setdefault(junction, label.format(draft.name)[:NAME_LENGTH])
        buildings = [(d, j) for d, j in placed if d.kind is PlaceKind.BUILDING]
        doors = [(Mode.BIKE, [shapely.Point(network.xy[j])]) for _, j in buildings]
        for (draft, _), rack in zip(buildings, network.nearest(doors), strict=True):
            if rack is not None:
                network.transfers[rack].add(Mode.BIKE)
                network.names.setdefault(rack, f"{draft.name} bike parking"[:NAME_LENGTH])
        ids = _place_ids([d for d, _ in placed])
        return [
            Place(
                id=id,
                name=d.name,
                aliases=osmtags.aliases(d.tags, d.name),
                kind=d.kind,
                junction=junction,
                footprint=d.footprint,
                height=d.height,
            )
            for id, (d, junction) in zip(ids, placed, strict=True)
        ]


TRANSFER = {PlaceKind.PARKING: Mode.CAR, PlaceKind.BUS_STOP: Mode.BUS}
"""What may be left or boarded where a place is entered: the car at a parking lot, the bus at
a stop. A building's bikes (as on the demo campus) are left at the walkable junction nearest
its entrance that a bike way reaches, within :data:`SNAP` metres: its entrance, when one
does."""
ENTERED_BY = {
    PlaceKind.BUILDING: Mode.WALK,
    PlaceKind.PARKING: Mode.CAR,
    PlaceKind.BUS_STOP: Mode.BUS,
}
"""A place is entered at a walkable junction on a way of this mode."""


def _place_ids(drafts: Sequence[_Draft]) -> list[str]:
    """Ids from the names; a name that repeats gets the source's key too (so that the ids do
    not depend on the order of the file), and a number if even that repeats."""
    slugs = [_slug(d.name) for d in drafts]
    counts = Counter(slugs)
    ids = [
        f"{slug}-{_slug(d.key)[:30]}" if counts[slug] > 1 else slug
        for slug, d in zip(slugs, drafts, strict=True)
    ]
    seen: set[str] = set()
    last: dict[str, int] = {}
    """The number an id last had, so that many of one id take linear time."""
    out = []
    for id in ids:
        unique, n = id, last.get(id, 1)
        while unique in seen:
            n += 1
            unique = f"{id}-{n}"
        seen.add(unique)
        last[id] = n
        out.append(unique[:KEY_LENGTH])
    return out


@dataclass(frozen=True)
class _Draft:
    """A place before it has its junction and id."""

    kind: PlaceKind
    name: str
    key: str
    tags: Tags
    geometries: Sequence[Any]
    """What, in metres, it is entered at the junction nearest to: the first of these that
    has one near enough (its entrances, then its outline; a point)."""
    footprint: list[Point] = field(default_factory=list)
    height: float = 0.0
    entrance: int | None = None
    """The junction of its entrance node, when it has one."""


@dataclass
class _Network:
    nodes: IntArray
    """The position index of each junction."""
    xy: FloatArray
    walkable: npt.NDArray[np.bool_]
    """The junctions of the largest walkable network, where places may be entered."""
    ways: list[Way]
    number: dict[int, int] = field(init=False)
    """Junction by position index."""
    transfers: dict[int, set[Mode]] = field(init=False)
    names: dict[int, str] = field(init=False)

    def __post_init__(self) -> None:
        self.number = {int(n): i for i, n in enumerate(self.nodes)}
        self.transfers = {i: set() for i in range(len(self.nodes))}
        self.names = {}

    def entered_by(self, mode: Mode) -> npt.NDArray[np.bool_]:
        """The walkable junctions at an end of a way that ``mode`` travels."""
        mask = np.zeros(len(self.nodes), dtype=bool)
        mask[[e for w in self.ways if mode in w.modes for e in (w.source, w.target)]] = True
        return mask & self.walkable

    def nearest(self, wanted: Sequence[tuple[Mode, Sequence[Any]]]) -> list[int | None]:
        """For each (mode, geometries): of the junctions :meth:`entered_by` that mode, the
        one nearest the first of the geometries that has one within :data:`SNAP` metres
        (ties to the lower number); None when none has."""
        out: list[int | None] = [None] * len(wanted)
        for mode in dict.fromkeys(m for m, _ in wanted):
            candidates = np.flatnonzero(self.entered_by(mode))
            if not len(candidates):
                continue
            tree = shapely.STRtree(shapely.points(self.xy[candidates]))
            for tier in itertools.count():
                which = [
                    i
                    for i, (m, geometries) in enumerate(wanted)
                    if m is mode and out[i] is None and tier < len(geometries)
                ]
                if not which:
                    break
                (inputs, found), distances = tree.query_nearest(
                    [wanted[i][1][tier] for i in which],
                    max_distance=SNAP,
                    return_distance=True,
                    all_matches=True,
                )
                best: dict[int, tuple[float, int]] = {}
                for i, j, distance in zip(
                    inputs.tolist(), found.tolist(), distances.tolist(), strict=True
                ):
                    choice = (distance, int(candidates[j]))
                    best[i] = min(best.get(i, choice), choice)
                for i, (_, junction) in best.items():
                    out[which[i]] = junction
        return out

    def junctions(self) -> list[Junction]:
        return [
            Junction(
                id=i,
                x=float(x),
                y=float(y),
                transfers=[m for m in Mode if m in self.transfers[i]],
                name=self.names.get(i),
            )
            for i, (x, y) in enumerate(self.xy.tolist())
        ]


def build_campus(data: MapData, name: str) -> Imported:
    """The campus of map data: its route graph, buildings, parking and bus stops."""
    return _Builder(data).build(name)
