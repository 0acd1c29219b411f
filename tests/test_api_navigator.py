"""The navigator's API on the demo campus, stored in the database (SQLite and PostgreSQL):
campuses, places, routes with directions, a public campus served without a login within a
rate limit, and clear refusals."""

from __future__ import annotations

import io
import itertools
import math
from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from PIL import Image

from tests import api_support
from tests.api_support import API, Api, error_of, make_app
from tests.movies import Mp4Track, decoded_frames, mp4_track, webm_codec
from tests.samples_campus import CAMPUS_GEOJSON, CAMPUS_OSM
from vizmo.api.problems import ApiError
from vizmo.api.rate import RateLimit
from vizmo.api.seeding import seed_campus
from vizmo.navigator.campus import Mode
from vizmo.navigator.demo_campus import demo_campus
from vizmo.navigator.routing import RouteRequest, plan_routes
from vizmo.navigator.scene import MODE_RGB, ROUTE_LIFT, along, route_scene
from vizmo.render import scene_job
from vizmo.store import campuses

fast_passwords = api_support.fast_passwords
database_url = api_support.database_url
CAMPUS = "Demo campus"
ROUTES = f"{API}/navigator/routes"


@pytest.fixture
def app(tmp_path: Path, database_url: str | None, fast_passwords: None) -> Iterator[Api]:
    """The app on each database, the demo campus stored, a public rate of 3 calls at once and
    1 picture drawn."""
    settings = {"public_burst": 3, "public_rate": 1, "public_drawing_burst": 1}
    with Api(make_app(tmp_path / "data", database_url, public_drawing_rate=1, **settings)) as api:
        assert seed_campus(api.app.state.services)
        assert not seed_campus(api.app.state.services)  # once only
        yield api


def test_the_campus_reads_back_from_its_rows_as_it_was_stored(app: Api) -> None:
    with app.app.state.services.db.read() as session:
        stored = campuses.get_campus(session, CAMPUS)
        infos = campuses.campus_infos(session)
    assert stored == demo_campus()
    assert [(i.name, i.public, i.places, i.ways) for i in infos] == [
        (CAMPUS, False, len(stored.places), len(stored.ways))
    ]


def test_places_and_routes_with_directions(app: Api) -> None:
    client = app.token_client("walker")
    listed = client.get(f"{API}/navigator/campuses").json()
    assert [c["name"] for c in listed] == [CAMPUS]
    whole = client.get(f"{API}/navigator/campuses/{CAMPUS}").json()
    assert len(whole["places"]) == 9 and len(whole["ways"]) == len(demo_campus().ways)
    found = client.get(f"{API}/navigator/campuses/{CAMPUS}/places", params={"q": "kyle"}).json()
    assert [p["id"] for p in found] == ["stadium"]

    body = {
        "campus": CAMPUS,
        "start": "library",
        "goal": "stadium",
        "modes": ["walk", "bus"],
        "alternatives": 3,
    }
    response = client.post(ROUTES, json=body)
    assert response.status_code == 200, response.text
    bus, walk = response.json()["routes"]
    assert bus["modes"] == ["walk", "bus"] and walk["modes"] == ["walk"]
    assert bus["duration"] < walk["duration"]
    assert bus["summary"].startswith("Walk and bus: 440 m")
    assert [i["kind"] for i in bus["directions"]] == [
        "depart",
        "depart",
        "board",
        "ride",
        "depart",
        "arrive",
    ]
    assert bus["directions"][3]["text"] == "Ride 2 stops to Stadium Stop (380 m) and get off there"
    legs = bus["legs"]
    assert legs[0]["points"][0] == [100.0, 110.0]  # the Library's entrance
    assert legs[-1]["points"][-1] == [380.0, 225.0]  # the Stadium's
    assert all(a["points"][-1] == b["points"][0] for a, b in itertools.pairwise(legs))

    wheelchair = client.post(ROUTES, json={**body, "goal": "hilltop", "wheelchair": True}).json()
    texts = [i["text"] for i in wheelchair["routes"][0]["directions"]]
    assert "Turn right onto Hill Ramp for 130 m" in texts


def test_bad_requests_say_what_did_not_fit(app: Api) -> None:
    client = app.token_client("walker")
    body = {"campus": CAMPUS, "start": "library", "goal": "stadium", "modes": ["walk"]}
    assert (
        "no place 'moon'"
        in error_of(client.post(ROUTES, json={**body, "goal": "moon"}), 422)["message"]
    )
    assert client.post(ROUTES, json={**body, "modes": []}).status_code == 422
    assert client.post(ROUTES, json={**body, "modes": ["teleport"]}).status_code == 422
    assert client.post(ROUTES, json={**body, "alternatives": 4}).status_code == 422
    missing = client.post(ROUTES, json={**body, "campus": "Elsewhere"})
    assert "no campus 'Elsewhere'" in error_of(missing, 404)["message"]


