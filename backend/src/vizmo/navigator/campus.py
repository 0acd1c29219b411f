"""A campus as the navigator sees it: places people go to, and a route graph of junctions and
ways that carry transport modes.

Coordinates are metres in a local frame (x east, y north). A way runs between two junctions
along a polyline; it names the modes that may use it (a sidewalk: walk, wheelchair, bike; a
road: car, bike, bus; stairs: walk only). A traveller changes between going on foot and a
vehicle only where the junction allows that vehicle (``transfers``): a parking lot for cars,
a rack for bikes, a stop for the bus. Each place is reached on foot at its entrance junction.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping
from enum import StrEnum
from functools import cached_property
from typing import Any

from pydantic import BaseModel, Field, model_validator

Point = tuple[float, float]


class Mode(StrEnum):
    WALK = "walk"
    WHEELCHAIR = "wheelchair"
    BIKE = "bike"
    CAR = "car"
    BUS = "bus"


FOOT = (Mode.WALK, Mode.WHEELCHAIR)
"""The modes of going on foot (a wheelchair user's in place of walking)."""
VEHICLES = (Mode.BIKE, Mode.CAR, Mode.BUS)

SPEED = {
    Mode.WALK: 1.4,
    Mode.WHEELCHAIR: 1.0,
    Mode.BIKE: 4.5,
    Mode.CAR: 11.0,
    Mode.BUS: 8.0,
}
"""Cruising speed of each mode in m/s, where a way sets no lower limit."""


class PlaceKind(StrEnum):
    BUILDING = "building"
    PARKING = "parking"
    BUS_STOP = "bus_stop"
    LANDMARK = "landmark"


class Junction(BaseModel):
    id: int = Field(ge=0)
    x: float
    y: float
    transfers: list[Mode] = Field(
        default_factory=list,
        description="vehicles one may get on or off here (parking: car, rack: bike, stop: bus)",
    )
    name: str | None = Field(default=None, description="what directions call it (a stop's name)")

    @property
    def point(self) -> Point:
        return (self.x, self.y)


class Way(BaseModel):
    id: int = Field(ge=0)
    source: int
    target: int
    points: list[Point] = Field(
        default_factory=list,
        description="the bends between source and target (the ends are the junctions')",
    )
    name: str | None = Field(default=None, description="the street or path's name")
    modes: list[Mode] = Field(min_length=1)
    oneway: bool = Field(default=False, description="vehicles go source -> target only")
    stairs: bool = False
    speed: float | None = Field(default=None, gt=0, description="speed limit for vehicles, m/s")
    line: str | None = Field(default=None, description="the bus line that runs here")


class Place(BaseModel):
    id: str = Field(min_length=1, description="a short stable key, e.g. 'library'")
    name: str = Field(min_length=1)
    aliases: list[str] = Field(default_factory=list)
    kind: PlaceKind
    junction: int = Field(description="where it is entered on foot")
    footprint: list[Point] = Field(
        default_factory=list, description="its outline, counter-clockwise (none for a point)"
    )
    height: float = Field(default=0.0, ge=0, description="a building's height, metres")


class Campus(BaseModel):
    name: str
    junctions: list[Junction]
    ways: list[Way]
    places: list[Place]

    @model_validator(mode="after")
    def _references(self) -> Campus:
        ids = [j.id for j in self.junctions]
        if len(set(ids)) != len(ids):
            raise ValueError("junction ids repeat")
        known = set(ids)
        for way in self.ways:
            if way.source not in known or way.target not in known:
                raise ValueError(f"way {way.id} joins a junction that does not exist")
        if len({w.id for w in self.ways}) != len(self.ways):
            raise ValueError("way ids repeat")
        for place in self.places:
            if place.junction not in known:
                raise ValueError(f"place {place.id!r} is entered at a junction that does not exist")
        if len({p.id for p in self.places}) != len(self.places):
            raise ValueError("place ids repeat")
        return self

    @cached_property
    def junction_by_id(self) -> dict[int, Junction]:
        return {j.id: j for j in self.junctions}

    @cached_property
    def way_by_id(self) -> dict[int, Way]:
        return {w.id: w for w in self.ways}

    @cached_property
    def way_lengths(self) -> dict[int, float]:
        """Each way's length in metres, by its id."""
        return {w.id: self.way_length(w) for w in self.ways}

    @cached_property
    def ways_at(self) -> dict[int, list[tuple[Way, bool, int]]]:
        """The ways at each junction: (the way, whether it leaves the junction forward, the
        junction at its other end). Kept with the campus, as every route searches it."""
        around: dict[int, list[tuple[Way, bool, int]]] = {j.id: [] for j in self.junctions}
        for way in self.ways:
            around[way.source].append((way, True, way.target))
            around[way.target].append((way, False, way.source))
        return around

    def model_copy(self, *, update: Mapping[str, Any] | None = None, deep: bool = False) -> Campus:
        """A copy, without what was worked out from the original (the lookups above), which
        pydantic would carry over and which ``update`` may make untrue."""
        copied = super().model_copy(update=update, deep=deep)
        for name in CACHED:
            copied.__dict__.pop(name, None)
        return copied

    def place(self, id: str) -> Place:
        """The place with this id; a KeyError naming it otherwise."""
        for place in self.places:
            if place.id == id:
                return place
        raise KeyError(f"the campus has no place {id!r}")

    def way_points(self, way: Way, forward: bool = True) -> list[Point]:
        """The way's polyline from source to target (or back), its junctions included."""
        junctions = self.junction_by_id
        points = [junctions[way.source].point, *way.points, junctions[way.target].point]
        return points if forward else points[::-1]

    def way_length(self, way: Way) -> float:
        return polyline_length(self.way_points(way))


CACHED = ("junction_by_id", "way_by_id", "way_lengths", "ways_at")
"""The campus' cached properties."""


def polyline_length(points: list[Point]) -> float:
    return sum(math.dist(a, b) for a, b in itertools.pairwise(points))


def search_places(campus: Campus, text: str, limit: int = 10) -> list[Place]:
    """The places whose name, alias or id matches ``text`` (case-insensitive): exact matches
    first, then those that start with it, then those that contain it."""
    wanted = text.strip().casefold()
    if not wanted:
        return []

    def rank(place: Place) -> int | None:
        names = [place.name, place.id, *place.aliases]
        folded = [n.casefold() for n in names]
        if wanted in folded:
            return 0
        if any(n.startswith(wanted) for n in folded):
            return 1
        if any(wanted in n for n in folded):
            return 2
        return None

    ranked = [(r, p.name, p) for p in campus.places if (r := rank(p)) is not None]
    return [p for _, _, p in sorted(ranked, key=lambda item: (item[0], item[1]))][:limit]
