"""The web app's pages served by the API server: index.html on the SPA routes, render.html on
/render, long-cached assets; a JSON 503 until the frontend is built; the API untouched."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest

import vizmo
from tests import api_support
from tests.api_support import API, Api, error_of, make_app
from vizmo.api import spa
from vizmo.api.settings import Settings

fast_passwords = api_support.fast_passwords
INDEX = b"<!doctype html><title>app</title>"
RENDER = b"<!doctype html><title>render</title>"
SCRIPT = b"console.log('vizmo');"
APP_ROUTES = ["/", "/login", "/workspaces", "/workspaces/0f3a9c", "/navigator"]


@pytest.fixture
def dist(tmp_path: Path) -> Path:
    """A built frontend, as vite lays it out."""
    folder = tmp_path / "dist"
    (folder / "assets").mkdir(parents=True)
    (folder / "index.html").write_bytes(INDEX)
    (folder / "render.html").write_bytes(RENDER)
    (folder / "assets" / "app-1a2b3c.js").write_bytes(SCRIPT)
    return folder


@pytest.fixture
def api(tmp_path: Path, dist: Path, fast_passwords: None) -> Iterator[Api]:
    with Api(make_app(tmp_path / "data", None, frontend=dist)) as started:
        yield started


def test_the_spa_routes_answer_the_app_page(api: Api) -> None:
    client = api.anonymous()
    for route in APP_ROUTES:
        page = client.get(route)
        assert page.status_code == 200, (route, page.text)
        assert page.content == INDEX
        assert page.headers["content-type"].startswith("text/html")
        assert page.headers["cache-control"] == "no-cache"
    render = client.get("/render")
    assert render.status_code == 200 and render.content == RENDER
    assert render.headers["cache-control"] == "no-cache"
    assert client.head("/login").status_code == 200


def test_assets_are_cached_for_good(api: Api) -> None:
    client = api.anonymous()
    asset = client.get("/assets/app-1a2b3c.js")
    assert asset.status_code == 200 and asset.content == SCRIPT
    assert "javascript" in asset.headers["content-type"]
    assert asset.headers["cache-control"] == spa.ASSET_CACHE
    assert "immutable" in spa.ASSET_CACHE
    assert error_of(client.get("/assets/missing.js"), 404)
    assert error_of(client.get("/assets/..%2Findex.html"), 404), "nothing outside assets/"
    assert error_of(client.get("/assets/../render.html"), 404)
    assert error_of(client.get("/assets/a.js%00x"), 404), "a NUL byte is no name"


def test_the_api_keeps_its_routes(api: Api) -> None:
    client = api.anonymous()
    assert client.get(f"{API}/health").json()["status"] == "ok"
    assert error_of(client.get(f"{API}/workspaces"), 401)
    listed = api.admin.get(f"{API}/workspaces")
    assert listed.status_code == 200 and listed.headers["content-type"] == "application/json"
    assert error_of(client.get(f"{API}/nowhere"), 404)
    assert error_of(client.get("/nowhere"), 404)
    assert error_of(client.get("/workspaces/1/extra"), 404)
    paths = client.get(f"{API}/openapi.json").json()["paths"]
    assert not [p for p in paths if not p.startswith(API)], "the pages stay out of the API"


def test_without_a_build_the_pages_say_how_to_make_one(
    tmp_path: Path, fast_passwords: None
) -> None:
    with Api(make_app(tmp_path / "data", None, frontend=tmp_path / "nothing")) as api:
        client = api.anonymous()
        for route in [*APP_ROUTES, "/render", "/assets/app-1a2b3c.js"]:
            refused = error_of(client.get(route), 503)
            assert "make run" in refused["message"], route
        assert client.get(f"{API}/health").status_code == 200


def test_a_build_after_the_start_is_served(
    tmp_path: Path, dist: Path, fast_passwords: None
) -> None:
    later = tmp_path / "later"
    with Api(make_app(tmp_path / "data", None, frontend=later)) as api:
        client = api.anonymous()
        assert error_of(client.get("/"), 503)
        dist.rename(later)
        assert client.get("/").content == INDEX


def test_the_folder_comes_from_the_environment(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    source = Path(vizmo.__file__).resolve().parents[3]
    default = Settings(data=tmp_path).frontend
    assert default == source / "frontend" / "dist"
    assert (default.parent / "package.json").is_file(), "the repository's frontend"
    monkeypatch.setenv("VIZMO_FRONTEND", str(tmp_path / "built"))
    assert Settings.from_environment(tmp_path).frontend == tmp_path / "built"
    monkeypatch.setenv("VIZMO_FRONTEND", "")
    assert Settings.from_environment(tmp_path).frontend == default
