"""The campus navigator's API: the campuses, their places, and routes between places by the
modes and preference asked for, with turn-by-turn directions. A campus an administrator made
public is served without a login, each client within a rate limit; the others need one."""

from __future__ import annotations

import asyncio
from typing import Annotated

from fastapi import APIRouter, Depends, Query, Request, Response
from pydantic import BaseModel, Field

from vizmo.api.auth import AdminDep, identify
from vizmo.api.pictures import drawn
from vizmo.api.problems import ApiError, not_authenticated, not_found
from vizmo.api.rate import RateLimit
from vizmo.api.services import Services, get_services
from vizmo.navigator.campus import Campus, Mode, Place, Point, search_places
from vizmo.navigator.directions import Kind, directions, summary
from vizmo.navigator.routing import Preference, Route, RouteRequest, RoutingError, plan_routes
from vizmo.navigator.scene import leg_points, route_scene
from vizmo.render import View, scene_job
from vizmo.render.job import MAX_SIDE, Camera
from vizmo.store import campuses

router = APIRouter(prefix="/navigator", tags=["navigator"])
ServicesDep = Annotated[Services, Depends(get_services)]
PUBLIC_RATE = "navigator public rate"
PUBLIC_SIDE = 1920
"""The largest side of a picture drawn for a caller without a login (the renderer is
shared: larger ones are for callers who logged in)."""
"""The services cache key of the public rate limit."""


class CampusSummary(BaseModel):
    name: str
    public: bool = Field(description="served without a login")
    places: int
    ways: int


class RoutesRequest(BaseModel):
    campus: str
    start: str = Field(description="a place id")
    goal: str = Field(description="a place id")
    modes: list[Mode] = Field(
        min_length=1, description="what may be used; going on foot gets one to and from vehicles"
    )
    preference: Preference = Preference.FASTEST
    alternatives: int = Field(default=1, ge=1, le=3)
    wheelchair: bool = Field(default=False, description="on foot by wheelchair: no stairs")


class LegOut(BaseModel):
    mode: Mode
    distance: float = Field(description="metres")
    duration: float = Field(description="seconds")
    points: list[Point] = Field(description="the leg's polyline, metres in the campus frame")


class InstructionOut(BaseModel):
    kind: Kind
    text: str
    mode: Mode | None
    distance: float
    point: Point


class RouteOut(BaseModel):
    summary: str = Field(description="e.g. 'Walk and bus: 440 m, 4 min 47 s'")
    distance: float = Field(description="metres")
    duration: float = Field(description="seconds, changes of mode included")
    modes: list[Mode]
    legs: list[LegOut]
    directions: list[InstructionOut]


class RoutesResponse(BaseModel):
    routes: list[RouteOut] = Field(
        description="the best first; none when the modes cannot get there"
    )


class PublicRequest(BaseModel):
    public: bool


def _rate(services: Services) -> RateLimit:
    limit = services.cache.get(PUBLIC_RATE)
    if limit is None:  # two first calls at once: setdefault keeps one of their limits
        made = RateLimit(services.settings.public_rate, services.settings.public_burst)
        limit = services.cache.setdefault(PUBLIC_RATE, made)
    found: RateLimit = limit
    return found


def _summary(info: campuses.CampusInfo) -> CampusSummary:
    return CampusSummary(name=info.name, public=info.public, places=info.places, ways=info.ways)


def _campus(services: Services, request: Request, name: str) -> Campus:
    """The campus, for a caller who logged in or, when it is public, for anyone within the
    rate limit. Without a login a private campus is as one that does not exist: 401."""
    return _versioned_campus(services, request, name)[0]


def _versioned_campus(services: Services, request: Request, name: str) -> tuple[Campus, str]:
    """:func:`_campus`, and a tag of the version stored (what a picture of it is cached by)."""
    with services.db.read() as session:
        version = campuses.campus_version(session, name)
    if identify(services, request) is None:
        if version is None or not version.public:
            raise not_authenticated()
        _rate(services).take(request.client.host if request.client else "unknown")
    elif version is None:
        raise not_found(f"no campus {name!r}")
    key = f"campus:{name}"
    cached = services.cache.get(key)
    if cached is None or cached[0] != version.stored:
        with services.db.read() as session:
            campus = campuses.get_campus(session, name)
        if campus is None:  # replaced or deleted meanwhile
            raise not_found(f"no campus {name!r}")
        cached = (version.stored, campus)
        services.cache[key] = cached
    found: Campus = cached[1]
    row, stored = version.stored
    return found, f"{row}@{stored.isoformat()}"


