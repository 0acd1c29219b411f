"""The reader of GeoJSON (RFC 7946): a FeatureCollection in lon/lat whose properties are
OpenStreetMap tags, as osmtogeojson writes it, becomes :class:`~vizmo.navigator.mapdata.MapData`.

LineString and MultiLineString are ways, Polygon (its outer ring) a closed way, MultiPolygon a
multipolygon relation, Point a tagged node; other geometries are skipped. GeoJSON has no
nodes, so positions with equal coordinates are one node: lines that share a vertex meet there,
and a Point on a line's vertex (an entrance, a stop) is that node. osmtogeojson's
``@relations`` become relations. Bad input is a :class:`~vizmo.errors.FormatError` with the
file and the line of its feature.
"""

from __future__ import annotations

import json
import re
import sys
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from vizmo.errors import FormatError
from vizmo.formats.textio import decode
from vizmo.navigator.mapdata import (
    MAX_NODES,
    FloatArray,
    IntArray,
    MapData,
    MapNode,
    MapRelation,
    MapWay,
    Tags,
    check_positions,
)

_FEATURE = re.compile(rb'"type"\s*:\s*"Feature"')


def _json_tags(properties: dict[str, Any]) -> Tags:
    """Properties as OSM tags: text, numbers and booleans (yes/no); osmtogeojson's ``@``
    keys and nested values are no tags."""
    tags: Tags = {}
    for key, value in properties.items():
        if key.startswith("@") or value is None:
            continue
        if isinstance(value, bool):
            tags[key] = "yes" if value else "no"
        elif isinstance(value, int):
            tags[key] = str(value)
        elif isinstance(value, float):
            tags[key] = str(int(value)) if value.is_integer() else repr(value)
        elif isinstance(value, str):
            tags[key] = value
    return tags


@dataclass
class _GeoJsonReader:
    file: str
    lines: IntArray | None
    """Each feature's line, when the features could be found in the text."""
    positions: list[FloatArray] = field(default_factory=list)
    owners: list[int] = field(default_factory=list)
    """The feature of each array in ``positions``."""
    points: list[tuple[int, MapNode]] = field(default_factory=list)
    """(position index, node) of Point features."""
    ways: list[tuple[str, int, int, Tags]] = field(default_factory=list)
    """(key, first position index, count, tags)."""
    relations: dict[str, tuple[Tags, list[tuple[str, str]]]] = field(default_factory=dict)
    count: int = 0

    def line(self, feature: int) -> int:
        return 1 if self.lines is None else int(self.lines[feature])

    def error(self, feature: int, message: str) -> FormatError:
        return FormatError(f"feature {feature}: {message}", file=self.file, line=self.line(feature))

    def _array(self, feature: int, coordinates: Any, least: int) -> FloatArray:
        """A list of positions as an (n, 2) array of lon, lat (altitudes dropped)."""
        try:
            array = np.asarray(coordinates)
        except ValueError:
            raise self.error(feature, "positions of unequal length") from None
        if array.ndim != 2 or array.shape[1] not in (2, 3) or array.dtype.kind not in "iuf":
            raise self.error(feature, "expected positions [longitude, latitude]")
        if len(array) < least:
            raise self.error(feature, f"expected at least {least} positions, found {len(array)}")
        self.count += len(array)
        if self.count > MAX_NODES:
            raise self.error(feature, f"more than {MAX_NODES} positions: cut the data smaller")
        lonlat = array[:, :2].astype(np.float64)
        self.positions.append(lonlat)
        self.owners.append(feature)
        return lonlat

    def _line(self, feature: int, key: str, coordinates: Any, tags: Tags) -> None:
        start = self.count
        self._array(feature, coordinates, 2)
        self.ways.append((key, start, self.count - start, tags))

    def _ring(self, feature: int, key: str, rings: Any, tags: Tags) -> None:
        """A polygon's outer ring as a closed way (holes make no footprint)."""
        if not isinstance(rings, list) or not rings:
            raise self.error(feature, "a polygon needs rings")
        start = self.count
        ring = self._array(feature, rings[0], 4)
        if not np.array_equal(ring[0], ring[-1]):
            raise self.error(feature, "a polygon's ring must end where it starts")
        self.ways.append((key, start, self.count - start, tags))

    def take(self, feature: int, item: Any) -> None:
        if not isinstance(item, dict) or item.get("type") != "Feature":
            raise self.error(feature, 'expected an object of "type": "Feature"')
        properties = item.get("properties") or {}
        if not isinstance(properties, dict):
            raise self.error(feature, "properties must be an object")
        if "geometry" not in item:
            raise self.error(feature, "a feature needs a geometry (or null)")
        geometry = item["geometry"]
        if geometry is None:
            return
        if not isinstance(geometry, dict) or "coordinates" not in geometry:
            raise self.error(feature, "a geometry needs a type and coordinates")
        found = item.get("id", properties.get("@id"))
        key = str(found) if isinstance(found, str | int) else f"feature/{feature}"
        tags = _json_tags(properties)
        kind, coordinates = geometry.get("type"), geometry["coordinates"]
        keys = [key]  # what osmtogeojson's @relations put in their relations: every part
        if kind == "Point":
            start = self.count
            self._array(feature, [coordinates], 1)
            self.points.append((start, MapNode(key, tags)))
        elif kind == "LineString":
            self._line(feature, key, coordinates, tags)
        elif kind == "MultiLineString" and isinstance(coordinates, list):
            keys = [f"{key}#{part}" if part else key for part in range(len(coordinates))]
            for part_key, line in zip(keys, coordinates, strict=True):
                self._line(feature, part_key, line, tags)
        elif kind == "Polygon":
            self._ring(feature, key, coordinates, tags)
        elif kind == "MultiPolygon" and isinstance(coordinates, list):
            members = []
            for part, rings in enumerate(coordinates):
                self._ring(feature, f"{key}#{part}", rings, {})
                members.append((f"{key}#{part}", "outer"))
            self.relations[key] = ({**tags, "type": "multipolygon"}, members)
        elif kind in ("MultiLineString", "MultiPolygon"):
            raise self.error(feature, f"a {kind} needs a list of parts")
        for member in keys:
            self._memberships(member, properties.get("@relations"))

    def _memberships(self, key: str, relations: Any) -> None:
        """osmtogeojson's ``@relations``: the relations (with their tags) a way is in."""
        if not isinstance(relations, list):
            return
        for entry in relations:
            if isinstance(entry, dict) and isinstance(entry.get("rel"), int | str):
                reltags = entry.get("reltags")
                tags = _json_tags(reltags) if isinstance(reltags, dict) else {}
                role = entry.get("role")
                held = self.relations.setdefault(f"relation/{entry['rel']}", (tags, []))
                held[1].append((key, role if isinstance(role, str) else ""))

    def finish(self) -> MapData:
        if not self.positions:
            lonlat = np.zeros((0, 2))
            owner = np.zeros(0, dtype=np.int64)
        else:
            lonlat = np.concatenate(self.positions)
            owner = np.repeat(self.owners, [len(p) for p in self.positions])

        def where(at: int) -> tuple[int, str]:
            return self.line(int(owner[at])), f"feature {owner[at]}"

        check_positions(self.file, lonlat[:, 0], lonlat[:, 1], where)
        unique, first, inverse = np.unique(lonlat, axis=0, return_index=True, return_inverse=True)
        inverse = inverse.reshape(-1).astype(np.int64)
        lines = (
            np.ones(len(first), dtype=np.int64) if self.lines is None else self.lines[owner[first]]
        )
        nodes: dict[int, MapNode] = {}
        for at, node in self.points:
            index = int(inverse[at])
            held = nodes.get(index)
            nodes[index] = node if held is None else MapNode(held.key, {**held.tags, **node.tags})
        ways = [MapWay(key, inverse[start : start + n], tags) for key, start, n, tags in self.ways]
        relations = [
            MapRelation(key, tags, tuple(members))
            for key, (tags, members) in self.relations.items()
        ]
        return MapData(
            self.file, unique[:, 0].copy(), unique[:, 1].copy(), lines, nodes, ways, relations
        )


