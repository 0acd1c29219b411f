"""The campus navigator's API: the campuses, their places, and routes between places by the
modes and preference asked for, with turn-by-turn directions. A campus an administrator made
public is served without a login, each client within a rate limit; the others need one."""

from __future__ import annotations

import asyncio
from collections.abc import Callable
from typing import Annotated, Literal

import numpy as np
from fastapi import APIRouter, Depends, Query, Request, Response
from fastapi import Path as FastApiPath
from pydantic import BaseModel, Field, model_validator

from vizmo.api.auth import AdminDep, identify
from vizmo.api.pictures import drawn
from vizmo.api.problems import ApiError, not_authenticated, not_found
from vizmo.api.rate import RateLimit, client_of, rate_limit
from vizmo.api.services import Services, get_services
from vizmo.navigator.campus import Campus, Mode, Place, Point, search_places
from vizmo.navigator.directions import Kind, directions, summary
from vizmo.navigator.importing import build_campus, parse_map
from vizmo.navigator.osmtags import NAME_LENGTH
from vizmo.navigator.routing import Preference, Route, RouteRequest, RoutingError, plan_routes
from vizmo.navigator.scene import leg_points, route_scene
from vizmo.render import View, scene_job
from vizmo.render.follow import chase_cameras
from vizmo.render.job import (
    MAX_MOVIE_FRAMES,
    MAX_SIDE,
    MEDIA_TYPES,
    Camera,
    Movie,
    MovieFormat,
    RenderJob,
)
from vizmo.store import campuses

router = APIRouter(prefix="/navigator", tags=["navigator"])
ServicesDep = Annotated[Services, Depends(get_services)]
PUBLIC_RATE, DRAWING_RATE = "navigator public rate", "navigator public drawing rate"
"""The services cache keys of the public rate limits: of calls, and of pictures drawn."""
MOVIE_FRAMES_A_PICTURE = 25
"""A movie's frames (of 960x540) that count as one picture against the drawing rate limit."""
PUBLIC_SIDE = 1920
"""The largest side of a picture drawn for a caller without a login (the renderer is
shared: larger ones are for callers who logged in)."""
MOVIE_SPEED, MOVIE_SECONDS = 50.0, (4.0, 20.0)
"""Metres of route a movie shows a second when no length is asked for, and the shortest and
longest it then lasts."""
PUBLIC_MOVIE_FRAMES = 600
"""The most frames of a movie drawn for a caller without a login."""
FOLLOW_BACK, FOLLOW_HEIGHT, FOLLOW_AHEAD = 70.0, 55.0, 20.0
"""Where a movie's camera follows the traveller from: metres behind, above, and looked ahead."""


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


def _public_rate(services: Services) -> RateLimit:
    """The limit on calls to a public campus without a login, per client."""
    settings = services.settings
    return rate_limit(
        services, PUBLIC_RATE, settings.public_rate, settings.public_burst, "requests"
    )


def _drawing_rate(services: Services) -> RateLimit:
    """The limit on pictures drawn for callers without a login, per client."""
    settings = services.settings
    per_minute, burst = settings.public_drawing_rate, settings.public_drawing_burst
    return rate_limit(services, DRAWING_RATE, per_minute, burst, "pictures drawn")


def _summary(info: campuses.CampusInfo) -> CampusSummary:
    return CampusSummary(name=info.name, public=info.public, places=info.places, ways=info.ways)


def _campus(services: Services, request: Request, name: str) -> Campus:
    """The campus, for a caller who logged in or, when it is public, for anyone within the
    rate limit. Without a login a private campus is as one that does not exist: 401."""
    return _versioned_campus(services, request, name)[0]


def _versioned_campus(services: Services, request: Request, name: str) -> tuple[Campus, str, bool]:
    """:func:`_campus`, a tag of the version stored (what a picture of it is cached by), and
    whether the caller is anonymous."""
    with services.db.read() as session:
        version = campuses.campus_version(session, name)
    anonymous = identify(services, request) is None
    if anonymous:
        if version is None or not version.public:
            raise not_authenticated()
        _public_rate(services).take(client_of(request))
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
    return found, f"{row}@{stored.isoformat()}", anonymous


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


