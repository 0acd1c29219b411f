"""Map data in the neutral form that the readers of :mod:`vizmo.navigator.osm` and
:mod:`vizmo.navigator.geojson` give and :mod:`vizmo.navigator.importing` builds a campus from:
positions in lon/lat, the tagged nodes among them, ways as lists of positions with their tags,
and relations naming their member ways.

One form for both file formats means that the tag rules and the builder are written once, and
that both forms of the same data give the same campus. The checks and the projection to
metres that both need are here too.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from vizmo.errors import FormatError

IntArray = npt.NDArray[np.int64]
FloatArray = npt.NDArray[np.float64]
Tags = dict[str, str]

MAX_NODES = 2_000_000
"""The most positions (or GeoJSON features) read: a campus has far fewer."""
MAX_SPAN = 50_000.0
"""Metres the data may span in x or y: more is no campus (and the projection would bend)."""
EARTH_RADIUS = 6_371_008.8


@dataclass(frozen=True)
class MapNode:
    """A node with tags (untagged nodes are positions only)."""

    key: str
    tags: Tags


@dataclass(frozen=True)
class MapWay:
    key: str
    """What the source calls it (``way/12``), for relations and place ids."""
    nodes: IntArray
    """Indices into the data's positions."""
    tags: Tags

    @property
    def closed(self) -> bool:
        return len(self.nodes) >= 4 and bool(self.nodes[0] == self.nodes[-1])


@dataclass(frozen=True)
class MapRelation:
    key: str
    tags: Tags
    members: tuple[tuple[str, str], ...]
    """(way key, role) of the member ways."""


@dataclass(frozen=True)
class MapData:
    """Map data in the neutral form both readers give and the builder reads."""

    file: str
    lon: FloatArray
    lat: FloatArray
    lines: IntArray
    """The line each position comes from."""
    nodes: dict[int, MapNode]
    """Tagged nodes by position index."""
    ways: list[MapWay]
    relations: list[MapRelation]


def check_positions(
    file: str, lon: FloatArray, lat: FloatArray, where: Callable[[int], tuple[int, str]]
) -> None:
    """Every position a finite lon/lat; the first that is not an error at its (line, what)."""
    bad = ~(np.isfinite(lon) & np.isfinite(lat) & (np.abs(lon) <= 180) & (np.abs(lat) <= 90))
    if bad.any():
        at = int(np.flatnonzero(bad)[0])
        line, what = where(at)
        raise FormatError(
            f"{what}: position out of range",
            file=file,
            line=line,
            expected="longitude -180..180 and latitude -90..90",
            found=f"{lon[at]}, {lat[at]}",
        )


def project(data: MapData, used: IntArray) -> FloatArray:
    """(n, 2) metres east and north of the centre of the positions in use (equirectangular),
    every position of the data projected; data in use over :data:`MAX_SPAN` an error at the
    line of its stray node."""
    lon, lat = data.lon[used], data.lat[used]
    lon0 = (lon.min() + lon.max()) / 2
    lat0 = (lat.min() + lat.max()) / 2
    scale = EARTH_RADIUS * math.pi / 180
    xy = np.empty((len(data.lon), 2))
    xy[:, 0] = (data.lon - lon0) * scale * math.cos(math.radians(lat0))
    xy[:, 1] = (data.lat - lat0) * scale
    span = xy[used].max(axis=0) - xy[used].min(axis=0)
    if span.max() > MAX_SPAN:
        off = xy[used] - np.median(xy[used], axis=0)
        far = used[int(np.argmax(np.hypot(off[:, 0], off[:, 1])))]  # the stray node
        raise FormatError(
            f"the data spans {span[0] / 1000:.0f} x {span[1] / 1000:.0f} km; a campus is "
            f"at most {MAX_SPAN / 1000:.0f} km across",
            file=data.file,
            line=int(data.lines[far]),
        )
    return np.round(xy, 3)
