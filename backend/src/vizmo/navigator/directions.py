"""Turn-by-turn directions from a route's geometry: where to head, each turn onto a named
way (by the angle between the way in and the way out), stairs, getting on and off vehicles
(the bus by its line and stops), distances, and the arrival."""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum

from vizmo.navigator.campus import VEHICLES, Campus, Mode, Place, Point
from vizmo.navigator.routing import Leg, Route, Step

VERB = {
    Mode.WALK: "Walk",
    Mode.WHEELCHAIR: "Go",
    Mode.BIKE: "Cycle",
    Mode.CAR: "Drive",
    Mode.BUS: "Ride",
}
COMPASS = ["east", "northeast", "north", "northwest", "west", "southwest", "south", "southeast"]
SPLIT_TURN = 45.0
"""A bend of at least this many degrees within one street is a turn of its own."""


class Kind(StrEnum):
    DEPART = "depart"
    CONTINUE = "continue"
    TURN = "turn"
    STAIRS = "stairs"
    BOARD = "board"
    RIDE = "ride"
    ALIGHT = "alight"
    ARRIVE = "arrive"


@dataclass(frozen=True)
class Instruction:
    kind: Kind
    text: str
    mode: Mode | None
    distance: float
    """Metres of the stretch it describes (0 for a change of mode or the arrival)."""
    point: Point
    """Where it applies."""


@dataclass(frozen=True)
class _Stretch:
    """Consecutive steps along one named way, without a turn between them."""

    name: str | None
    stairs: bool
    points: list[Point]
    distance: float

    @property
    def heading_in(self) -> float:
        return _heading(self.points[0], self.points[1])

    @property
    def heading_out(self) -> float:
        return _heading(self.points[-2], self.points[-1])


def _heading(a: Point, b: Point) -> float:
    """Degrees counter-clockwise from east."""
    return math.degrees(math.atan2(b[1] - a[1], b[0] - a[0]))


def compass(heading: float) -> str:
    return COMPASS[round(heading / 45.0) % 8]


def turn_words(turn: float) -> str:
    """The words of a change of heading (degrees, left positive): 'turn left', 'bear right'..."""
    side = "left" if turn > 0 else "right"
    size = abs(turn)
    if size < 20:
        return "continue"
    if size < 45:
        return f"bear {side}"
    if size < 135:
        return f"turn {side}"
    if size < 170:
        return f"turn sharp {side}"
    return "make a U-turn"


def _turn(before: float, after: float) -> float:
    return (after - before + 180.0) % 360.0 - 180.0


def metres(distance: float) -> str:
    if distance < 100:
        return f"{round(distance)} m"
    if distance < 1000:
        return f"{int(distance / 10 + 0.5) * 10} m"  # halves up, not to even
    return f"{distance / 1000:.1f} km"


def duration_text(seconds: float) -> str:
    whole = max(round(seconds), 1)
    if whole < 60:
        return f"{whole} s"
    if whole < 600:
        return f"{whole // 60} min {whole % 60} s"
    return f"{round(seconds / 60)} min"


def _stretches(campus: Campus, steps: tuple[Step, ...]) -> list[_Stretch]:
    out: list[_Stretch] = []
    for step in steps:
        way = campus.way_by_id[step.way]
        points = campus.way_points(way, step.forward)
        length = campus.way_length(way)
        if out:
            last = out[-1]
            same = last.name == way.name and last.stairs == way.stairs
            if same and abs(_turn(last.heading_out, _heading(points[0], points[1]))) < SPLIT_TURN:
                out[-1] = _Stretch(
                    last.name, last.stairs, last.points + points[1:], last.distance + length
                )
                continue
        out.append(_Stretch(way.name, way.stairs, points, length))
    return out


def _along(stretch: _Stretch) -> str:
    return f"along {stretch.name}" if stretch.name else "along the path"


def _onto(stretch: _Stretch) -> str:
    return f"onto {stretch.name}" if stretch.name else "onto the path"