@router.get(
    "/campuses", summary="The campuses: those public, and all of them to a caller who logged in"
)
def list_campuses(request: Request, services: ServicesDep) -> list[CampusSummary]:
    caller = identify(services, request)
    with services.db.read() as session:
        infos = campuses.campus_infos(session)
    return [_summary(i) for i in infos if caller is not None or i.public]


@router.get("/campuses/{name}", summary="A campus whole: its junctions, ways and places")
def get_campus(name: str, request: Request, services: ServicesDep) -> Campus:
    return _campus(services, request, name)


@router.get("/campuses/{name}/places", summary="Places by name or alias (?q=)")
def find_places(
    name: str,
    request: Request,
    services: ServicesDep,
    q: Annotated[str, Query(min_length=1, max_length=200)],
) -> list[Place]:
    return search_places(_campus(services, request, name), q)


@router.put("/campuses/{name}/public", summary="Serve a campus without a login, or stop (admin)")
def set_public(
    name: str, body: PublicRequest, _admin: AdminDep, services: ServicesDep
) -> CampusSummary:
    with services.db.write() as session:
        if not campuses.set_public(session, name, body.public):
            raise not_found(f"no campus {name!r}")
        info = next(i for i in campuses.campus_infos(session) if i.name == name)
    return _summary(info)


def _route_out(campus: Campus, route: Route, start: Place, goal: Place) -> RouteOut:
    legs = []
    for leg in route.legs:
        points = leg_points(campus, leg.start, leg.steps)
        legs.append(
            LegOut(mode=leg.mode, distance=leg.distance, duration=leg.duration, points=points)
        )
    told = [
        InstructionOut(kind=i.kind, text=i.text, mode=i.mode, distance=i.distance, point=i.point)
        for i in directions(campus, route, start, goal)
    ]
    return RouteOut(
        summary=summary(route),
        distance=route.distance,
        duration=route.duration,
        modes=route.modes,
        legs=legs,
        directions=told,
    )


def _planned(campus: Campus, body: RoutesRequest) -> list[Route]:
    asked = RouteRequest(
        start=body.start,
        goal=body.goal,
        modes=frozenset(body.modes),
        preference=body.preference,
        alternatives=body.alternatives,
        wheelchair=body.wheelchair,
    )
    try:
        return plan_routes(campus, asked)
    except RoutingError as error:
        raise ApiError(422, "invalid", str(error)) from None


@router.post("/routes", summary="Routes from one place to another, with directions")
def routes(body: RoutesRequest, request: Request, services: ServicesDep) -> RoutesResponse:
    campus = _campus(services, request, body.campus)
    found = _planned(campus, body)
    start, goal = campus.place(body.start), campus.place(body.goal)
    return RoutesResponse(routes=[_route_out(campus, r, start, goal) for r in found])


class RouteImageRequest(RoutesRequest):
    route: int = Field(default=0, ge=0, le=2, description="which route found: 0 the best")
    width: int = Field(default=1280, ge=1, le=MAX_SIDE)
    height: int = Field(default=720, ge=1, le=MAX_SIDE)
    camera: Camera = Field(default="top", description="a preset view")


@router.post(
    "/routes/image",
    summary="A PNG of a route on the campus in 3D: the legs in their modes' colours, the "
    "traveller's trail; the same request is answered from a cache",
    response_class=Response,
    responses={200: {"content": {"image/png": {}}}},
)
async def route_image(body: RouteImageRequest, request: Request, services: ServicesDep) -> Response:
    """Async, so that a request waiting for its picture holds no worker thread."""
    campus, version = await asyncio.to_thread(_versioned_campus, services, request, body.campus)
    if max(body.width, body.height) > PUBLIC_SIDE and identify(services, request) is None:
        raise ApiError(422, "invalid", f"pictures larger than {PUBLIC_SIDE} px a side need a login")
    key = f"route {version} {body.model_dump_json()}"
    png = services.pictures.get(key)
    if png is None:
        found = await asyncio.to_thread(_planned, campus, body)
        if body.route >= len(found):
            raise not_found(f"there are {len(found)} routes by these modes")
        try:
            environment, path = await asyncio.to_thread(
                route_scene, campus, found[body.route], body.start
            )
        except ValueError as error:  # an outline trimesh cannot extrude
            raise ApiError(422, "invalid", f"the campus cannot be drawn: {error}") from None
        view = View(body.width, body.height, body.camera, roadmap=False, grid=False)
        job = await asyncio.to_thread(scene_job, environment, path=path, view=view)
        png = await drawn(services, job)
        services.pictures.put(key, png)
    return Response(png, media_type="image/png")
