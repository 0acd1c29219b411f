"""The FastAPI app: routes under ``/api/v1`` (OpenAPI at ``/api/v1/openapi.json``, docs at
``/api/v1/docs``), the workspace WebSocket, the web app's pages, and what happens on start:
migrate the database, create the admin on first start, seed the demo workspaces."""

from __future__ import annotations

import asyncio
import sys
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager

from fastapi import FastAPI
from fastapi.middleware.cors import CORSMiddleware

from vizmo import __version__
from vizmo.jobs.manager import JobManager
from vizmo.render import RendererUnavailableError
from vizmo.store import accounts
from vizmo.store.blobs import BlobStore
from vizmo.store.database import Database

from . import problems, spa, ws
from .feeds import WorkspaceFeeds
from .limits import BodyLimit
from .openapi import openapi_of
from .routes import (
    auth,
    compute,
    edits,
    events,
    files,
    health,
    jobs,
    navigator,
    planners,
    scene,
    text,
    users,
    workspaces,
)
from .security import DOCS, SecurityHeaders
from .seeding import seed_campus, seed_demos
from .services import Services
from .settings import MIB, Settings

API = "/api/v1"


def build_services(settings: Settings) -> Services:
    settings.data.mkdir(parents=True, exist_ok=True)
    services = Services(settings, Database(settings.url), BlobStore(settings.data / "blobs"))
    services.jobs = JobManager(services)
    return services


def start(services: Services) -> None:
    """Migrate; on the first start (no users yet) create ``admin`` and the demos; the demo
    campus whenever there is no campus yet."""
    services.db.migrate()
    if services.jobs is not None:
        services.jobs.start()
    with services.db.write() as session:
        first = accounts.ensure_admin(session, services.settings.admin_password)
    if services.settings.seed_demos:
        seed_campus(services)
    if services.settings.render_at_start:
        try:
            services.renderer().start()
        except RendererUnavailableError as error:  # the rest of the app works without it
            print(f"vizmo: no snapshots: {error}", file=sys.stderr, flush=True)
    if first is None:
        return
    if first.generated_password is not None:
        print(
            "vizmo: created the user 'admin' with the password "
            f"{first.generated_password} (shown only once)",
            file=sys.stderr,
            flush=True,
        )
    if services.settings.seed_demos:
        seed_demos(services)


def create_app(settings: Settings) -> FastAPI:
    services = build_services(settings)

    @asynccontextmanager
    async def lifespan(_app: FastAPI) -> AsyncIterator[None]:
        await asyncio.to_thread(start, services)
        yield
        await asyncio.to_thread(services.close_renderer)  # never raises: Chromium just stops
        if services.jobs is not None:
            await asyncio.to_thread(services.jobs.close)
        services.db.dispose()

    app = FastAPI(
        title="Vizmo Web",
        version=__version__,
        summary="See, edit and run motion-planning problems",
        openapi_url=f"{API}/openapi.json",
        docs_url=DOCS,
        redoc_url=None,
        swagger_ui_oauth2_redirect_url=f"{DOCS}/oauth2-redirect",
        lifespan=lifespan,
    )
    app.state.services = services
    app.state.feeds = WorkspaceFeeds(services.db, services.hub)
    app.openapi = openapi_of(app)  # type: ignore[method-assign]
    problems.install(app)
    routers = (
        health,
        auth,
        users,
        workspaces,
        files,
        events,
        scene,
        compute,
        edits,
        planners,
        jobs,
        navigator,
    )
    for module in routers:
        app.include_router(module.router, prefix=API)
    app.include_router(text.router, prefix=API)
    app.include_router(ws.router)
    app.router.routes.extend(spa.routes(settings.frontend))
    app.add_middleware(BodyLimit, limit=settings.max_upload, slack=MIB, services=services)
    if "*" in settings.cors_origins:  # with credentials, Starlette would echo any origin
        raise ValueError("VIZMO_CORS_ORIGINS names origins; '*' is not one")
    if settings.cors_origins:  # otherwise no cross-origin page may read an answer
        app.add_middleware(
            CORSMiddleware,
            allow_origins=list(settings.cors_origins),
            allow_credentials=True,
            allow_methods=["GET", "POST", "PUT", "PATCH", "DELETE"],
            allow_headers=["Authorization", "Content-Type", "If-Match", "X-CSRF-Token"],
            expose_headers=["ETag", "Retry-After"],
        )
    app.add_middleware(SecurityHeaders, https=settings.secure_cookies)
    return app