def test_a_public_campus_needs_no_login_and_keeps_each_client_to_a_rate(app: Api) -> None:
    anonymous = app.anonymous()
    body = {"campus": CAMPUS, "start": "library", "goal": "stadium", "modes": ["walk"]}
    assert error_of(anonymous.post(ROUTES, json=body), 401)["error"] == "not_authenticated"
    assert anonymous.get(f"{API}/navigator/campuses").json() == []
    assert (
        app.token_client("walker")
        .put(f"{API}/navigator/campuses/{CAMPUS}/public", json={"public": True})
        .status_code
        == 403
    )
    made = app.admin.put(f"{API}/navigator/campuses/{CAMPUS}/public", json={"public": True})
    assert made.status_code == 200 and made.json()["public"] is True
    assert [c["name"] for c in anonymous.get(f"{API}/navigator/campuses").json()] == [CAMPUS]
    # Three at once (the burst), then one a minute: the fourth call waits.
    assert [anonymous.post(ROUTES, json=body).status_code for _ in range(3)] == [200] * 3
    limited = anonymous.post(ROUTES, json=body)
    assert error_of(limited, 429)["error"] == "rate_limited"
    assert 1 <= int(limited.headers["Retry-After"]) <= 60
    # A caller who logged in is not held back.
    walker = app.token_client("walker")
    assert walker.post(ROUTES, json=body).status_code == 200
    assert (
        app.admin.put(f"{API}/navigator/campuses/Nowhere/public", json={"public": True}).status_code
        == 404
    )


def test_a_campus_stored_again_is_read_anew(app: Api) -> None:
    client = app.token_client("walker")
    body = {"campus": CAMPUS, "start": "library", "goal": "stadium", "modes": ["walk"]}
    assert client.post(ROUTES, json=body).status_code == 200  # cached now
    renamed = demo_campus()
    renamed.places[0] = renamed.places[0].model_copy(update={"id": "books"})
    with app.app.state.services.db.write() as session:
        campuses.put_campus(session, renamed)
    assert "no place 'library'" in error_of(client.post(ROUTES, json=body), 422)["message"]
    assert client.post(ROUTES, json={**body, "start": "books"}).status_code == 200


