"""Routes across a campus: shortest or fastest, by one mode or a combination, with
alternatives.

The search runs Dijkstra over states (junction, mode, phase). Going on foot (walking, or a
wheelchair for a wheelchair user) gets a traveller to and from vehicles. A vehicle is boarded
only where a junction allows it (see :mod:`vizmo.navigator.campus`), and only together with a
first way travelled by it, so that a vehicle leg always goes somewhere; it is left where its
junction allows, on foot or straight onto another vehicle allowed there. Each boarding costs a
little (unlocking a bike, fetching the car, waiting for the bus). When the modes asked for
include going on foot, it may be used anywhere; when they do not (say, only the car), it is
allowed only before the first vehicle and after the last (``phase`` 0, 1, 2), so that the
route does use a vehicle. A wheelchair route takes no stairs.

Alternatives are the best route by every combination of the modes asked for (on foot alone,
on foot and each vehicle, all of them), then routes found with the ways of those already
found made dearer, so that they run elsewhere; two routes that share most of their length in
the same modes count as one.
"""

from __future__ import annotations

import heapq
import itertools
from dataclasses import dataclass
from enum import StrEnum

from vizmo.navigator.campus import FOOT, SPEED, VEHICLES, Campus, Junction, Mode, Way

TRANSFER_SECONDS = {Mode.BIKE: 30.0, Mode.CAR: 90.0, Mode.BUS: 180.0}
"""What getting on a vehicle costs: a bike unlocked, a car fetched and parked, half the
bus's headway waited."""
TRANSFER_METRES = 1.0
"""What a change of mode costs a shortest route, so that it changes only to gain."""
DETOUR = 1.5
"""How much dearer the ways of the routes found are made, for an alternative."""
SAME_ROUTE = 0.8
"""Two routes sharing this fraction of their length, mode for mode, count as one."""


class Preference(StrEnum):
    SHORTEST = "shortest"
    FASTEST = "fastest"


class RoutingError(ValueError):
    """A request the campus cannot answer as asked (unknown place, no modes)."""


@dataclass(frozen=True)
class Step:
    """One way travelled, in its direction, by one mode."""

    way: int
    forward: bool
    mode: Mode


@dataclass(frozen=True)
class Leg:
    """A stretch by one mode, from junction to junction."""

    mode: Mode
    steps: tuple[Step, ...]
    start: int
    end: int
    distance: float
    duration: float


@dataclass(frozen=True)
class Route:
    legs: tuple[Leg, ...]
    distance: float
    """Metres travelled."""
    duration: float
    """Seconds, changes of mode included."""

    @property
    def modes(self) -> list[Mode]:
        """The modes used, in the order first used."""
        return list(dict.fromkeys(leg.mode for leg in self.legs))

    def cost(self, preference: Preference) -> float:
        return self.distance if preference is Preference.SHORTEST else self.duration


@dataclass(frozen=True)
class RouteRequest:
    start: str
    """A place id."""
    goal: str
    modes: frozenset[Mode]
    preference: Preference = Preference.FASTEST
    alternatives: int = 1
    wheelchair: bool = False

    @property
    def foot(self) -> Mode:
        """How the traveller goes on foot: by wheelchair when asked for either way."""
        return Mode.WHEELCHAIR if self.wheelchair or Mode.WHEELCHAIR in self.modes else Mode.WALK

    @property
    def vehicles(self) -> frozenset[Mode]:
        return self.modes & frozenset(VEHICLES)

    @property
    def foot_anywhere(self) -> bool:
        return bool(self.modes & frozenset(FOOT))


def way_speed(way: Way, mode: Mode) -> float:
    """m/s of ``mode`` on ``way``: its cruising speed, under the way's limit for vehicles."""
    if mode in VEHICLES and way.speed is not None:
        return min(SPEED[mode], way.speed)
    return SPEED[mode]


State = tuple[int, Mode, int]
"""(junction, mode, phase): phase 0 on foot before any vehicle, 1 on vehicles (changing
straight from one to another), 2 on foot after them; always 0 when going on foot is allowed
anywhere."""


@dataclass(frozen=True)
class _Move:
    """How a state was reached: along a way (``step``) or by a change of mode."""

    before: State
    step: Step | None


