"""What OpenStreetMap tags mean for a campus: which ways carry which transport modes, one way
or both, at what speed, where the buses run, and what buildings, parking and stops are called
and how tall they are.

The rules are in one place, apart from the readers and from the builder that applies them, so
that they read as a table and are the same whatever file format the tags came in.

- **Modes:** each ``highway`` class of :data:`HIGHWAYS` has its modes; access keys, most
  specific first (:data:`ACCESS_KEYS`, all ending in ``access``), adjust them. A value in
  :data:`REFUSED` takes the mode away; ``foot``, ``bicycle`` or ``wheelchair`` in
  :data:`ALLOWED` adds it to a class without it. Steps carry no wheelchair.
- **Direction and speed:** ``oneway`` (yes, true, 1, -1, reverse; roundabouts), ``maxspeed``
  (km/h, mph); a way's name is ``name``, else ``ref``.
- **Buses** run on the road members of ``type=route route=bus`` relations and on roads tagged
  ``bus_line`` or ``route_ref``, named by the route's ``ref`` (else ``name``).
- **Places:** named by ``name``, else ``official_name``, ``short_name``, ``alt_name``, ``ref``
  (aliases from the same keys), a building else by its address; its height from ``height``
  (m, ft), else ``building:levels`` x 3 m, else one level.

Tag values that do not parse, or are out of range, count as absent.
"""

from __future__ import annotations

import re

from vizmo.navigator.campus import Mode
from vizmo.navigator.mapdata import MapData, Tags

NAME_LENGTH, LINE_LENGTH = 200, 100
"""What the database keeps of a name and of a bus line."""
LEVEL_HEIGHT = 3.0

_FOOT = frozenset({Mode.WALK, Mode.WHEELCHAIR})
_STREET = frozenset({Mode.WALK, Mode.WHEELCHAIR, Mode.BIKE, Mode.CAR, Mode.BUS})
_MOTOR = frozenset({Mode.CAR, Mode.BUS})
_ROADS = (
    "residential",
    "unclassified",
    "road",
    *(f"{n}{s}" for n in ("tertiary", "secondary", "primary") for s in ("", "_link")),
)
_FAST_ROADS = ("trunk", "trunk_link", "motorway", "motorway_link")
HIGHWAYS: dict[str, frozenset[Mode]] = {
    "footway": _FOOT,
    "pedestrian": _FOOT,
    "corridor": _FOOT,
    "path": _FOOT | {Mode.BIKE},
    "track": frozenset({Mode.WALK, Mode.BIKE}),
    "bridleway": frozenset({Mode.WALK}),
    "cycleway": frozenset({Mode.BIKE, Mode.WALK}),
    "steps": frozenset({Mode.WALK}),
    "living_street": _STREET,
    "service": _STREET,
    **dict.fromkeys(_ROADS, _STREET),
    **dict.fromkeys(_FAST_ROADS, _MOTOR),
    "busway": frozenset({Mode.BUS}),
}
"""The modes of each ``highway`` class before access tags (the bus only where it runs)."""
BUS_ROADS = frozenset({*_ROADS, *_FAST_ROADS, "busway"})
"""Where the bus may go in data without any bus route."""
ACCESS_KEYS: dict[Mode, tuple[str, ...]] = {
    Mode.WALK: ("foot", "access"),
    Mode.WHEELCHAIR: ("wheelchair", "foot", "access"),
    Mode.BIKE: ("bicycle", "vehicle", "access"),
    Mode.CAR: ("motorcar", "motor_vehicle", "vehicle", "access"),
    Mode.BUS: ("bus", "psv", "motor_vehicle", "vehicle", "access"),
}
REFUSED = frozenset(
    {"no", "private", "use_sidepath", "dismount"}
    | {"agricultural", "forestry", "delivery", "emergency", "military"}
)
"""Values that take a mode away: nobody's, the owner's, the sidepath's instead, on foot only
(a bike pushed), and those that leave a way to farm, forest, delivery, emergency or army
vehicles."""
ALLOWED = frozenset({"yes", "designated", "permissive", "destination", "customers"})
_ADDABLE = {Mode.WALK: "foot", Mode.WHEELCHAIR: "wheelchair", Mode.BIKE: "bicycle"}
"""The modes a ``yes`` of their own key adds to a class without them."""
NAME_KEYS = ("name", "official_name", "short_name", "alt_name", "ref")
_NUMBER = re.compile(r"\s*(\d+(?:\.\d+)?)\s*([a-z/']*)\s*")
_LENGTH_UNITS = {"": 1.0, "m": 1.0, "ft": 0.3048, "'": 0.3048}
_SPEED_UNITS = {"": 1.0, "km/h": 1.0, "kmh": 1.0, "kph": 1.0, "mph": 1.609344}