class CampusImported(CampusSummary):
    junctions: int
    dropped: dict[str, int] = Field(
        description="what was left out: ways and places off the walkable network, unnamed "
        "buildings, outlines that make no footprint"
    )


MAP_BODY = {
    "requestBody": {
        "required": True,
        "content": {
            "application/xml": {"schema": {"type": "string", "format": "binary"}},
            "application/geo+json": {"schema": {"type": "string", "format": "binary"}},
        },
    }
}


@router.put(
    "/campuses/{name}",
    summary="Store a campus imported from an OpenStreetMap .osm extract or a GeoJSON file "
    "(the request's body), in place of one of that name (admin)",
    openapi_extra=MAP_BODY,
)
async def import_campus(
    name: Annotated[str, FastApiPath(min_length=1, max_length=NAME_LENGTH)],
    request: Request,
    _admin: AdminDep,
    services: ServicesDep,
    file: Annotated[
        str, Query(min_length=1, max_length=255, description="the file's name, for its format")
    ] = "campus.osm",
    public: Annotated[bool, Query(description="serve it without a login")] = False,
) -> CampusImported:
    """Async, so that the upload is read without a worker thread; the import and the store
    run on one."""
    data = await request.body()

    def stored() -> CampusImported:
        imported = build_campus(parse_map(data, file), name)  # a FormatError is a 422
        with services.db.write() as session:
            campuses.put_campus(session, imported.campus, public=public)
        campus = imported.campus
        return CampusImported(
            name=campus.name,
            public=public,
            places=len(campus.places),
            ways=len(campus.ways),
            junctions=len(campus.junctions),
            dropped=imported.dropped,
        )

    return await asyncio.to_thread(stored)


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


class RouteDrawingRequest(RoutesRequest):
    route: int = Field(default=0, ge=0, le=2, description="which route found: 0 the best")
    width: int = Field(default=1280, ge=1, le=MAX_SIDE)
    height: int = Field(default=720, ge=1, le=MAX_SIDE)

    def needs_login(self) -> str | None:
        """Why the renderer, which is shared, draws this only for a caller who logged in."""
        if max(self.width, self.height) > PUBLIC_SIDE:
            return f"pictures larger than {PUBLIC_SIDE} px a side need a login"
        return None


class RouteImageRequest(RouteDrawingRequest):
    camera: Camera = Field(default="top", description="a preset view")


class RouteMovieRequest(RouteDrawingRequest):
    width: int = Field(default=960, ge=16, le=1920)
    height: int = Field(default=540, ge=16, le=1080)
    format: MovieFormat = "mp4"
    fps: int = Field(default=25, ge=1, le=60)
    seconds: float | None = Field(
        default=None,
        gt=0,
        le=60,
        description=f"how long the movie lasts; by default {MOVIE_SPEED:g} m of route a second, "
        f"{MOVIE_SECONDS[0]:g} to {MOVIE_SECONDS[1]:g} s",
    )
    camera: Camera | Literal["follow"] = Field(
        default="follow",
        description="'follow': behind the traveller and above it; or a preset view of the whole",
    )
    antialias: bool = Field(
        default=False,
        description="4x multisampling: smoother edges, about 1.3x the time to draw",
    )

    @model_validator(mode="after")
    def _frames_fit(self) -> RouteMovieRequest:
        if self.most_frames > MAX_MOVIE_FRAMES:
            raise ValueError(f"fps x seconds makes more than {MAX_MOVIE_FRAMES} frames")
        return self

    @property
    def most_frames(self) -> int:
        """The frames the movie may have, whatever the route's length."""
        return round(self.fps * (self.seconds or MOVIE_SECONDS[1]))

    def needs_login(self) -> str | None:
        if self.most_frames > PUBLIC_MOVIE_FRAMES:
            return f"movies of more than {PUBLIC_MOVIE_FRAMES} frames need a login"
        return super().needs_login()