class _Search:
    def __init__(
        self,
        campus: Campus,
        request: RouteRequest,
        vehicles: frozenset[Mode],
        foot_anywhere: bool,
        penalty: dict[int, float],
    ) -> None:
        self.campus, self.request = campus, request
        self.vehicles, self.foot_anywhere, self.penalty = vehicles, foot_anywhere, penalty
        self.shortest = request.preference is Preference.SHORTEST

    def _travels(self, way: Way, mode: Mode, forward: bool) -> bool:
        if mode not in way.modes:
            return False
        if mode is Mode.WHEELCHAIR and way.stairs:
            return False
        return not (way.oneway and not forward and mode in VEHICLES)

    def _way_cost(self, way: Way, mode: Mode) -> float:
        length = self.campus.way_lengths[way.id]
        base = length if self.shortest else length / way_speed(way, mode)
        return base * self.penalty.get(way.id, 1.0)

    def _boarding_cost(self, vehicle: Mode) -> float:
        return TRANSFER_METRES if self.shortest else TRANSFER_SECONDS[vehicle]

    def _boardable(self, junction: Junction, mode: Mode, phase: int) -> list[Mode]:
        """The vehicles one may board at a junction, coming on foot (before any vehicle, when
        going on foot is not allowed anywhere) or leaving a vehicle that may be left here."""
        here = self.vehicles & frozenset(junction.transfers)
        if mode is self.request.foot:
            if not self.foot_anywhere and phase != 0:
                return []
        elif mode not in junction.transfers:
            return []
        return sorted(here - {mode})

    def _nexts(self, state: State) -> list[tuple[State, float, Step | None]]:
        """The states one move away, with what the move costs and the way it travels."""
        junction, mode, phase = state
        at = self.campus.junction_by_id[junction]
        boardable = self._boardable(at, mode, phase)
        riding = 0 if self.foot_anywhere else 1
        out: list[tuple[State, float, Step | None]] = []
        for way, forward, other in self.campus.ways_at[junction]:
            if self._travels(way, mode, forward):
                step = Step(way.id, forward, mode)
                out.append(((other, mode, phase), self._way_cost(way, mode), step))
            for vehicle in boardable:
                if self._travels(way, vehicle, forward):
                    cost = self._boarding_cost(vehicle) + self._way_cost(way, vehicle)
                    out.append(((other, vehicle, riding), cost, Step(way.id, forward, vehicle)))
        if mode in VEHICLES and mode in at.transfers:
            out.append(((junction, self.request.foot, 0 if self.foot_anywhere else 2), 0.0, None))
        return out

    def run(self, start: int, goal: int) -> list[_Move] | None:
        """The moves from (start, on foot) to (goal, on foot), or None when none get there."""
        foot = self.request.foot
        first: State = (start, foot, 0)
        done: State = (goal, foot, 0 if self.foot_anywhere else 2)
        best: dict[State, float] = {first: 0.0}
        came: dict[State, _Move] = {}
        order = itertools.count()
        heap: list[tuple[float, int, State]] = [(0.0, next(order), first)]
        while heap:
            cost, _, state = heapq.heappop(heap)
            if state == done:
                return self._moves(came, state)
            if cost > best[state]:
                continue
            for after, added, step in self._nexts(state):
                total = cost + added
                if total < best.get(after, float("inf")):
                    best[after] = total
                    came[after] = _Move(state, step)
                    heapq.heappush(heap, (total, next(order), after))
        return None

    @staticmethod
    def _moves(came: dict[State, _Move], state: State) -> list[_Move]:
        moves = []
        while state in came:
            move = came[state]
            moves.append(move)
            state = move.before
        return moves[::-1]


def _leg(campus: Campus, steps: list[Step], start: int, end: int) -> Leg:
    mode = steps[0].mode
    ways = [campus.way_by_id[s.way] for s in steps]
    distance = sum(campus.way_lengths[w.id] for w in ways)
    duration = sum(campus.way_lengths[w.id] / way_speed(w, mode) for w in ways)
    return Leg(mode, tuple(steps), start, end, distance, duration)


def _route(campus: Campus, start: int, moves: list[_Move]) -> Route:
    """The route of a search's moves: legs split where the mode changes, and the time of
    every boarding added to the duration."""
    legs: list[Leg] = []
    steps: list[Step] = []
    at = leg_start = start
    for move in moves:
        if steps and (move.step is None or move.step.mode is not steps[0].mode):
            legs.append(_leg(campus, steps, leg_start, at))
            steps = []
        if move.step is None:
            continue
        if not steps:
            leg_start = at
        steps.append(move.step)
        way = campus.way_by_id[move.step.way]
        at = way.target if move.step.forward else way.source
    if steps:
        legs.append(_leg(campus, steps, leg_start, at))
    boarding = sum(
        TRANSFER_SECONDS[leg.mode]
        for before, leg in zip([None, *legs], legs, strict=False)
        if leg.mode in VEHICLES and (before is None or before.mode is not leg.mode)
    )
    return Route(
        tuple(legs),
        sum(leg.distance for leg in legs),
        sum(leg.duration for leg in legs) + boarding,
    )


def _overlap(a: Route, b: Route, lengths: dict[int, float]) -> float:
    """The fraction of the shorter route's length that the other travels in the same mode."""
    pairs_a = {(s.way, s.mode) for leg in a.legs for s in leg.steps}
    pairs_b = {(s.way, s.mode) for leg in b.legs for s in leg.steps}
    shared = sum(lengths[way] for way, _ in pairs_a & pairs_b)
    shorter = min(a.distance, b.distance)
    return shared / shorter if shorter > 0 else 1.0


def _mode_sets(request: RouteRequest) -> list[tuple[frozenset[Mode], bool]]:
    """(vehicles, on foot anywhere) of each combination an alternative may keep to."""
    vehicles = sorted(request.vehicles)
    sets = [(request.vehicles, request.foot_anywhere)]
    if request.foot_anywhere:
        sets.append((frozenset(), True))
    sets += [(frozenset({v}), request.foot_anywhere) for v in vehicles]
    return list(dict.fromkeys(sets))


def plan_routes(campus: Campus, request: RouteRequest) -> list[Route]:
    """Up to ``request.alternatives`` routes, the best first; none when the modes asked for
    cannot get from the start to the goal."""
    if not request.modes:
        raise RoutingError("choose at least one mode")
    try:
        start, goal = campus.place(request.start), campus.place(request.goal)
    except KeyError as error:
        raise RoutingError(str(error.args[0])) from None
    found: list[Route] = []

    def search(vehicles: frozenset[Mode], anywhere: bool, penalty: dict[int, float]) -> None:
        moves = _Search(campus, request, vehicles, anywhere, penalty).run(
            start.junction, goal.junction
        )
        if moves is None:
            return
        route = _route(campus, start.junction, moves)
        if all(_overlap(route, other, campus.way_lengths) < SAME_ROUTE for other in found):
            found.append(route)

    for vehicles, anywhere in _mode_sets(request):
        search(vehicles, anywhere, {})
    for base in list(found)[: request.alternatives]:
        penalty = {s.way: DETOUR for leg in base.legs for s in leg.steps}
        search(request.vehicles, request.foot_anywhere, penalty)
    found.sort(key=lambda r: r.cost(request.preference))
    return found[: request.alternatives]
