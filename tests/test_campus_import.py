"""Importing a real campus (vizmo.navigator.importing) from the hand-written extract of
tests/samples_campus.py: what becomes of each tag, routes planned on the result, the OSM and
GeoJSON forms giving the same campus, ``vizmo campus import|convert``, and every kind of bad
input reported at its file and line."""

from __future__ import annotations

import json
import math
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest
import shapely
from lxml import etree

from tests.mutations import assert_only_format_errors
from tests.samples_campus import CAMPUS_GEOJSON, CAMPUS_OSM, write_campus
from vizmo.cli import main
from vizmo.errors import FormatError
from vizmo.navigator import geojson, importing
from vizmo.navigator import osm as osmxml
from vizmo.navigator.campus import Campus, Mode, PlaceKind, Way, search_places
from vizmo.navigator.directions import directions
from vizmo.navigator.importing import Imported, load_campus
from vizmo.navigator.routing import Preference, Route, RouteRequest, plan_routes
from vizmo.store.campuses import campus_infos, get_campus
from vizmo.store.database import Database, sqlite_url

LON, LAT, STEP = -96.34, 30.61, 0.001
Nodes = dict[int, tuple[float, float, dict[str, str]]]
Members = list[tuple[int, list[int], dict[str, str]]]


@pytest.fixture(scope="module")
def files(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    return write_campus(tmp_path_factory.mktemp("campus"))


@pytest.fixture(scope="module")
def imported(files: tuple[Path, Path]) -> Imported:
    return load_campus(files[0], "Sample campus")


@pytest.fixture(scope="module")
def campus(imported: Imported) -> Campus:
    return imported.campus


def osm(nodes: Nodes, ways: Members, relations: Members | None = None) -> str:
    """An .osm document: nodes at grid (x, y) steps from (LON, LAT), ways, relations of ways."""

    def tags(found: dict[str, str]) -> str:
        return "".join(f'<tag k="{k}" v="{v}"/>' for k, v in found.items())

    lines = ["<?xml version='1.0' encoding='UTF-8'?>", '<osm version="0.6">']
    for id, (x, y, found) in nodes.items():
        lat, lon = LAT + y * STEP, LON + x * STEP
        lines.append(f'<node id="{id}" lat="{lat:.7f}" lon="{lon:.7f}">{tags(found)}</node>')
    for id, refs, found in ways:
        nds = "".join(f'<nd ref="{r}"/>' for r in refs)
        lines.append(f'<way id="{id}">{nds}{tags(found)}</way>')
    for id, members, found in relations or []:
        held = "".join(f'<member type="way" ref="{m}" role=""/>' for m in members)
        lines.append(f'<relation id="{id}">{held}{tags(found)}</relation>')
    return "\n".join([*lines, "</osm>"]) + "\n"


def write_text(folder: Path, text: str, name: str = "map.osm") -> Path:
    path = folder / name
    path.write_text(text)
    return path


def imported_text(folder: Path, text: str, name: str = "map.osm") -> Campus:
    return load_campus(write_text(folder, text, name)).campus


def route(campus: Campus, start: str, goal: str, *modes: Mode, **options: Any) -> Route:
    found = plan_routes(campus, RouteRequest(start, goal, frozenset(modes), **options))
    assert found, f"no route from {start} to {goal}"
    return found[0]


def names(campus: Campus, found: Route) -> list[str | None]:
    return [campus.way_by_id[s.way].name for leg in found.legs for s in leg.steps]


# The sample campus ------------------------------------------------------------------------


def test_the_sample_becomes_the_campus_it_draws(imported: Imported) -> None:
    assert imported.summary() == {
        "campus": "Sample campus",
        "places": 10,
        "ways": 14,
        "junctions": 13,
        "dropped": {"ways": 1, "places": 1, "unnamed": 1, "footprints": 0},
    }
    campus = imported.campus
    assert {p.id: p.kind for p in campus.places} == {
        "400-bizzell-street": PlaceKind.BUILDING,
        "center-stop": PlaceKind.BUS_STOP,
        "engineering-building": PlaceKind.BUILDING,
        "evans-library": PlaceKind.BUILDING,
        "hilltop-hall": PlaceKind.BUILDING,
        "library-stop": PlaceKind.BUS_STOP,
        "north-parking": PlaceKind.PARKING,
        "south-parking": PlaceKind.PARKING,
        "stadium": PlaceKind.BUILDING,
        "stadium-stop": PlaceKind.BUS_STOP,
    }
    assert "Island Path" not in {w.name for w in campus.ways}  # cut off: dropped
    assert "Remote Lot" not in {p.name for p in campus.places}  # no road near it


def test_positions_are_metres_east_and_north_of_the_centre(campus: Campus) -> None:
    # What is used spans lon -96.3400..-96.3306 (the stadium) and lat 30.6092 (the stadium)
    # ..30.6152 (Remote Lot, dropped later); the library's entrance is at (-96.338, 30.611).
    lon0, lat0 = (-96.34 + -96.3306) / 2, (30.6092 + 30.6152) / 2
    metre = 6_371_008.8 * math.pi / 180
    entrance = campus.junction_by_id[campus.place("evans-library").junction]
    assert entrance.x == pytest.approx(
        (-96.338 - lon0) * metre * math.cos(math.radians(lat0)), abs=0.001
    )
    assert entrance.y == pytest.approx((30.611 - lat0) * metre, abs=0.001)
    assert (entrance.x, entrance.y) == pytest.approx((-258.385, -133.434), abs=0.001)
    assert entrance.name == "Evans Library entrance"


def test_ways_carry_the_modes_and_limits_of_their_tags(campus: Campus) -> None:
    by_name: dict[str | None, list[Way]] = {}
    for way in campus.ways:
        by_name.setdefault(way.name, []).append(way)
    road = [Mode.WALK, Mode.WHEELCHAIR, Mode.BIKE, Mode.CAR]
    assert len(by_name["College Road"]) == 4  # split at Library Walk, Center Stop, Eng. Walk
    for piece in by_name["College Road"]:
        assert piece.modes == [*road, Mode.BUS]
        assert piece.line == "12"
        assert piece.speed == pytest.approx(50 / 3.6)
    (bizzell,) = by_name["Bizzell Street"]
    assert (bizzell.modes, bizzell.oneway, bizzell.line) == (road, True, None)
    assert bizzell.speed == pytest.approx(30 * 1.609344 / 3.6)
    start, end = campus.junction_by_id[bizzell.source], campus.junction_by_id[bizzell.target]
    assert end.y > start.y  # one way north, as drawn
    (stairs,) = by_name["Hill Stairs"]
    assert (stairs.modes, stairs.stairs) == ([Mode.WALK], True)
    (ramp,) = by_name["Hill Ramp"]
    assert (ramp.modes, ramp.stairs, len(ramp.points)) == ([Mode.WALK, Mode.WHEELCHAIR], False, 1)
    assert [w.modes for w in by_name[None]] == [road]  # the driveway: a service road, no bus


def test_places_have_their_names_heights_footprints_and_entrances(campus: Campus) -> None:
    library = campus.place("evans-library")
    assert (library.name, library.aliases, library.height) == (
        "Evans Library",
        ["Library", "Main Library"],
        18.0,
    )
    assert campus.place("engineering-building").height == 24.0
    assert campus.place("stadium").height == pytest.approx(30.48)
    assert campus.place("hilltop-hall").height == 3.0  # one level when nothing is said
    assert campus.place("400-bizzell-street").name == "400 Bizzell Street"
    for place in campus.places:
        if place.kind is PlaceKind.BUS_STOP:
            assert place.footprint == []
        else:  # counter-clockwise, the engineering building too (drawn clockwise)
            assert shapely.Polygon(place.footprint).exterior.is_ccw, place.id
    assert len(campus.place("engineering-building").footprint) == 5
    assert [p.id for p in search_places(campus, "kyle field")] == ["stadium"]
    assert [p.id for p in search_places(campus, "ENG")] == ["engineering-building"]
    # The hall is entered at its entrance node, where the stairs and the ramp arrive.
    hall = campus.junction_by_id[campus.place("hilltop-hall").junction]
    arriving = {w.name for w in campus.ways if hall.id in (w.source, w.target)}
    assert arriving == {"Hill Stairs", "Hill Ramp"}
    # The engineering building at the end of its walk, which touches the outline.
    engineering = campus.place("engineering-building").junction
    assert {w.name for w in campus.ways if engineering in (w.source, w.target)} == {
        "Engineering Walk"
    }


def test_stops_and_parking_get_their_transfers(campus: Campus) -> None:
    def at(place: str) -> tuple[list[Mode], str | None]:
        junction = campus.junction_by_id[campus.place(place).junction]
        return junction.transfers, junction.name

    assert at("library-stop") == ([Mode.BIKE, Mode.BUS], "Library Stop")  # the library's bikes
    assert at("center-stop") == ([Mode.BUS], "Center Stop")
    # Stadium Stop, South Parking and the stadium's entrance are one corner.
    assert at("stadium-stop") == ([Mode.BIKE, Mode.CAR, Mode.BUS], "Stadium Stop")
    assert campus.place("south-parking").junction == campus.place("stadium-stop").junction
    assert at("north-parking") == ([Mode.CAR], "North Parking")
    # Center Stop is a node of College Road: the road is split there, the stop on it.
    stop = campus.place("center-stop").junction
    assert {w.name for w in campus.ways if stop in (w.source, w.target)} == {"College Road"}


def test_bikes_are_left_where_a_bike_can_get(campus: Campus) -> None:
    # A building's bikes are left at the walkable junction nearest its entrance that a bike
    # reaches: the entrance itself when a bike way does, else College Road for the library
    # and the engineering building (their walks are footways); none within 200 m of Hilltop
    # Hall, which only footways and stairs reach.
    def ways_at(junction: int) -> set[str | None]:
        return {w.name for w in campus.ways if junction in (w.source, w.target)}

    ridden = {e for w in campus.ways if Mode.BIKE in w.modes for e in (w.source, w.target)}
    racks = {j.id: j.name for j in campus.junctions if Mode.BIKE in j.transfers}
    assert set(racks) <= ridden
    at = {p.id: p.junction for p in campus.places}
    engineering = next(
        j for j, name in racks.items() if name == "Engineering Building bike parking"
    )
    assert ways_at(engineering) == {"College Road", "Engineering Walk"}
    assert set(racks) == {at["library-stop"], at["stadium"], at["400-bizzell-street"], engineering}
    by_bike = route(campus, "evans-library", "engineering-building", Mode.WALK, Mode.BIKE)
    assert [leg.mode for leg in by_bike.legs] == [Mode.WALK, Mode.BIKE, Mode.WALK]
    assert names(campus, by_bike) == [
        "Library Walk",
        "College Road",
        "College Road",
        "Engineering Walk",
    ]
    said = [
        i.text
        for i in directions(
            campus, by_bike, campus.place("evans-library"), campus.place("engineering-building")
        )
    ]
    assert "Take a bike at Library Stop" in said
    assert "Leave the bike at Engineering Building bike parking" in said


def test_walking_takes_the_stairs_and_a_wheelchair_the_ramp(campus: Campus) -> None:
    shortest = {"preference": Preference.SHORTEST}
    walk = route(campus, "evans-library", "hilltop-hall", Mode.WALK, **shortest)
    assert names(campus, walk) == ["Central Walk", "Hill Stairs"]
    assert walk.distance == pytest.approx(287.094 + 111.195, abs=0.01)
    wheels = route(campus, "evans-library", "hilltop-hall", Mode.WALK, wheelchair=True, **shortest)
    assert names(campus, wheels) == ["Central Walk", "Hill Ramp"]
    assert wheels.distance > walk.distance + 150


def test_the_bus_beats_walking_to_the_stadium(campus: Campus) -> None:
    by_bus = route(campus, "evans-library", "stadium", Mode.WALK, Mode.BUS)
    assert [leg.mode for leg in by_bus.legs] == [Mode.WALK, Mode.BUS]
    assert set(names(campus, by_bus)) == {"Library Walk", "College Road"}
    on_foot = route(campus, "evans-library", "stadium", Mode.WALK)
    assert by_bus.duration < on_foot.duration
    said = [
        i.text
        for i in directions(campus, by_bus, campus.place("evans-library"), campus.place("stadium"))
    ]
    assert "Board the 12 bus at Library Stop" in said
    assert any(text.startswith("Ride 2 stops to Stadium Stop") for text in said)


def test_cars_keep_to_the_one_way_street(campus: Campus) -> None:
    there = route(campus, "south-parking", "north-parking", Mode.CAR)
    assert names(campus, there) == ["Bizzell Street", "North Road", None]
    back = route(campus, "north-parking", "south-parking", Mode.CAR)
    assert "Bizzell Street" not in names(campus, back)
    assert {"West Road", "College Road"} <= set(names(campus, back))
    assert back.distance > 2 * there.distance


def test_the_geojson_gives_the_same_campus(files: tuple[Path, Path], campus: Campus) -> None:
    from_geojson = load_campus(files[1], "Sample campus")
    assert from_geojson.campus.model_dump() == campus.model_dump()
    assert from_geojson.dropped == {"ways": 1, "places": 1, "unnamed": 1, "footprints": 0}


def test_the_order_of_the_file_changes_nothing(tmp_path: Path, campus: Campus) -> None:
    root = etree.fromstring(CAMPUS_OSM.encode())
    root[:] = list(root)[::-1]  # the relation first, then the ways, then the nodes
    path = tmp_path / "reversed.osm"
    path.write_bytes(etree.tostring(root))
    assert load_campus(path, "Sample campus").campus.model_dump() == campus.model_dump()


# Tag rules on small maps --------------------------------------------------------------------


def way_tagged(folder: Path, tags: dict[str, str]) -> Way | None:
    """The way named Tested, from (1, 0) to (2, 0), after a footway from (0, 0)."""
    nodes: Nodes = {1: (0.0, 0.0, {}), 2: (1.0, 0.0, {}), 3: (2.0, 0.0, {})}
    ways = [(10, [1, 2], {"highway": "footway"}), (11, [2, 3], {**tags, "name": "Tested"})]
    found = [w for w in imported_text(folder, osm(nodes, ways)).ways if w.name == "Tested"]
    return found[0] if found else None


WALK, CHAIR, BIKE, CAR, BUS = Mode.WALK, Mode.WHEELCHAIR, Mode.BIKE, Mode.CAR, Mode.BUS


@pytest.mark.parametrize(
    ("tags", "modes"),
    [
        ({"highway": "footway"}, [WALK, CHAIR]),
        ({"highway": "footway", "bicycle": "designated"}, [WALK, CHAIR, BIKE]),
        ({"highway": "footway", "wheelchair": "no"}, [WALK]),
        ({"highway": "path"}, [WALK, CHAIR, BIKE]),
        ({"highway": "path", "bicycle": "no"}, [WALK, CHAIR]),
        ({"highway": "cycleway"}, [WALK, BIKE]),
        ({"highway": "cycleway", "foot": "no"}, [BIKE]),
        ({"highway": "steps", "wheelchair": "yes"}, [WALK]),
        ({"highway": "residential"}, [WALK, CHAIR, BIKE, CAR, BUS]),  # no routes: bus anywhere
        ({"highway": "service"}, [WALK, CHAIR, BIKE, CAR]),
        ({"highway": "living_street"}, [WALK, CHAIR, BIKE, CAR]),
        ({"highway": "secondary", "foot": "no"}, [BIKE, CAR, BUS]),
        ({"highway": "primary", "foot": "use_sidepath", "bicycle": "no"}, [CAR, BUS]),
        ({"highway": "motorway"}, [CAR, BUS]),
        ({"highway": "residential", "access": "private"}, None),
        ({"highway": "service", "access": "no", "foot": "yes"}, [WALK, CHAIR]),
        ({"highway": "residential", "motor_vehicle": "no", "bus": "yes"}, [WALK, CHAIR, BIKE, BUS]),
        ({"highway": "busway"}, [BUS]),
        ({"highway": "footway", "access": "no"}, None),
        # Values that leave a way to others: farm and forest vehicles, deliveries, pushing.
        ({"highway": "service", "motor_vehicle": "agricultural"}, [WALK, CHAIR, BIKE]),
        ({"highway": "service", "access": "delivery", "foot": "yes"}, [WALK, CHAIR]),
        ({"highway": "track", "access": "forestry"}, None),
        ({"highway": "residential", "vehicle": "emergency"}, [WALK, CHAIR]),
        ({"highway": "path", "bicycle": "dismount"}, [WALK, CHAIR]),
        ({"highway": "footway", "area": "yes"}, None),
        ({"highway": "proposed"}, None),
    ],
)
def test_modes_by_class_and_access(
    tmp_path: Path, tags: dict[str, str], modes: list[Mode] | None
) -> None:
    way = way_tagged(tmp_path, tags)
    assert (None if way is None else way.modes) == modes


def test_a_way_nobody_may_use_does_not_cut_the_ways_it_touches(tmp_path: Path) -> None:
    nodes: Nodes = {1: (0.0, 0.0, {}), 2: (1.0, 0.0, {}), 3: (2.0, 0.0, {}), 4: (1.0, 1.0, {})}
    ways: Members = [
        (10, [1, 2, 3], {"highway": "residential", "name": "Road"}),
        (11, [2, 4], {"highway": "footway", "access": "private"}),
    ]
    campus = imported_text(tmp_path, osm(nodes, ways))
    assert [(w.name, len(w.points)) for w in campus.ways] == [("Road", 1)]
    assert len(campus.junctions) == 2


def test_a_bus_way_off_every_route_does_not_cut_the_roads_it_touches(tmp_path: Path) -> None:
    nodes: Nodes = {i: (float(i), 0.0, {}) for i in range(1, 4)} | {4: (1.0, 1.0, {})}
    ways: Members = [
        (10, [1, 2, 3], {"highway": "residential", "name": "Road"}),
        (11, [2, 4], {"highway": "busway"}),  # no bus of the file's routes runs on it
    ]
    relations: Members = [(20, [10], {"type": "route", "route": "bus", "ref": "3"})]
    campus = imported_text(tmp_path, osm(nodes, ways, relations))
    assert [(w.name, w.line, len(w.points)) for w in campus.ways] == [("Road", "3", 1)]


@pytest.mark.parametrize(
    ("tags", "oneway", "east"),
    [
        ({"oneway": "yes"}, True, True),
        ({"oneway": "true"}, True, True),
        ({"oneway": "1"}, True, True),
        ({"oneway": "-1"}, True, False),
        ({"oneway": "no"}, False, True),
        ({"junction": "roundabout"}, True, True),
        ({}, False, True),
    ],
)
def test_one_way_tags(tmp_path: Path, tags: dict[str, str], oneway: bool, east: bool) -> None:
    way = way_tagged(tmp_path, {"highway": "residential", **tags})
    assert way is not None
    assert way.oneway is oneway
    assert east is (way.source < way.target)  # junctions are numbered west to east


@pytest.mark.parametrize(
    ("maxspeed", "speed"),
    [("30", 30 / 3.6), ("30 km/h", 30 / 3.6), ("20 mph", 20 * 1.609344 / 3.6), ("walk", None)],
)
def test_speed_limits(tmp_path: Path, maxspeed: str, speed: float | None) -> None:
    way = way_tagged(tmp_path, {"highway": "residential", "maxspeed": maxspeed})
    assert way is not None
    assert way.speed == (None if speed is None else pytest.approx(speed))


def test_a_bus_route_keeps_the_bus_to_its_ways(tmp_path: Path) -> None:
    nodes: Nodes = {i: (float(i), 0.0, {}) for i in range(1, 5)}
    nodes[5] = (1.5, -0.1, {"highway": "bus_stop", "name": "First"})
    nodes[6] = (2.5, -0.1, {"public_transport": "platform", "bus": "yes", "name": "Second"})
    nodes[7] = (2.5, 0.1, {"highway": "bus_stop", "name": "Second"})  # the other side
    ways = [
        (10, [1, 2], {"highway": "residential", "name": "Off route"}),
        (11, [2, 3], {"highway": "residential", "name": "Route A"}),
        (12, [3, 4], {"highway": "residential", "name": "Route B"}),
    ]
    relations = [
        (20, [11, 12], {"type": "route", "route": "bus", "ref": "7"}),
        (21, [12], {"type": "route", "route": "bus", "name": "Night Line"}),
    ]
    campus = imported_text(tmp_path, osm(nodes, ways, relations))
    lines = {w.name: (Mode.BUS in w.modes, w.line) for w in campus.ways}
    assert lines == {
        "Off route": (False, None),
        "Route A": (True, "7"),
        "Route B": (True, "7/Night Line"),
    }
    stops = sorted((p.name, campus.junction_by_id[p.junction].x) for p in campus.places)
    assert [name for name, _ in stops] == ["First", "Second"]  # one Second at its junction
    assert stops[0][1] == pytest.approx(campus.junctions[1].x)


def test_every_part_of_a_multilinestring_is_on_its_bus_routes(tmp_path: Path) -> None:
    route = [{"rel": 20, "role": "", "reltags": {"type": "route", "route": "bus", "ref": "9"}}]
    road = {"highway": "residential", "name": "Ring Road", "@relations": route}
    parts = [[[LON, LAT], [LON + STEP, LAT]], [[LON + STEP, LAT], [LON + 2 * STEP, LAT]]]
    feature = {
        "type": "Feature",
        "properties": road,
        "geometry": {"type": "MultiLineString", "coordinates": parts},
    }
    text = json.dumps({"type": "FeatureCollection", "features": [feature]})
    campus = imported_text(tmp_path, text, "map.geojson")
    assert [(w.name, w.line) for w in campus.ways] == [("Ring Road", "9"), ("Ring Road", "9")]


def test_unnamed_buildings_take_a_ref_or_address_and_repeated_names_their_keys(
    tmp_path: Path,
) -> None:
    def square(first: int, x: float) -> Nodes:
        return {
            first + k: (x + dx, 0.2 + dy, {})
            for k, (dx, dy) in enumerate([(0, 0), (0.3, 0), (0.3, 0.3), (0, 0.3)])
        }

    nodes: Nodes = {1: (0.0, 0.0, {}), 2: (4.0, 0.0, {})}
    ways: Members = [(10, [1, 2], {"highway": "footway"})]
    tags = [
        {"building": "yes", "ref": "B12"},
        {"building": "yes", "addr:housenumber": "7"},
        {"building": "yes", "name": "Annex"},
        {"building": "yes", "name": "Annex"},
        {"building": "yes"},
        {"building": "no", "name": "Not a building"},
    ]
    for k, found in enumerate(tags):
        nodes |= square(100 + 10 * k, 0.5 * k)
        ring = [100 + 10 * k + i for i in (0, 1, 2, 3, 0)]
        ways.append((50 + k, ring, found))
    campus = imported_text(tmp_path, osm(nodes, ways))
    assert sorted(p.id for p in campus.places) == ["7", "annex-way-52", "annex-way-53", "b12"]
    height = _height_of(tmp_path, {"building": "yes", "name": "X", "height": "tall"})
    assert height == 3.0


def _height_of(folder: Path, tags: dict[str, str]) -> float:
    nodes: Nodes = {1: (0.0, 0.0, {}), 2: (1.0, 0.0, {}), 3: (0.0, 0.1, {}), 4: (0.5, 0.1, {})}
    nodes[5] = (0.5, 0.5, {})
    ways = [(10, [1, 2], {"highway": "footway"}), (11, [3, 4, 5, 3], tags)]
    (place,) = imported_text(folder, osm(nodes, ways)).places
    return place.height


def test_a_building_is_entered_at_its_main_entrance_node(tmp_path: Path) -> None:
    # A square hall whose west and east corners each end a footway from College Walk; the
    # west one (the lower junction number, as near) is a service door, the east one main.
    nodes: Nodes = {1: (0.0, 0.0, {}), 2: (1.0, 0.0, {}), 3: (2.0, 0.0, {})}
    nodes |= {4: (0.5, 0.5, {"entrance": "service"}), 5: (1.5, 0.5, {"entrance": "main"})}
    nodes |= {6: (1.5, 1.0, {}), 7: (0.5, 1.0, {})}
    ways: Members = [
        (10, [1, 2, 3], {"highway": "footway", "name": "College Walk"}),
        (11, [1, 4], {"highway": "footway", "name": "West Path"}),
        (12, [3, 5], {"highway": "footway", "name": "East Path"}),
        (13, [4, 5, 6, 7, 4], {"building": "yes", "name": "Hall"}),
    ]
    campus = imported_text(tmp_path, osm(nodes, ways))
    hall = campus.junction_by_id[campus.place("hall").junction]
    assert {w.name for w in campus.ways if hall.id in (w.source, w.target)} == {"East Path"}
    assert hall.name == "Hall entrance"
    nodes[5] = (1.5, 0.5, {})  # no main entrance: the service door
    campus = imported_text(tmp_path, osm(nodes, ways))
    hall = campus.junction_by_id[campus.place("hall").junction]
    assert {w.name for w in campus.ways if hall.id in (w.source, w.target)} == {"West Path"}


def test_a_building_is_entered_nearest_its_entrance_when_no_way_reaches_it(
    tmp_path: Path,
) -> None:
    # A long hall beside a walk of four junctions; its main entrance, at the east end, is on
    # no way: the hall is entered at the junction nearest that, not nearest its outline.
    nodes: Nodes = {i + 1: (float(i), 0.0, {}) for i in range(4)}
    nodes |= {5: (0.2, 0.3, {}), 6: (2.8, 0.3, {}), 7: (2.8, 0.45, {"entrance": "main"})}
    nodes |= {8: (2.8, 0.6, {}), 9: (0.2, 0.6, {}), 11: (0.25, 0.3, {"entrance": "service"})}
    ways: Members = [(10 + i, [i + 1, i + 2], {"highway": "footway"}) for i in range(3)]
    ways.append((20, [5, 11, 6, 7, 8, 9, 5], {"building": "yes", "name": "Long Hall"}))
    campus = imported_text(tmp_path, osm(nodes, ways))
    hall = campus.junction_by_id[campus.place("long-hall").junction]
    assert hall.id == 3 and hall.x == max(j.x for j in campus.junctions)
    assert hall.name == "Long Hall entrance"
    # No main entrance: the nearest of the others; no entrance at all: nearest the outline.
    nodes[7] = (2.8, 0.45, {})
    campus = imported_text(tmp_path, osm(nodes, ways))
    assert campus.place("long-hall").junction == 0
    nodes[11] = (0.25, 0.3, {})
    campus = imported_text(tmp_path, osm(nodes, ways))
    assert campus.place("long-hall").junction == 1  # (1, 0) and (2, 0) as near: the lower


def test_a_parking_garage_is_parking(tmp_path: Path) -> None:
    nodes: Nodes = {1: (0.0, 0.0, {}), 2: (2.0, 0.0, {})}
    nodes |= {3: (0.5, 0.2, {}), 4: (1.5, 0.2, {}), 5: (1.5, 0.5, {}), 6: (0.5, 0.5, {})}
    garage = {"building": "parking", "amenity": "parking", "name": "North Garage"}
    ways: Members = [
        (10, [1, 2], {"highway": "residential"}),
        (11, [3, 4, 5, 6, 3], {**garage, "building:levels": "4"}),
    ]
    campus = imported_text(tmp_path, osm(nodes, ways))
    (place,) = campus.places
    assert (place.kind, place.height) == (PlaceKind.PARKING, 12.0)
    assert campus.junction_by_id[place.junction].transfers == [Mode.CAR]


def test_an_outline_that_crosses_itself_and_spikes_keeps_its_largest_part(
    tmp_path: Path,
) -> None:
    # A bow tie with a spike: its valid form is two triangles and a line.
    nodes: Nodes = {1: (0.0, 0.0, {}), 2: (1.0, 0.0, {})}
    nodes |= {3: (0.0, 0.2, {}), 4: (1.0, 1.2, {}), 5: (1.0, 0.2, {}), 6: (0.0, 1.2, {})}
    nodes[7] = (-0.5, 0.2, {})
    ways: Members = [
        (10, [1, 2], {"highway": "footway"}),
        (11, [3, 4, 5, 6, 3, 7, 3], {"building": "yes", "name": "Bow Tie"}),
    ]
    imported = load_campus(write_text(tmp_path, osm(nodes, ways)))
    assert imported.dropped["footprints"] == 0
    (place,) = imported.campus.places
    assert shapely.Polygon(place.footprint).area == pytest.approx(96.0 * 111.2 / 4, rel=0.01)


def test_ways_that_are_no_part_of_the_campus_do_not_bound_it(
    tmp_path: Path, campus: Campus
) -> None:
    # An extract with complete ways holds the whole of every way that crosses it: here a
    # county line 78 km long. It is neither routed on nor an outline, so it changes nothing.
    boundary = (
        '<node id="901" lat="30.2" lon="-96.34"/><node id="902" lat="30.611" lon="-96.339"/>'
        '<node id="903" lat="30.9" lon="-96.34"/><way id="9001"><nd ref="901"/><nd ref="902"/>'
        '<nd ref="903"/><tag k="boundary" v="administrative"/></way>\n</osm>'
    )
    path = write_text(tmp_path, CAMPUS_OSM.replace("</osm>", boundary))
    assert load_campus(path, "Sample campus").campus.model_dump() == campus.model_dump()


def test_parallel_ways_and_shared_entrances_do_not_depend_on_the_order_of_the_file(
    tmp_path: Path,
) -> None:
    # Two walks drawn on the same two nodes, and two halls entered at one junction.
    nodes: Nodes = {1: (0.0, 0.0, {}), 2: (1.0, 0.0, {})}
    for k, x in enumerate((1.1, 0.8)):
        square = [(x, 0.1), (x + 0.1, 0.1), (x + 0.1, 0.2), (x, 0.2)]
        nodes |= {20 + 10 * k + i: (px, py, {}) for i, (px, py) in enumerate(square)}
    ways: Members = [
        (10, [1, 2], {"highway": "footway", "name": "Upper Walk"}),
        (11, [1, 2], {"highway": "footway", "name": "Lower Walk"}),
        (12, [20, 21, 22, 23, 20], {"building": "yes", "name": "East Hall"}),
        (13, [30, 31, 32, 33, 30], {"building": "yes", "name": "West Hall"}),
    ]
    forward = imported_text(tmp_path, osm(nodes, ways))
    backward = imported_text(tmp_path, osm(dict(reversed(nodes.items())), ways[::-1]))
    assert backward.model_dump() == forward.model_dump()
    assert [w.name for w in forward.ways] == ["Lower Walk", "Upper Walk"]
    assert forward.junctions[1].name == "East Hall entrance"


def test_many_places_of_one_name_and_key_get_their_ids_in_linear_time() -> None:
    drafts = [
        importing._Draft(PlaceKind.PARKING, "Parking", "node/1", {}, shapely.Point(0, 0))
    ] * 20_000
    started = time.perf_counter()
    ids = importing._place_ids(drafts)
    assert time.perf_counter() - started < 2.0  # quadratic, it took half a minute
    assert ids[:3] == ["parking-node-1", "parking-node-1-2", "parking-node-1-3"]
    assert len(set(ids)) == len(ids)


def test_a_multipolygon_building_takes_its_largest_closed_outer_way(tmp_path: Path) -> None:
    nodes: Nodes = {1: (0.0, 0.0, {}), 2: (2.0, 0.0, {})}
    nodes |= {3: (0.0, 0.2, {}), 4: (1.0, 0.2, {}), 5: (1.0, 1.0, {}), 6: (0.0, 1.0, {})}
    nodes |= {7: (1.5, 0.2, {}), 8: (1.6, 0.2, {}), 9: (1.6, 0.3, {})}
    ways = [
        (10, [1, 2], {"highway": "footway"}),
        (11, [3, 4, 5, 6, 3], {}),
        (12, [7, 8, 9, 7], {}),
    ]
    text = osm(nodes, ways).replace(
        "</osm>",
        '<relation id="30"><member type="way" ref="11" role="outer"/>'
        '<member type="way" ref="12" role="outer"/><tag k="type" v="multipolygon"/>'
        '<tag k="building" v="yes"/><tag k="name" v="Courtyard Hall"/></relation>\n</osm>',
    )
    (place,) = imported_text(tmp_path, text).places
    assert place.id == "courtyard-hall"
    assert shapely.Polygon(place.footprint).area == pytest.approx(96.0 * 111.2 * 0.8, rel=0.01)


def test_a_grid_of_streets(tmp_path: Path) -> None:
    n = 12
    nodes: Nodes = {y * n + x + 1: (float(x), float(y), {}) for y in range(n) for x in range(n)}
    ways = [
        (1000 + y, [y * n + x + 1 for x in range(n)], {"highway": "residential"}) for y in range(n)
    ] + [(2000 + x, [y * n + x + 1 for y in range(n)], {"highway": "footway"}) for x in range(n)]
    campus = imported_text(tmp_path, osm(nodes, ways))
    assert (len(campus.junctions), len(campus.ways)) == (n * n, 2 * n * (n - 1))
    assert all(w.points == [] for w in campus.ways)


# The command line ---------------------------------------------------------------------------


def run(args: list[str | Path], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    code = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return code, out, err


def stored(data: Path) -> tuple[Campus | None, list[tuple[str, bool]]]:
    database = Database(sqlite_url(data))
    try:
        with database.read() as session:
            found = get_campus(session, "Aggieland")
            return found, [(i.name, i.public) for i in campus_infos(session)]
    finally:
        database.dispose()


def test_import_stores_the_campus_where_the_server_reads_it(
    files: tuple[Path, Path],
    tmp_path: Path,
    campus: Campus,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.delenv("VIZMO_DATABASE_URL", raising=False)
    data = tmp_path / "data"
    code, out, err = run(
        ["campus", "import", files[0], "--name", "Aggieland", "--data", data, "--public"], capsys
    )
    assert (code, err) == (0, "")
    assert json.loads(out) == {
        "campus": "Aggieland",
        "places": 10,
        "ways": 14,
        "junctions": 13,
        "dropped": {"ways": 1, "places": 1, "unnamed": 1, "footprints": 0},
        "public": True,
    }
    found, infos = stored(data)
    assert found is not None
    assert found.model_dump() == {**campus.model_dump(), "name": "Aggieland"}
    assert infos == [("Aggieland", True)]
    # Again from the GeoJSON, not public: it replaces the campus of that name.
    code, out, err = run(
        ["campus", "import", files[1], "--name", "Aggieland", "--data", data], capsys
    )
    assert (code, json.loads(out)["public"]) == (0, False)
    assert stored(data)[1] == [("Aggieland", False)]


def test_import_honours_the_database_url(
    files: tuple[Path, Path],
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.setenv("VIZMO_DATABASE_URL", sqlite_url(elsewhere))
    unused = tmp_path / "unused"
    code, _, err = run(
        ["campus", "import", files[0], "--name", "Aggieland", "--data", unused], capsys
    )
    assert (code, err) == (0, "")
    assert not unused.exists()
    assert stored(elsewhere)[1] == [("Aggieland", False)]


def test_convert_writes_the_campus_as_json(files: tuple[Path, Path], tmp_path: Path) -> None:
    out = tmp_path / "campus.json"
    done = subprocess.run(
        [sys.executable, "-m", "vizmo.cli", "campus", "convert", str(files[1]), "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    summary = json.loads(done.stdout)
    assert (summary["campus"], summary["places"], summary["out"]) == ("campus", 10, str(out))
    written = Campus.model_validate_json(out.read_text())
    assert written.model_dump() == load_campus(files[0], "campus").campus.model_dump()


def test_usage_errors_exit_2(capsys: pytest.CaptureFixture[str]) -> None:
    for args in (
        ["campus"],
        ["campus", "convert", "x.osm"],
        ["campus", "import", "x", "--name", " "],
    ):
        with pytest.raises(SystemExit) as done:
            main(args)
        assert done.value.code == 2
    assert "expected 1 to 200 characters" in capsys.readouterr().err


# Bad input ----------------------------------------------------------------------------------

GOOD_NODE = '<node id="1" lat="30.61" lon="-96.34"/>'
TWO_NODES = GOOD_NODE + '\n<node id="2" lat="30.61" lon="-96.339"/>'
FOOTWAY = '<way id="9"><nd ref="1"/><nd ref="2"/><tag k="highway" v="footway"/></way>'


def _osm(*lines: str) -> str:
    return "\n".join(["<?xml version='1.0'?>", "<osm>", *lines, "</osm>"]) + "\n"


def _geojson(*features: str) -> str:
    return '{"type": "FeatureCollection", "features": [\n' + ",\n".join(features) + "\n]}\n"


def _line(coordinates: str, properties: str = '{"highway": "footway"}') -> str:
    return (
        '{"type": "Feature", "properties": ' + properties + ",\n"
        ' "geometry": {"type": "LineString", "coordinates": ' + coordinates + "}}"
    )


GOOD_LINE = _line("[[-96.34, 30.61], [-96.339, 30.61]]")

BAD_INPUTS = [
    ("hello.osm", "hello, world\n", 1, "bad XML"),
    ("empty.osm", "", 1, "bad XML"),
    (
        "nodeless.osm",
        _osm('<way id="9"><tag k="highway" v="footway"/></way>'),
        1,
        "no way one may walk on",
    ),
    ("cut.osm", _osm(GOOD_NODE, '<way id="9">', "<nd ref='1'/>"), 6, "bad XML"),
    (
        "bomb.osm",
        "<?xml version='1.0'?>\n<!DOCTYPE osm [\n<!ENTITY a 'aaaa'>\n]>\n<osm>&a;</osm>\n",
        2,
        "DTDs and entities are not allowed",
    ),
    ("gpx.osm", "<?xml version='1.0'?>\n\n<gpx>" + GOOD_NODE + "</gpx>\n", 3, "not an OSM file"),
    ("nothing.osm", _osm(TWO_NODES), 1, "no ways with a highway tag"),
    (
        "private.osm",
        _osm(TWO_NODES, FOOTWAY.replace("/></way>", '/><tag k="access" v="no"/></way>')),
        1,
        "no way one may walk on",
    ),
    ("missing.osm", _osm(TWO_NODES, "", FOOTWAY.replace('"2"', '"3"')), 6, "names node 3"),
    (
        "lat.osm",
        _osm(GOOD_NODE, '<node id="2" lat="95" lon="-96.3"/>', FOOTWAY),
        4,
        "position out of range",
    ),
    (
        "nan.osm",
        _osm(GOOD_NODE, '<node id="2" lat="nan" lon="-96.3"/>', FOOTWAY),
        4,
        "position out of range",
    ),
    (
        "word.osm",
        _osm(GOOD_NODE, '<node id="2" lat="north" lon="-96.3"/>', FOOTWAY),
        4,
        "bad latitude",
    ),
    ("noid.osm", _osm('<node lat="30.61" lon="-96.34"/>'), 3, "a <node> needs an integer id"),
    ("nolat.osm", _osm('<node id="1" lon="-96.34"/>'), 3, "a <node> needs lat and lon"),
    ("twice.osm", _osm(TWO_NODES, GOOD_NODE, FOOTWAY), 5, "node 1 again (first on line 3)"),
    (
        "tag.osm",
        _osm(GOOD_NODE, '<node id="2" lat="30.61" lon="-96.3">', '<tag k="a"/></node>'),
        5,
        "a <tag> needs k and v",
    ),
    (
        "long.osm",
        _osm(TWO_NODES, '<way id="9">' + '<nd ref="1"/>' * 2001 + "</way>"),
        5,
        "way 9 has 2001 nodes (at most 2000)",
    ),
    (
        "far.osm",
        _osm(
            TWO_NODES,
            '<node id="3" lat="31.2" lon="-96.34"/>',
            FOOTWAY.replace('"2"/>', '"2"/><nd ref="3"/>'),
        ),
        5,
        "a campus is at most 50 km across",
    ),
    ("map.pbf", "\x00\x01binary", None, "OSM PBF is not read"),
    ("map.txt", "just words\n", 1, "neither OSM XML nor GeoJSON"),
    ("comma.geojson", '{"type": "FeatureCollection",\n "features": [1,]}\n', 2, "bad JSON"),
    ("deep.geojson", "[" * 100_000, 1, "JSON nested too deeply"),
    (
        "feature.geojson",
        '{"type": "Feature", "geometry": null}\n',
        1,
        "not a GeoJSON FeatureCollection",
    ),
    (
        "list.geojson",
        '{"type": "FeatureCollection", "features": {}}\n',
        1,
        'a FeatureCollection needs a "features" list',
    ),
    (
        "crs.geojson",
        '{"type": "FeatureCollection", "features": [],\n'
        ' "crs": {"type": "name", "properties": {"name": "EPSG:3857"}}}',
        1,
        "WGS 84",
    ),
    (
        "words.geojson",
        _geojson(GOOD_LINE, _line('[["a", "b"], [1, 2]]')),
        4,
        "feature 1: expected positions",
    ),
    (
        "ragged.geojson",
        _geojson(GOOD_LINE, _line("[[1, 2], [1, 2, 3, 4]]")),
        4,
        "feature 1: positions of unequal length",
    ),
    (
        "short.geojson",
        _geojson(GOOD_LINE, GOOD_LINE, _line("[[-96.34, 30.61]]")),
        6,
        "feature 2: expected at least 2 positions",
    ),
    (
        "nan.geojson",
        _geojson(GOOD_LINE, _line("[[-96.34, NaN], [-96.339, 30.61]]")),
        4,
        "position out of range",
    ),
    (
        "lon.geojson",
        _geojson(GOOD_LINE, _line("[[-196.34, 30.61], [-96.339, 30.61]]")),
        4,
        "position out of range",
    ),
    (
        "ring.geojson",
        _geojson(
            GOOD_LINE,
            '{"type": "Feature", "properties": {"building": "yes"},\n "geometry": {"type": '
            '"Polygon", "coordinates": [[[-96.34, 30.61], [-96.339, 30.61], [-96.339, 30.611], '
            "[-96.34, 30.611]]]}}",
        ),
        4,
        "feature 1: a polygon's ring must end where it starts",
    ),
    (
        "digits.geojson",  # more digits than Python turns into an int
        _geojson(
            GOOD_LINE, _line("[[-96.34, 30.61], [-96.339, 30.61]]", '{"x": ' + "9" * 5000 + "}")
        ),
        4,
        "bad JSON: a number of more than 4300 digits",
    ),
    (
        "nogeometry.geojson",
        _geojson(GOOD_LINE, '{"type": "Feature", "properties": {}}'),
        4,
        "feature 1: a feature needs a geometry",
    ),
    (
        "hidden.geojson",  # a property "type": "Feature" hides where the features start
        _geojson(_line("[[-96.34, 30.61]]", '{"type": "Feature"}')),
        1,
        "feature 0: expected at least 2 positions",
    ),
    (
        "nohighway.geojson",
        _geojson(_line("[[-96.34, 30.61], [-96.339, 30.61]]", "{}")),
        1,
        "no ways with a highway tag",
    ),
]


@pytest.mark.parametrize(
    ("name", "text", "line", "message"), BAD_INPUTS, ids=[b[0] for b in BAD_INPUTS]
)
def test_bad_input_is_a_format_error_at_its_line(
    tmp_path: Path, name: str, text: str, line: int | None, message: str
) -> None:
    path = tmp_path / name
    path.write_text(text)
    with pytest.raises(FormatError) as raised:
        load_campus(path)
    error = raised.value
    assert (error.file, error.line) == (str(path), line)
    assert message in str(error)
    where = f"{path}:{line}:" if line is not None else f"{path}:"
    assert str(error).startswith(where)


def test_a_doctype_is_refused_in_any_encoding(tmp_path: Path) -> None:
    # UTF-16 hides "<!DOCTYPE" from a search of the bytes; the file is read as UTF-8 (as
    # OpenStreetMap XML is), so the entity is never expanded.
    named = FOOTWAY.replace("/></way>", '/><tag k="name" v="&a;"/></way>')
    text = "<?xml version='1.0' encoding='UTF-16'?>\n<!DOCTYPE osm [<!ENTITY a 'aaaa'>]>\n"
    path = tmp_path / "utf16.osm"
    path.write_bytes((text + _osm(TWO_NODES, named).split("\n", 1)[1]).encode("utf-16"))
    with pytest.raises(FormatError, match="not UTF-8") as raised:
        load_campus(path)
    assert raised.value.line == 1


def test_a_byte_order_mark_is_no_bad_input(
    tmp_path: Path, files: tuple[Path, Path], campus: Campus
) -> None:
    for form, text in (("osm", CAMPUS_OSM), ("geojson", CAMPUS_GEOJSON)):
        path = tmp_path / f"bom.{form}"
        path.write_bytes(b"\xef\xbb\xbf" + text.encode())
        assert load_campus(path, "Sample campus").campus.model_dump() == campus.model_dump()


@pytest.mark.parametrize("name", ["missing.osm", "crs.geojson", "map.pbf"])
def test_bad_input_exits_2_with_file_and_line(
    tmp_path: Path, name: str, capsys: pytest.CaptureFixture[str]
) -> None:
    _, text, line, message = next(b for b in BAD_INPUTS if b[0] == name)
    path = tmp_path / name
    path.write_text(text)
    out = tmp_path / "out.json"
    commands: list[list[str | Path]] = [
        ["convert", path, "--out", out],
        ["import", path, "--data", tmp_path / "data"],
    ]
    for args in commands:
        code, stdout, err = run(["campus", *args], capsys)
        assert (code, stdout) == (2, "")
        assert err.strip() == err.strip().splitlines()[0]  # one line
        assert err.startswith(f"{path}:{line}: " if line else f"{path}: ") and message in err
    assert not out.exists() and not (tmp_path / "data").exists()


def test_what_is_read_is_bounded(
    tmp_path: Path, files: tuple[Path, Path], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(importing, "MAX_BYTES", 1000)
    with pytest.raises(FormatError, match="file too large"):
        load_campus(files[0])
    monkeypatch.setattr(importing, "MAX_BYTES", 10**8)
    monkeypatch.setattr(osmxml, "MAX_NODES", 10)
    monkeypatch.setattr(geojson, "MAX_NODES", 10)
    with pytest.raises(FormatError, match="more than 10 nodes") as raised:
        load_campus(files[0])
    assert raised.value.line == line_of(CAMPUS_OSM, '<node id="201"')  # the 11th
    with pytest.raises(FormatError, match="more than 10 features") as raised:
        load_campus(files[1])
    assert raised.value.line == 1
    monkeypatch.setattr(geojson, "MAX_NODES", 30)  # passed by the library's ring
    with pytest.raises(FormatError, match="feature 11: more than 30 positions") as raised:
        load_campus(files[1])
    assert raised.value.line == line_of(CAMPUS_GEOJSON, '"id": "way/1020"')
    monkeypatch.setattr(osmxml, "MAX_NODES", 1000)
    monkeypatch.setattr(osmxml, "MAX_CHILDREN", 3)
    with pytest.raises(FormatError, match="more than 3 elements in one") as raised:
        load_campus(files[0])
    assert raised.value.line == line_of(CAMPUS_OSM, '<way id="1001"')  # the first with 4
    with pytest.raises(FormatError, match="no such file"):
        load_campus(tmp_path / "none.osm")
    with pytest.raises(FormatError, match="is a directory"):
        load_campus(tmp_path)


def test_what_the_osm_reader_has_read_goes(tmp_path: Path) -> None:
    # 8 MB of elements that are no node, way or relation: they are dropped as they are read
    # (kept, they took 50 times their size).
    path = tmp_path / "notes.osm"
    path.write_text(_osm(TWO_NODES, *["<note/>"] * 1_500_000, FOOTWAY))
    script = (
        "import resource, sys\n"
        "from vizmo.navigator.importing import load_campus\n"
        "before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss\n"
        "load_campus(sys.argv[1])\n"
        "print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before)\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", script, str(path)],
        capture_output=True,
        text=True,
        timeout=120,
        check=True,
    )
    assert int(done.stdout) < 100_000  # KiB


@pytest.mark.parametrize("form", ["osm", "geojson"])
def test_damaged_maps_give_format_errors_only(form: str) -> None:
    sample = (CAMPUS_OSM if form == "osm" else CAMPUS_GEOJSON).encode()
    name = f"campus.{form}"
    read = osmxml.read_osm if form == "osm" else geojson.read_geojson

    def load(data: bytes) -> None:
        importing.build_campus(read(data, name), "damaged")

    assert_only_format_errors(load, sample, name, examples=300)


def line_of(text: str, part: str) -> int:
    return text[: text.index(part)].count("\n") + 1


def test_samples_are_what_the_module_says() -> None:
    assert CAMPUS_OSM.count("<way ") == 19 and CAMPUS_GEOJSON.count('"type": "Feature"') == 25
