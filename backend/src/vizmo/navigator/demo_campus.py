"""The demo campus: a 400 x 300 m grid of named streets, four buildings, two parking lots, a
bus line with three stops, a hill reached by stairs or by a ramp, and Campus Drive, a slow
road across the quad. It is small enough to know its answers (tests/test_navigator.py):

- a car from West Parking to North Parking: the shortest way takes Campus Drive through the
  middle; the fastest goes round by West Avenue and North Street;
- on foot from the Library to Hilltop Hall the stairs are the short way; a wheelchair takes
  the ramp round by West Avenue;
- from the Library to the Stadium the bus (Campus Loop, from Library Stop) is faster than
  walking, and walking is shorter.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Sequence

from vizmo.navigator.campus import Campus, Junction, Mode, Place, PlaceKind, Point, Way

AVENUES = {0.0: "West Avenue", 200.0: "Center Avenue", 400.0: "East Avenue"}
"""x of each street running north-south."""
STREETS = {0.0: "South Street", 150.0: "College Street", 300.0: "North Street"}
"""y of each street running east-west."""
RING_SPEED = 13.9
"""50 km/h on the streets round the campus."""
LANE_SPEED = 5.5
"""20 km/h on the streets inside it."""
DRIVE_SPEED = 4.2
"""15 km/h on Campus Drive."""
ON_FOOT = [Mode.WALK, Mode.WHEELCHAIR, Mode.BIKE]
STREET_MODES = [*ON_FOOT, Mode.CAR]
BUS_LINE = "Campus Loop"
BUS_ROUTE = {
    "West Avenue": (0.0, 150.0),
    "College Street": (0.0, 400.0),
    "East Avenue": (150.0, 300.0),
}
"""Street -> the stretch of it (coordinates along it) that the bus runs on."""
BUILDINGS = [
    # id, name, aliases, footprint (x0, y0, x1, y1), height, entrance
    ("library", "Library", ["Evans Library", "Main Library"], (50, 70, 150, 110), 18.0, (100, 110)),
    ("engineering", "Engineering Building", ["ENG"], (250, 60, 350, 110), 24.0, (300, 110)),
    ("hilltop", "Hilltop Hall", ["Hilltop"], (70, 215, 130, 260), 12.0, (100, 215)),
    ("stadium", "Stadium", ["Kyle Field", "Arena"], (260, 190, 380, 280), 30.0, (380, 225)),
]


class _Builder:
    def __init__(self) -> None:
        self.junctions: dict[Point, Junction] = {}
        self.ways: list[Way] = []

    def at(self, point: Point, transfers: Sequence[Mode] = (), name: str | None = None) -> int:
        """The junction at ``point`` (made on first use), with transfers and a name added."""
        found = self.junctions.setdefault(
            point, Junction(id=len(self.junctions), x=point[0], y=point[1])
        )
        found.transfers = sorted({*found.transfers, *transfers})
        found.name = name or found.name
        return found.id

    def way(
        self,
        a: Point,
        b: Point,
        modes: list[Mode],
        name: str,
        *,
        bends: Sequence[Point] = (),
        stairs: bool = False,
        speed: float | None = None,
        line: str | None = None,
    ) -> None:
        self.ways.append(
            Way(
                id=len(self.ways),
                source=self.at(a),
                target=self.at(b),
                points=list(bends),
                name=name,
                modes=modes,
                stairs=stairs,
                speed=speed,
                line=line,
            )
        )


def _half_blocks(values: Sequence[float]) -> list[float]:
    """The crossings along a street and the points halfway between them."""
    ordered = sorted(values)
    return sorted({*ordered, *((a + b) / 2 for a, b in itertools.pairwise(ordered))})


def _street(
    build: _Builder, name: str, along: list[float], place: Callable[[float], Point], ring: bool
) -> None:
    """One street in half-blocks (so that entrances and stops meet it mid-block)."""
    on_bus = BUS_ROUTE.get(name)
    for a, b in itertools.pairwise(along):
        bus = on_bus is not None and on_bus[0] <= a and b <= on_bus[1]
        build.way(
            place(a),
            place(b),
            [*STREET_MODES, Mode.BUS] if bus else STREET_MODES,
            name,
            speed=RING_SPEED if ring else LANE_SPEED,
            line=BUS_LINE if bus else None,
        )


def _on_avenue(x: float) -> Callable[[float], Point]:
    return lambda y: (x, y)


def _on_street(y: float) -> Callable[[float], Point]:
    return lambda x: (x, y)


def _streets(build: _Builder) -> None:
    xs, ys = sorted(AVENUES), sorted(STREETS)
    for x, name in AVENUES.items():
        _street(build, name, _half_blocks(ys), _on_avenue(x), x in (xs[0], xs[-1]))
    for y, name in STREETS.items():
        _street(build, name, _half_blocks(xs), _on_street(y), y in (ys[0], ys[-1]))
    # Across the quad between the buildings, through the middle crossing.
    drive = [Mode.CAR, Mode.BIKE]
    for a, bend, b in (
        ((0.0, 0.0), (170.0, 40.0), (200.0, 150.0)),
        ((200.0, 150.0), (240.0, 290.0), (400.0, 300.0)),
    ):
        build.way(a, b, drive, "Campus Drive", bends=[bend], speed=DRIVE_SPEED)


def _rectangle(box: tuple[float, float, float, float]) -> list[Point]:
    """The outline of an axis-aligned box (x0, y0, x1, y1), counter-clockwise."""
    x0, y0, x1, y1 = box
    return [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]


def _buildings(build: _Builder) -> list[Place]:
    places = []
    for id, name, aliases, box, height, (ex, ey) in BUILDINGS:
        places.append(
            Place(
                id=id,
                name=name,
                aliases=aliases,
                kind=PlaceKind.BUILDING,
                junction=build.at((float(ex), float(ey)), [Mode.BIKE], f"{name} entrance"),
                footprint=_rectangle(box),
                height=height,
            )
        )
    build.way((100.0, 110.0), (100.0, 150.0), ON_FOOT, "Library Walk")
    build.way((300.0, 110.0), (300.0, 150.0), ON_FOOT, "Engineering Walk")
    build.way((380.0, 225.0), (400.0, 225.0), ON_FOOT, "Stadium Plaza")
    build.way((100.0, 150.0), (100.0, 215.0), [Mode.WALK], "Hill Stairs", stairs=True)
    build.way(
        (0.0, 225.0), (100.0, 215.0), ON_FOOT, "Hill Ramp", bends=[(40.0, 245.0), (60.0, 205.0)]
    )
    return places


def _parking_and_stops(build: _Builder) -> list[Place]:
    def lot(id: str, name: str, point: Point, box: tuple[float, float, float, float]) -> Place:
        return Place(
            id=id,
            name=name,
            kind=PlaceKind.PARKING,
            junction=build.at(point, [Mode.CAR, Mode.BIKE], name),
            footprint=_rectangle(box),
        )

    def stop(id: str, name: str, point: Point) -> Place:
        junction = build.at(point, [Mode.BUS], name)
        return Place(id=id, name=name, kind=PlaceKind.BUS_STOP, junction=junction)

    return [
        lot("west-parking", "West Parking", (0.0, 75.0), (-45.0, 55.0, -5.0, 95.0)),
        lot("north-parking", "North Parking", (400.0, 300.0), (405.0, 305.0, 445.0, 340.0)),
        stop("library-stop", "Library Stop", (100.0, 150.0)),
        stop("center-stop", "Center Stop", (300.0, 150.0)),
        stop("stadium-stop", "Stadium Stop", (400.0, 225.0)),
    ]


def demo_campus() -> Campus:
    build = _Builder()
    _streets(build)
    places = _buildings(build) + _parking_and_stops(build)
    return Campus(
        name="Demo campus",
        junctions=sorted(build.junctions.values(), key=lambda j: j.id),
        ways=build.ways,
        places=places,
    )
