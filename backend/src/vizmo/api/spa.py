"""The web app's pages: the built single-page app (vite's ``frontend/dist``) beside the API.

``index.html`` answers the app's routes (the SPA routes them on the client) and
``render.html`` the render-only page, both ``no-cache`` so that a new build shows at once;
``/assets/*`` have content-hashed names, so they may be cached for good. The folder is looked
at per request: a build made after the server started is served without a restart, and
without one these routes answer 503 saying how to build it. The pages need no login (the app
asks for one), and they are no part of the API (nor of its OpenAPI document)."""

from __future__ import annotations

from pathlib import Path

from starlette.requests import Request
from starlette.responses import FileResponse
from starlette.routing import BaseRoute, Route

from .problems import ApiError, not_found

APP_ROUTES = ("/", "/login", "/workspaces", "/workspaces/{workspace_id}", "/navigator")
INDEX = "index.html"
RENDER = "render.html"
PAGE_CACHE = "no-cache"
ASSET_CACHE = "public, max-age=31536000, immutable"


def _not_built() -> ApiError:
    return ApiError(
        503,
        "frontend_not_built",
        "the web app is not built: build the frontend (make run does, or npm run build in "
        "frontend/), or set VIZMO_FRONTEND to a built dist folder",
    )


def routes(folder: Path) -> list[BaseRoute]:
    """The routes (GET and HEAD) of the pages and assets of the app built into ``folder``:
    plain Starlette routes, not API ones."""

    def built() -> None:
        if not (folder / INDEX).is_file():
            raise _not_built()

    def page(name: str) -> FileResponse:
        built()
        file = folder / name
        if not file.is_file():
            raise _not_built()
        return FileResponse(file, media_type="text/html", headers={"Cache-Control": PAGE_CACHE})

    def app_page(_request: Request) -> FileResponse:
        return page(INDEX)

    def render_page(_request: Request) -> FileResponse:
        return page(RENDER)

    def asset(request: Request) -> FileResponse:
        built()
        name = request.path_params["name"]
        assets = (folder / "assets").resolve()
        try:
            file = (assets / name).resolve()
        except (ValueError, OSError):  # a NUL byte, a name too long
            raise not_found(f"no asset {name!r}") from None
        if not file.is_relative_to(assets) or not file.is_file():
            raise not_found(f"no asset {name!r}")
        return FileResponse(file, headers={"Cache-Control": ASSET_CACHE})

    return [
        *(Route(path, app_page) for path in APP_ROUTES),
        Route("/render", render_page),
        Route("/assets/{name:path}", asset),
    ]
