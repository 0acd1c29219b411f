"""The navigator's domain on the demo campus, whose answers are known (see
vizmo.navigator.demo_campus): shortest and fastest differ where they should, a wheelchair
takes the ramp, the bus beats walking, a car-only route walks only to and from the car, the
directions say so, and every route found hangs together."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from vizmo.model import Mesh
from vizmo.navigator.campus import (
    FOOT,
    Campus,
    Junction,
    Mode,
    Place,
    PlaceKind,
    Way,
    search_places,
)
from vizmo.navigator.demo_campus import demo_campus
from vizmo.navigator.directions import Kind, directions, duration_text, metres, summary, turn_words
from vizmo.navigator.routing import Preference, Route, RouteRequest, RoutingError, plan_routes
from vizmo.navigator.scene import (
    BUILDING_RGB,
    PLACE_RGB,
    STEP,
    along,
    prisms,
    route_scene,
    strips,
)

CAMPUS = demo_campus()


def route(
    start: str,
    goal: str,
    *modes: Mode,
    preference: Preference = Preference.FASTEST,
    wheelchair: bool = False,
) -> Route:
    request = RouteRequest(start, goal, frozenset(modes), preference, wheelchair=wheelchair)
    found = plan_routes(CAMPUS, request)
    assert found, f"no route from {start} to {goal}"
    return found[0]


def way_names(found: Route) -> list[str | None]:
    return list(
        dict.fromkeys(CAMPUS.way_by_id[s.way].name for leg in found.legs for s in leg.steps)
    )


def texts(found: Route, start: str, goal: str) -> list[str]:
    return [i.text for i in directions(CAMPUS, found, CAMPUS.place(start), CAMPUS.place(goal))]


def test_places_are_found_by_name_alias_and_prefix() -> None:
    assert [p.id for p in search_places(CAMPUS, "library")][:1] == ["library"]
    assert [p.id for p in search_places(CAMPUS, "eng")] == ["engineering"]
    assert [p.id for p in search_places(CAMPUS, "kyle field")] == ["stadium"]
    assert {p.id for p in search_places(CAMPUS, "stop")} == {
        "library-stop",
        "center-stop",
        "stadium-stop",
    }
    assert search_places(CAMPUS, "  ") == []


def test_a_route_to_where_one_stands_is_no_journey() -> None:
    here = route("library", "library", Mode.WALK)
    assert here.legs == () and here.distance == 0
    assert texts(here, "library", "library") == ["Start at Library", "Arrive at Library"]
    assert summary(here) == "You are there"


def test_a_car_goes_the_short_slow_way_or_the_long_fast_way() -> None:
    shortest = route("west-parking", "north-parking", Mode.CAR, preference=Preference.SHORTEST)
    fastest = route("west-parking", "north-parking", Mode.CAR, preference=Preference.FASTEST)
    assert "Campus Drive" in way_names(shortest) and "North Street" not in way_names(shortest)
    assert way_names(fastest) == ["West Avenue", "North Street"]
    assert shortest.distance < fastest.distance and fastest.duration < shortest.duration
    assert [leg.mode for leg in fastest.legs] == [Mode.CAR]
    assert fastest.distance == pytest.approx(625.0)


def test_a_wheelchair_takes_the_ramp_where_walking_takes_the_stairs() -> None:
    walking = route("library", "hilltop", Mode.WALK, preference=Preference.SHORTEST)
    rolling = route(
        "library", "hilltop", Mode.WALK, preference=Preference.SHORTEST, wheelchair=True
    )
    assert "Hill Stairs" in way_names(walking)
    assert "Hill Ramp" in way_names(rolling) and "Hill Stairs" not in way_names(rolling)
    assert all(not CAMPUS.way_by_id[s.way].stairs for leg in rolling.legs for s in leg.steps)
    assert {leg.mode for leg in rolling.legs} == {Mode.WHEELCHAIR}
    assert walking.distance < rolling.distance
    assert texts(walking, "library", "hilltop")[2] == "Take Hill Stairs for 65 m"


def test_the_bus_is_faster_than_walking_and_walking_comes_as_the_alternative() -> None:
    request = RouteRequest("library", "stadium", frozenset({Mode.WALK, Mode.BUS}), alternatives=3)
    bus, walk = plan_routes(CAMPUS, request)
    assert [leg.mode for leg in bus.legs] == [Mode.WALK, Mode.BUS, Mode.WALK]
    assert [leg.mode for leg in walk.legs] == [Mode.WALK]
    assert bus.duration < walk.duration
    assert texts(bus, "library", "stadium") == [
        "Start at Library",
        "Walk north along Library Walk for 40 m",
        "Board the Campus Loop bus at Library Stop",
        "Ride 2 stops to Stadium Stop (380 m) and get off there",
        "Walk west along Stadium Plaza for 20 m",
        "Arrive at Stadium",
    ]
    assert summary(bus) == f"Walk and bus: 440 m, {duration_text(bus.duration)}"
    shortest = plan_routes(
        CAMPUS, RouteRequest("library", "stadium", frozenset({Mode.WALK}), Preference.SHORTEST)
    )
    assert shortest[0].distance <= bus.distance


def test_a_car_only_route_walks_only_to_and_from_the_car() -> None:
    found = route("library", "stadium", Mode.CAR)
    assert [leg.mode for leg in found.legs] == [Mode.WALK, Mode.CAR, Mode.WALK]
    said = texts(found, "library", "stadium")
    assert "Get in the car at West Parking" in said and "Park at North Parking" in said
    drive = said.index("Get in the car at West Parking") + 1
    assert said[drive].startswith("Drive north along West Avenue")
    assert said[said.index("Park at North Parking") + 1].startswith("Walk south along East Avenue")


def test_bikes_are_taken_and_left_at_racks() -> None:
    found = route("library", "stadium", Mode.WALK, Mode.BIKE)
    assert [leg.mode for leg in found.legs] == [Mode.BIKE]
    said = texts(found, "library", "stadium")
    assert said[1] == "Take a bike at Library entrance"
    assert said[-2] == "Leave the bike at Stadium entrance"


def _tiny(oneway: bool, stairs_only: bool = False) -> Campus:
    """A at (0, 0), B at (100, 0), joined directly by a one-way street (A -> B) or stairs,
    and by a detour through (50, 80)."""
    junctions = [
        Junction(id=0, x=0, y=0, transfers=[Mode.CAR]),
        Junction(id=1, x=100, y=0, transfers=[Mode.CAR]),
        Junction(id=2, x=50, y=80),
    ]
    direct = [Mode.WALK] if stairs_only else [Mode.WALK, Mode.CAR]
    ways = [
        Way(
            id=0, source=0, target=1, modes=direct, name="Direct", oneway=oneway, stairs=stairs_only
        ),
        Way(id=1, source=0, target=2, modes=[Mode.WALK, Mode.CAR], name="Up"),
        Way(id=2, source=2, target=1, modes=[Mode.WALK, Mode.CAR], name="Down"),
    ]
    places = [
        Place(id="a", name="A", kind=PlaceKind.PARKING, junction=0),
        Place(id="b", name="B", kind=PlaceKind.PARKING, junction=1),
    ]
    return Campus(name="tiny", junctions=junctions, ways=ways, places=places)


def test_a_car_and_a_bus_change_where_both_stop_without_walking() -> None:
    junctions = [
        Junction(id=0, x=0, y=0, transfers=[Mode.CAR]),
        Junction(id=1, x=100, y=0, transfers=[Mode.CAR, Mode.BUS]),
        Junction(id=2, x=200, y=0, transfers=[Mode.BUS]),
    ]
    ways = [
        Way(id=0, source=0, target=1, modes=[Mode.CAR], name="Road"),
        Way(id=1, source=1, target=2, modes=[Mode.BUS], name="Busway", line="Line 1"),
    ]
    places = [
        Place(id="home", name="Home", kind=PlaceKind.PARKING, junction=0),
        Place(id="work", name="Work", kind=PlaceKind.BUS_STOP, junction=2),
    ]
    campus = Campus(name="park and ride", junctions=junctions, ways=ways, places=places)
    for modes in ({Mode.CAR, Mode.BUS}, {Mode.WALK, Mode.CAR, Mode.BUS}):
        (found,) = plan_routes(campus, RouteRequest("home", "work", frozenset(modes)))
        assert [leg.mode for leg in found.legs] == [Mode.CAR, Mode.BUS]
    assert plan_routes(campus, RouteRequest("home", "work", frozenset({Mode.CAR}))) == []


def test_asking_for_the_wheelchair_mode_is_asking_for_a_wheelchair() -> None:
    found = route("library", "hilltop", Mode.WHEELCHAIR, preference=Preference.SHORTEST)
    assert "Hill Stairs" not in way_names(found)
    assert {leg.mode for leg in found.legs} == {Mode.WHEELCHAIR}


def test_one_way_streets_hold_for_vehicles_only() -> None:
    campus = _tiny(oneway=True)
    back_by_car = plan_routes(campus, RouteRequest("b", "a", frozenset({Mode.CAR})))[0]
    assert [s.way for leg in back_by_car.legs for s in leg.steps] == [2, 1]
    back_on_foot = plan_routes(campus, RouteRequest("b", "a", frozenset({Mode.WALK})))[0]
    assert [s.way for leg in back_on_foot.legs for s in leg.steps] == [0]


def test_what_cannot_be_answered_is_said() -> None:
    with pytest.raises(RoutingError, match="no place 'nowhere'"):
        plan_routes(CAMPUS, RouteRequest("library", "nowhere", frozenset({Mode.WALK})))
    with pytest.raises(RoutingError, match="at least one mode"):
        plan_routes(CAMPUS, RouteRequest("library", "stadium", frozenset()))
    stairs = _tiny(oneway=False, stairs_only=True)
    campus = stairs.model_copy(update={"ways": stairs.ways[:1]})
    assert (
        plan_routes(campus, RouteRequest("a", "b", frozenset({Mode.WALK}), wheelchair=True)) == []
    )
    with pytest.raises(ValueError, match="way 5 joins a junction that does not exist"):
        Campus(
            name="bad",
            junctions=[],
            ways=[Way(id=5, source=0, target=1, modes=[Mode.WALK])],
            places=[],
        )


def test_words_for_turns_distances_and_times() -> None:
    assert [turn_words(a) for a in (5, 30, -90, 150, -179)] == [
        "continue",
        "bear left",
        "turn right",
        "turn sharp left",
        "make a U-turn",
    ]
    assert [metres(d) for d in (42.4, 225.0, 437.0, 1520.0)] == ["42 m", "230 m", "440 m", "1.5 km"]
    assert [duration_text(s) for s in (0.2, 45, 287, 1500)] == [
        "1 s",
        "45 s",
        "4 min 47 s",
        "25 min",
    ]


PLACES = [p.id for p in CAMPUS.places]
MODE_SETS = st.sets(st.sampled_from(list(Mode)), min_size=1).map(frozenset)


@given(
    start=st.sampled_from(PLACES),
    goal=st.sampled_from(PLACES),
    modes=MODE_SETS,
    preference=st.sampled_from(list(Preference)),
    wheelchair=st.booleans(),
)
def test_every_route_hangs_together(
    start: str, goal: str, modes: frozenset[Mode], preference: Preference, wheelchair: bool
) -> None:
    request = RouteRequest(start, goal, modes, preference, alternatives=3, wheelchair=wheelchair)
    foot = request.foot
    found = plan_routes(CAMPUS, request)
    costs = [r.cost(preference) for r in found]
    assert costs == sorted(costs) and len(found) <= 3
    a, b = CAMPUS.place(start), CAMPUS.place(goal)
    crow = math.dist(
        CAMPUS.junction_by_id[a.junction].point, CAMPUS.junction_by_id[b.junction].point
    )
    for r in found:
        if not request.foot_anywhere and start != goal:  # then a vehicle takes one there
            assert any(leg.mode not in FOOT for leg in r.legs)
        at = a.junction
        for leg in r.legs:
            assert leg.start == at
            assert leg.mode is foot or leg.mode in modes
            if leg.mode not in FOOT:
                assert leg.mode in CAMPUS.junction_by_id[leg.start].transfers
                assert leg.mode in CAMPUS.junction_by_id[leg.end].transfers
            assert leg.steps  # every leg, a vehicle's too, goes somewhere
            for step in leg.steps:
                way = CAMPUS.way_by_id[step.way]
                assert at == (way.source if step.forward else way.target)
                assert step.mode in way.modes and not (wheelchair and way.stairs)
                at = way.target if step.forward else way.source
            assert leg.end == at
        assert at == b.junction
        assert r.distance >= crow - 1e-9
        said = directions(CAMPUS, r, a, b)
        assert said[0].kind is Kind.DEPART and said[-1].kind is Kind.ARRIVE


def test_a_route_becomes_a_scene_with_a_traveller_along_it() -> None:
    found = route("library", "stadium", Mode.WALK, Mode.BUS)
    environment, path = route_scene(CAMPUS, found, "library")
    buildings = [p for p in CAMPUS.places if p.footprint]
    legs = [name for name in environment.meshes if name.startswith("leg")]
    assert len(legs) == len(found.legs) == 3
    # The places in one body a colour, every footprint extruded to its height.
    placed = [m for name, m in environment.meshes.items() if name.startswith("places")]
    assert len(placed) == len({PLACE_RGB.get(p.kind, BUILDING_RGB) for p in buildings}) > 1
    corners = sum(len(p.footprint) - (p.footprint[0] == p.footprint[-1]) for p in buildings)
    assert sum(len(m.vertices) for m in placed) == 2 * corners  # ground and roof rings
    assert max(m.bounds[1][2] for m in placed) == max(p.height for p in buildings)
    assert environment.robots[0].bodies[0].mesh == "traveller.g"
    frames = path.configs[0]
    start, goal = (
        CAMPUS.junction_by_id[CAMPUS.place(p).junction].point for p in ("library", "stadium")
    )
    assert frames[0].tolist() == list(start) and frames[-1].tolist() == list(goal)
    steps = np.hypot(*np.diff(frames, axis=0).T)
    assert steps.max() <= STEP + 1e-9 and len(frames) >= found.distance / STEP
    # A way of no length (two junctions at one point) has no strip, and spoils nothing.
    junctions = list(CAMPUS.junctions)
    first = CAMPUS.ways[0]
    junctions[first.target] = junctions[first.target].model_copy(
        update={"x": junctions[first.source].x, "y": junctions[first.source].y}
    )
    squeezed = CAMPUS.model_copy(update={"junctions": junctions})
    assert strips([[(0.0, 0.0), (0.0, 0.0)], [(1.0, 1.0)]], 3.0, 0.0) is None
    assert route_scene(squeezed, found, "library")[0].meshes["roads.g"].faces.size


def _normals(mesh: Mesh) -> np.ndarray:
    a, b, c = (mesh.vertices[mesh.faces[:, k]] for k in range(3))
    return np.cross(b - a, c - a)


def test_strips_lie_flat_along_their_lines_and_cover_the_outside_of_bends() -> None:
    straight = strips([[(0.0, 0.0), (10.0, 0.0)]], 2.0, 0.5)
    assert straight is not None
    assert straight.bounds.tolist() == [[-1.0, -1.0, 0.5], [11.0, 1.0, 0.5]]
    bend = strips([[(0.0, 0.0), (10.0, 0.0), (10.0, 10.0)]], 2.0, 0.0)
    assert bend is not None and len(bend.faces) == 4
    assert np.all(_normals(bend)[:, 2] > 0)  # facing up, seen from above
    # The bend's outer corner (11, -1) is covered: it lies on a triangle of the strip.
    a, b, c = (bend.vertices[bend.faces[:, k], :2] for k in range(3))
    assert any(np.allclose(v, (11.0, -1.0)) for v in np.concatenate([a, b, c]))


@pytest.mark.parametrize("winding", [1, -1])
def test_prisms_have_a_roof_and_outward_walls_whichever_way_a_footprint_winds(
    winding: int,
) -> None:
    square = [(0.0, 0.0), (4.0, 0.0), (4.0, 4.0), (0.0, 4.0)][::winding]
    ell = [(10.0, 0.0), (16.0, 0.0), (16.0, 2.0), (12.0, 2.0), (12.0, 6.0), (10.0, 6.0)]
    mesh = prisms([square, [*ell, ell[0]][::winding]], [3.0, 0.0])
    assert len(mesh.faces) == (2 + 2 * 4) + (4 + 2 * 6)
    normals = _normals(mesh)
    roofs = np.all(mesh.vertices[mesh.faces][:, :, 2] > 0, axis=1) & (normals[:, 2] != 0)
    assert roofs.sum() == 2 + 4 and np.all(normals[roofs, 2] > 0)
    # Each wall faces away from a point inside its footprint that sees every wall of it.
    walls = ~roofs
    centre = mesh.vertices[mesh.faces[walls]].mean(axis=1)[:, :2]
    inside = np.where(centre[:, :1] < 8, [2.0, 2.0], [11.0, 1.0])
    assert np.all(np.einsum("ij,ij->i", normals[walls, :2], centre - inside) > 0)
    assert mesh.bounds[1][2] == 3.0 and np.isclose(mesh.vertices[12:, 2].max(), 0.1)


def test_points_along_a_polyline_are_evenly_spaced() -> None:
    spaced = along([(0.0, 0.0), (10.0, 0.0), (10.0, 5.0)], 5.0)
    assert spaced.tolist() == [[0, 0], [5, 0], [10, 0], [10, 5]]


def test_a_copy_of_a_campus_works_out_its_lookups_anew() -> None:
    campus = demo_campus()
    first = campus.ways[0]
    assert campus.ways_at[first.source][0][0] == first and campus.junction_by_id  # cached
    junctions = list(campus.junctions)
    junctions[first.source] = junctions[first.source].model_copy(update={"x": -999.0})
    moved = campus.model_copy(update={"junctions": junctions, "ways": campus.ways[1:]})
    assert moved.junction_by_id[first.source].x == -999.0
    assert first.id not in moved.way_lengths
    assert all(way.id != first.id for way, _, _ in moved.ways_at[first.source])
    assert campus.junction_by_id[first.source].x != -999.0  # the original keeps its own