def _moving(campus: Campus, leg: Leg) -> list[Instruction]:
    """The instructions of a leg on foot, by bike or by car: its first heading (every leg
    starts afresh: a change of mode comes between two legs), then a turn at every change of
    way."""
    out: list[Instruction] = []
    heading: float | None = None
    for stretch in _stretches(campus, leg.steps):
        start = stretch.points[0]
        if stretch.stairs:
            kind, text = Kind.STAIRS, f"Take {stretch.name or 'the stairs'}"
        elif heading is None:
            kind = Kind.DEPART
            text = f"{VERB[leg.mode]} {compass(stretch.heading_in)} {_along(stretch)}"
        else:
            words = turn_words(_turn(heading, stretch.heading_in))
            kind = Kind.CONTINUE if words == "continue" else Kind.TURN
            text = f"{words[0].upper()}{words[1:]} {_onto(stretch)}"
        out.append(
            Instruction(
                kind, f"{text} for {metres(stretch.distance)}", leg.mode, stretch.distance, start
            )
        )
        heading = stretch.heading_out
    return out


def _junction_name(campus: Campus, junction: int) -> str:
    found = campus.junction_by_id[junction]
    return found.name or f"the corner at ({found.x:.0f}, {found.y:.0f})"


def _bus(campus: Campus, leg: Leg) -> Instruction:
    stops = 0
    line = None
    for step in leg.steps:
        way = campus.way_by_id[step.way]
        line = line or way.line
        end = campus.junction_by_id[way.target if step.forward else way.source]
        stops += Mode.BUS in end.transfers
    where = _junction_name(campus, leg.end)
    count = f"{stops} stop{'s' if stops != 1 else ''}"
    text = f"Ride {count} to {where} ({metres(leg.distance)}) and get off there"
    start = campus.junction_by_id[leg.start].point
    return Instruction(Kind.RIDE, text, Mode.BUS, leg.distance, start)


def _board(campus: Campus, leg: Leg) -> Instruction:
    where = _junction_name(campus, leg.start)
    if leg.mode is Mode.BUS:
        first = campus.way_by_id[leg.steps[0].way]
        text = (
            f"Board the {first.line} bus at {where}" if first.line else f"Board the bus at {where}"
        )
    elif leg.mode is Mode.CAR:
        text = f"Get in the car at {where}"
    else:
        text = f"Take a bike at {where}"
    return Instruction(Kind.BOARD, text, leg.mode, 0.0, campus.junction_by_id[leg.start].point)


def _alight(campus: Campus, leg: Leg) -> Instruction:
    where = _junction_name(campus, leg.end)
    text = f"Park at {where}" if leg.mode is Mode.CAR else f"Leave the bike at {where}"
    return Instruction(Kind.ALIGHT, text, leg.mode, 0.0, campus.junction_by_id[leg.end].point)


def directions(campus: Campus, route: Route, start: Place, goal: Place) -> list[Instruction]:
    """The route told step by step, from leaving ``start`` to arriving at ``goal``."""
    out = [
        Instruction(
            Kind.DEPART,
            f"Start at {start.name}",
            None,
            0.0,
            campus.junction_by_id[start.junction].point,
        )
    ]
    for leg in route.legs:
        if leg.mode in VEHICLES:
            out.append(_board(campus, leg))
        if leg.mode is Mode.BUS:
            out.append(_bus(campus, leg))
            continue
        out += _moving(campus, leg)
        if leg.mode in VEHICLES:
            out.append(_alight(campus, leg))
    end = campus.junction_by_id[goal.junction].point
    out.append(Instruction(Kind.ARRIVE, f"Arrive at {goal.name}", None, 0.0, end))
    return out


def summary(route: Route) -> str:
    """'Walk and bus: 440 m, 4 min 47 s'."""
    modes = [m.value for m in route.modes]
    if not modes:
        return "You are there"
    named = modes[0] if len(modes) == 1 else ", ".join(modes[:-1]) + " and " + modes[-1]
    return f"{named.capitalize()}: {metres(route.distance)}, {duration_text(route.duration)}"