def _feature_lines(data: bytes, count: int) -> IntArray | None:
    """The line of each feature's ``"type": "Feature"``, when there is one per feature."""
    starts = np.array([m.start() for m in _FEATURE.finditer(data)], dtype=np.int64)
    if len(starts) != count:
        return None
    newlines = np.flatnonzero(np.frombuffer(data, dtype=np.uint8) == ord("\n"))
    return np.searchsorted(newlines, starts).astype(np.int64) + 1


def read_geojson(data: bytes, file: str) -> MapData:
    """An RFC 7946 FeatureCollection's data (lon/lat; positions with the same coordinates
    are one node, so lines that share a vertex meet there)."""
    text = decode(data, file).removeprefix("\ufeff")  # a byte order mark, as Windows writes
    try:
        document = json.loads(text)
    except json.JSONDecodeError as error:
        raise FormatError(
            f"bad JSON: {error.msg}", file=file, line=error.lineno, column=error.colno
        ) from None
    except RecursionError:
        raise FormatError("JSON nested too deeply", file=file, line=1) from None
    except ValueError:  # an integer longer than Python converts
        digits = sys.get_int_max_str_digits()
        long = re.search(f"[0-9]{{{digits + 1},}}", text)
        raise FormatError(
            f"bad JSON: a number of more than {digits} digits",
            file=file,
            line=text.count("\n", 0, long.start()) + 1 if long else 1,
        ) from None
    if not isinstance(document, dict) or document.get("type") != "FeatureCollection":
        raise FormatError(
            "not a GeoJSON FeatureCollection",
            file=file,
            line=1,
            expected='{"type": "FeatureCollection", "features": [...]}',
        )
    crs = json.dumps(document.get("crs") or "CRS84")
    if "CRS84" not in crs and "4326" not in crs:
        raise FormatError(
            "coordinates must be WGS 84 longitude, latitude (RFC 7946)",
            file=file,
            line=1,
            found=crs,
        )
    features = document.get("features")
    if not isinstance(features, list):
        raise FormatError('a FeatureCollection needs a "features" list', file=file, line=1)
    if len(features) > MAX_NODES:
        raise FormatError(
            f"more than {MAX_NODES} features: cut the data smaller", file=file, line=1
        )
    reader = _GeoJsonReader(file, _feature_lines(data, len(features)))
    for index, item in enumerate(features):
        reader.take(index, item)
    return reader.finish()