def _pictures_worth(job: RenderJob) -> float:
    """What drawing a job counts against the drawing rate limit: 1 for a picture; for a
    movie, besides, 1 per :data:`MOVIE_FRAMES_A_PICTURE` frames of 960x540."""
    if job.movie is None:
        return 1.0
    pixels = job.view.width * job.view.height / (960 * 540)
    return 1.0 + len(job.movie.frames) * pixels / MOVIE_FRAMES_A_PICTURE


async def _route_drawn(
    body: RouteDrawingRequest,
    request: Request,
    services: Services,
    job_of: Callable[[Campus, Route], RenderJob],
) -> bytes:
    """The picture or movie ``job_of`` makes of the route asked for, drawn or from the cache;
    one drawn for a caller without a login counts against the drawing rate limit."""
    found_campus = await asyncio.to_thread(_versioned_campus, services, request, body.campus)
    campus, version, anonymous = found_campus
    refusal = body.needs_login() if anonymous else None
    if refusal is not None:
        raise ApiError(422, "invalid", refusal)
    key = f"route {version} {type(body).__name__} {body.model_dump_json()}"
    found_before = services.pictures.get(key)
    if found_before is not None:
        return found_before
    found = await asyncio.to_thread(_planned, campus, body)
    if body.route >= len(found):
        raise not_found(f"there are {len(found)} routes by these modes")
    try:
        job = await asyncio.to_thread(job_of, campus, found[body.route])
    except ValueError as error:  # a scene the document cannot describe
        raise ApiError(422, "invalid", f"the campus cannot be drawn: {error}") from None
    if anonymous:
        _drawing_rate(services).take(client_of(request), _pictures_worth(job))
    picture = await drawn(services, job)
    services.pictures.put(key, picture)
    return picture


@router.post(
    "/routes/image",
    summary="A PNG of a route on the campus in 3D: the legs in their modes' colours, the "
    "traveller's trail; the same request is answered from a cache",
    response_class=Response,
    responses={200: {"content": {"image/png": {}}}},
)
async def route_image(body: RouteImageRequest, request: Request, services: ServicesDep) -> Response:
    """Async, so that a request waiting for its picture holds no worker thread."""

    def job_of(campus: Campus, route: Route) -> RenderJob:
        environment, path = route_scene(campus, route, body.start)
        view = View(body.width, body.height, body.camera, roadmap=False, grid=False)
        return scene_job(environment, path=path, view=view)

    return Response(await _route_drawn(body, request, services, job_of), media_type="image/png")


@router.post(
    "/routes/movie",
    summary="An MP4 (H.264) or WebM (VP9) of a route being followed on the campus in 3D; the "
    "same request is answered from a cache",
    response_class=Response,
    responses={200: {"content": {"video/mp4": {}, "video/webm": {}}}},
)
async def route_movie(body: RouteMovieRequest, request: Request, services: ServicesDep) -> Response:
    def job_of(campus: Campus, route: Route) -> RenderJob:
        low, high = MOVIE_SECONDS
        seconds = body.seconds or min(max(route.distance / MOVIE_SPEED, low), high)
        count = max(2, round(seconds * body.fps))
        environment, path = route_scene(campus, route, body.start, frames=count)
        preset = None if body.camera == "follow" else body.camera
        view = View(body.width, body.height, preset, roadmap=False, ghosts=False, grid=False)
        cameras = None
        if body.camera == "follow":
            track = np.column_stack([path.configs[0], np.zeros(count)])
            cameras = chase_cameras(
                track, back=FOLLOW_BACK, height=FOLLOW_HEIGHT, ahead=FOLLOW_AHEAD, window=body.fps
            )
        movie = Movie(body.format, body.fps, tuple(range(count)), cameras, body.antialias)
        return scene_job(environment, path=path, view=view, movie=movie)

    movie = await _route_drawn(body, request, services, job_of)
    return Response(movie, media_type=MEDIA_TYPES[body.format])