def test_the_rate_limit_refills_and_forgets_the_least_recent_client(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    now = [0.0]
    limit = RateLimit(per_minute=60, burst=2, clock=lambda: now[0])
    limit.take("a")
    limit.take("a")
    with pytest.raises(ApiError) as refused:
        limit.take("a")
    assert refused.value.status == 429 and refused.value.headers == {"Retry-After": "1"}
    now[0] = 1.0  # a second later: one call more
    limit.take("a")
    monkeypatch.setattr("vizmo.api.rate.MAX_CLIENTS", 2)
    limit.take("b")
    limit.take("c")  # "a" is the least recently seen: dropped, back with a full bucket
    assert list(limit.buckets) == ["b", "c"]
    with pytest.raises(ValueError, match="calls a minute > 0"):
        RateLimit(per_minute=0, burst=1)
    # A costlier call takes more tokens, at most a full bucket (so it can always be made).
    drawing = RateLimit(per_minute=60, burst=3, clock=lambda: now[0])
    drawing.take("a", cost=2.5)
    with pytest.raises(ApiError) as refused:
        drawing.take("a")
    assert refused.value.headers == {"Retry-After": "1"}  # 0.5 tokens left: 0.5 s to one
    drawing.take("b", cost=10)  # made at once, leaving the bucket 7 tokens in debt
    assert drawing.buckets["b"][0] == -7.0
    with pytest.raises(ApiError) as refused:
        drawing.take("b")
    assert refused.value.headers == {"Retry-After": "8"}


def test_twenty_route_pictures_asked_for_at_once_all_come(app: Api) -> None:
    client = app.token_client("walker")
    body = {"campus": CAMPUS, "start": "library", "goal": "stadium", "modes": ["walk"]}
    sizes = [(160 + 8 * k, 120) for k in range(20)]  # twenty pictures, none from the cache

    def picture(size: tuple[int, int]) -> tuple[int, tuple[int, int]]:
        asked = {**body, "width": size[0], "height": size[1]}
        answer = client.post(f"{ROUTES}/image", json=asked)
        return answer.status_code, Image.open(io.BytesIO(answer.content)).size

    with ThreadPoolExecutor(20) as pool:
        answers = list(pool.map(picture, sizes))
    assert answers == [(200, size) for size in sizes]


def test_a_route_comes_as_a_movie_of_the_traveller_following_it(app: Api) -> None:
    client = app.token_client("walker")
    body = {
        "campus": CAMPUS,
        "start": "library",
        "goal": "stadium",
        "modes": ["walk", "bus"],
        "width": 320,
        "height": 180,
        "fps": 10,
        "seconds": 1.2,
        "format": "webm",
    }
    movie = f"{ROUTES}/movie"
    webm = client.post(movie, json=body)
    assert webm.status_code == 200, webm.text[:300]
    assert webm.headers["content-type"] == "video/webm"
    assert webm_codec(webm.content) == "V_VP9"
    assert client.post(movie, json=body).content == webm.content  # from the cache
    # Behind the traveller, the bus leg ahead of it is in view from the first frame; from
    # above, the whole route.
    first, last = decoded_frames(webm.content, "video/webm", [0.05, 1.15])
    assert _colour_pixels(first, MODE_RGB[Mode.BUS]) > 100
    assert _colour_pixels(first, MODE_RGB[Mode.WALK]) > 20
    assert not np.array_equal(first, last)  # the camera went along
    mp4 = client.post(movie, json={**body, "format": "mp4", "camera": "top", "seconds": None})
    assert mp4.headers["content-type"] == "video/mp4"
    # The route at 50 m a second of movie (4 to 20 s), 10 frames a second.
    distance = client.post(ROUTES, json=body).json()["routes"][0]["distance"]
    assert 200 < distance < 1000
    frames = round(distance / 50 * 10)
    assert mp4_track(mp4.content) == Mp4Track(codec="avc1", width=320, height=180, frames=frames)
    assert client.post(movie, json={**body, "format": "gif"}).status_code == 422
    assert client.post(movie, json={**body, "seconds": 61}).status_code == 422
    too_long = client.post(movie, json={**body, "seconds": 40, "fps": 50})
    assert "more than 1800 frames" in error_of(too_long, 422)["message"]
    # Without a login, a movie counts against the drawing rate: the one picture of the burst.
    app.admin.put(f"{API}/navigator/campuses/{CAMPUS}/public", json={"public": True})
    anonymous = app.anonymous()
    long = anonymous.post(movie, json={**body, "seconds": 30, "fps": 30})  # 900 frames
    assert error_of(long, 422)["message"] == "movies of more than 600 frames need a login"
    assert anonymous.post(movie, json={**body, "fps": 5}).status_code == 200
    refused = anonymous.post(movie, json={**body, "fps": 6})
    assert "too many pictures drawn" in error_of(refused, 429)["message"]


def test_an_admin_imports_a_campus_from_an_osm_extract_or_geojson(app: Api) -> None:
    url = f"{API}/navigator/campuses/Sample"
    osm = CAMPUS_OSM.encode()
    assert app.token_client("walker").put(url, content=osm).status_code == 403
    assert app.anonymous().put(url, content=osm).status_code == 401
    stored = app.admin.put(url, content=osm)
    assert stored.status_code == 200, stored.text[:300]
    assert stored.json() == {
        "name": "Sample",
        "public": False,
        "places": 10,
        "ways": 14,
        "junctions": 13,
        "dropped": {"ways": 1, "places": 1, "unnamed": 1, "footprints": 0},
    }
    walker = app.token_client("walker")
    body = {"campus": "Sample", "start": "evans-library", "goal": "stadium", "modes": ["walk"]}
    found = walker.post(ROUTES, json=body).json()["routes"]
    assert found and found[0]["directions"][-1]["kind"] == "arrive"
    # The same campus from GeoJSON, stored in its place and made public at once.
    again = app.admin.put(
        url, params={"file": "sample.geojson", "public": "true"}, content=CAMPUS_GEOJSON.encode()
    )
    assert again.json()["public"] is True and again.json()["places"] == 10
    names = [c["name"] for c in app.anonymous().get(f"{API}/navigator/campuses").json()]
    assert names == ["Sample"]
    broken = app.admin.put(url, params={"file": "bad.osm"}, content=b"<osm>\n<node id='1'")
    problem = error_of(broken, 422)
    assert problem["error"] == "format_error" and problem["file"] == "bad.osm"
    assert problem["line"] == 2
    assert "no campus" not in walker.post(ROUTES, json=body).text  # the good one is kept


def _top_view(
    document: dict[str, Any], points: np.ndarray, z: float, width: int, height: int
) -> np.ndarray:
    """Where the render page's top view puts points (x, y at height z), in pixels: the scene's
    box (its bounds and boundary) fitted in a 45 degree field of view from above, north up."""
    low, high = np.array(document["bounds"], float)
    (x0, x1), (y0, y1) = document["boundary"]["ranges"][:2]
    low, high = np.minimum(low, [x0, y0, low[2]]), np.maximum(high, [x1, y1, high[2]])
    centre, radius = (low + high) / 2, np.linalg.norm(high - low) / 2
    aspect, half = width / height, math.radians(45) / 2
    distance = radius / math.sin(min(half, math.atan(math.tan(half) * aspect))) * 1.05
    depth = centre[2] + distance - z
    x = (points[:, 0] - centre[0]) / (depth * math.tan(half) * aspect)
    y = (points[:, 1] - centre[1]) / (depth * math.tan(half))
    return np.column_stack([(x + 1) / 2 * width, (1 - y) / 2 * height])


def _near_colour(
    pixels: np.ndarray, x: float, y: float, rgb: tuple[float, float, float], reach: int = 2
) -> bool:
    """Whether a pixel within ``reach`` of (x, y) has the colour (lit a little)."""
    row, column = round(y), round(x)
    patch = pixels[
        max(row - reach, 0) : row + reach + 1, max(column - reach, 0) : column + reach + 1
    ]
    return bool((np.abs(patch - np.array(rgb) * 255).max(axis=2) < 40).any())


def _colour_pixels(png: bytes, rgb: tuple[float, float, float]) -> int:
    """Pixels near a colour (the route's ribbons are lit a little)."""
    pixels = np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(float)
    target = np.array(rgb) * 255
    return int((np.abs(pixels - target).max(axis=2) < 40).sum())


def test_a_route_comes_as_a_picture_in_its_modes_colours(app: Api) -> None:
    client = app.token_client("walker")
    body = {
        "campus": CAMPUS,
        "start": "library",
        "goal": "stadium",
        "modes": ["walk", "bus"],
        "alternatives": 2,
        "width": 640,
        "height": 400,
        "camera": "top",
    }
    image = f"{ROUTES}/image"
    bus = client.post(image, json=body)
    assert bus.status_code == 200, bus.text[:300]
    assert bus.headers["content-type"] == "image/png"
    assert Image.open(io.BytesIO(bus.content)).size == (640, 400)
    walk = client.post(image, json={**body, "route": 1})  # the alternative: walking only
    assert walk.status_code == 200
    blue, green = MODE_RGB[Mode.BUS], MODE_RGB[Mode.WALK]
    assert _colour_pixels(bus.content, blue) > 200 and _colour_pixels(bus.content, green) > 20
    assert _colour_pixels(walk.content, blue) < 20 < _colour_pixels(walk.content, green)
    # Along each leg, projected as the top view sees it, the picture has the leg's colour.
    legs = client.post(ROUTES, json=body).json()["routes"][0]["legs"]
    modes = frozenset({Mode.WALK, Mode.BUS})
    found = plan_routes(demo_campus(), RouteRequest("library", "stadium", modes))
    environment, path = route_scene(demo_campus(), found[0], "library")
    document = scene_job(environment, path=path).document
    pixels = np.asarray(Image.open(io.BytesIO(bus.content)).convert("RGB")).astype(float)
    for leg in legs:
        along_leg = along([tuple(p) for p in leg["points"]], 2.0)
        on_screen = _top_view(document, along_leg, ROUTE_LIFT, 640, 400)
        near = [_near_colour(pixels, x, y, MODE_RGB[Mode(leg["mode"])]) for x, y in on_screen]
        assert np.mean(near) > 0.85, (leg["mode"], np.mean(near))
    assert client.post(image, json=body).content == bus.content  # from the cache
    assert (
        "there are 2 routes"
        in error_of(client.post(image, json={**body, "route": 2}), 404)["message"]
    )
    assert client.post(image, json={**body, "camera": "sideways"}).status_code == 422
    app.admin.put(f"{API}/navigator/campuses/{CAMPUS}/public", json={"public": True})
    anonymous = app.anonymous()
    big = anonymous.post(image, json={**body, "width": 4000})
    assert "need a login" in error_of(big, 422)["message"]
    assert anonymous.post(image, json=body).status_code == 200