def _number(text: str | None, units: dict[str, float], low: float, high: float) -> float | None:
    """A tag's number in the first unit (``12``, ``12.5 m``, ``30 mph``), or None when it
    does not parse or lies outside (low, high]."""
    match = _NUMBER.fullmatch(text.lower()) if text else None
    if match is None or match.group(2) not in units:
        return None
    value = float(match.group(1)) * units[match.group(2)]
    return value if low < value <= high else None


def _split(value: str | None) -> list[str]:
    return [part.strip() for part in (value or "").split(";") if part.strip()]


def modes(highway: str, tags: Tags) -> set[Mode]:
    """The class' modes as the access keys leave them."""
    found = set(HIGHWAYS[highway])
    for mode, keys in ACCESS_KEYS.items():
        value = next((tags[k] for k in keys if k in tags), None)
        if mode in found and value in REFUSED:
            found.discard(mode)
        elif mode not in found and mode in _ADDABLE and tags.get(_ADDABLE[mode]) in ALLOWED:
            found.add(mode)
    if Mode.WALK not in found or highway == "steps":
        found.discard(Mode.WHEELCHAIR)
    return found


def oneway(tags: Tags) -> int:
    """1 along the way, -1 against it, 0 both ways."""
    value = tags.get("oneway", "")
    if value in ("yes", "true", "1"):
        return 1
    if value in ("-1", "reverse"):
        return -1
    if value == "" and tags.get("junction") in ("roundabout", "circular"):
        return 1
    return 0


def speed(tags: Tags) -> float | None:
    """The speed limit in m/s."""
    limit = _number(tags.get("maxspeed"), _SPEED_UNITS, 0.0, 300.0)
    return None if limit is None else limit / 3.6


def way_name(tags: Tags) -> str | None:
    return (tags.get("name") or tags.get("ref") or "").strip()[:NAME_LENGTH] or None


def bus_lines(data: MapData) -> dict[str, set[str]]:
    """Way key -> the bus lines that run on it."""
    lines: dict[str, set[str]] = {}
    for relation in data.relations:
        tags = relation.tags
        label = tags.get("ref") or tags.get("name")
        if tags.get("type") == "route" and tags.get("route") == "bus" and label:
            for key, role in relation.members:
                if not role.startswith(("platform", "stop")):
                    lines.setdefault(key, set()).add(label)
    for way in data.ways:
        own = _split(way.tags.get("bus_line")) + _split(way.tags.get("route_ref"))
        if own:
            lines.setdefault(way.key, set()).update(own)
    return lines


def is_building(tags: Tags) -> bool:
    return tags.get("building", "no") != "no"


def is_parking(tags: Tags) -> bool:
    return tags.get("amenity") == "parking"


def is_entrance(tags: Tags) -> bool:
    return tags.get("entrance", "no") != "no"


def is_stop(tags: Tags) -> bool:
    platform = tags.get("public_transport") == "platform" and tags.get("bus") == "yes"
    return tags.get("highway") == "bus_stop" or platform


def name(tags: Tags) -> str | None:
    for key in NAME_KEYS:
        found = _split(tags.get(key))
        if found:
            return found[0][:NAME_LENGTH]
    return None


def aliases(tags: Tags, name: str) -> list[str]:
    seen = {name.casefold()}
    out = []
    for key in NAME_KEYS:
        for alias in _split(tags.get(key)):
            if alias.casefold() not in seen:
                seen.add(alias.casefold())
                out.append(alias[:NAME_LENGTH])
    return out


def address(tags: Tags) -> str | None:
    number = (tags.get("addr:housenumber") or "").strip()
    if not number:
        return None
    return f"{number} {(tags.get('addr:street') or '').strip()}".strip()[:NAME_LENGTH]


def height(tags: Tags) -> float:
    found = _number(tags.get("height"), _LENGTH_UNITS, 0.0, 1000.0)
    if found is not None:
        return found
    levels = _number(tags.get("building:levels"), {"": 1.0}, 0.0, 200.0)
    return (levels or 1.0) * LEVEL_HEIGHT
