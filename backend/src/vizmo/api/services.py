"""What a request needs from the app: settings, the database, the blob store and the event
hub; built once per app and kept on ``app.state``."""

from __future__ import annotations

import asyncio
import threading
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from fastapi import Request, WebSocket

from vizmo.render import Renderer
from vizmo.render.cache import PictureCache
from vizmo.store import events
from vizmo.store.blobs import BlobStore
from vizmo.store.database import Database
from vizmo.store.tables import User

from .settings import Settings

if TYPE_CHECKING:
    from vizmo.jobs.manager import JobManager


class EventHub:
    """Wakes the WebSocket connections of a workspace when this process writes an event.
    The database is the source of events (so connections served by other processes see them
    too, by polling); the hub only saves them the wait."""

    def __init__(self) -> None:
        self._waiters: dict[str, set[tuple[asyncio.AbstractEventLoop, asyncio.Event]]] = {}
        self._lock = threading.Lock()

    def subscribe(self, workspace_id: str) -> asyncio.Event:
        """An event set when something happens in the workspace (in the caller's loop)."""
        wake = asyncio.Event()
        with self._lock:
            waiters = self._waiters.setdefault(workspace_id, set())
            waiters.add((asyncio.get_running_loop(), wake))
        return wake

    def unsubscribe(self, workspace_id: str, wake: asyncio.Event) -> None:
        with self._lock:
            waiters = self._waiters.get(workspace_id, set())
            for entry in [entry for entry in waiters if entry[1] is wake]:
                waiters.discard(entry)

    def notify(self, workspace_id: str) -> None:
        """Safe from any thread: request handlers run in a thread pool."""
        with self._lock:
            waiting = list(self._waiters.get(workspace_id, ()))
        for loop, wake in waiting:
            if not loop.is_closed():
                loop.call_soon_threadsafe(wake.set)


@dataclass
class Services:
    settings: Settings
    db: Database
    blobs: BlobStore
    hub: EventHub = field(default_factory=EventHub)
    cache: dict[str, Any] = field(default_factory=dict)
    """Per-process caches of loaded workspace content (see :mod:`vizmo.api.workspace_files`)."""
    jobs: JobManager | None = None
    """The planner jobs (:mod:`vizmo.jobs.manager`), set up by the app."""
    pictures: PictureCache = field(default_factory=PictureCache)
    """The snapshots drawn lately (see :mod:`vizmo.render.cache`)."""
    _renderer: Renderer | None = None
    _renderer_lock: threading.Lock = field(default_factory=threading.Lock)

    def renderer(self) -> Renderer:
        """The snapshot renderer, made on first use (its Chromium starts with its first
        picture, or at start-up when the settings say so)."""
        with self._renderer_lock:
            if self._renderer is None:
                self._renderer = Renderer(
                    self.settings.frontend,
                    pages=self.settings.render_pages,
                    max_waiting=self.settings.render_waiting,
                )
            return self._renderer

    def close_renderer(self) -> None:
        with self._renderer_lock:
            if self._renderer is not None:
                self._renderer.close()
                self._renderer = None

    def publish(
        self, workspace_id: str, kind: str, actor: User | None, payload: dict[str, Any]
    ) -> int:
        """Write an event in its own transaction and wake the listeners; its id."""
        with self.db.write() as session:
            event_id = events.append(session, workspace_id, kind, actor, payload).id
        self.hub.notify(workspace_id)
        return event_id


async def get_services(request: Request) -> Services:
    """A dependency; async, so FastAPI calls it in the event loop rather than a thread."""
    services: Services = request.app.state.services
    return services


def websocket_services(websocket: WebSocket) -> Services:
    services: Services = websocket.app.state.services
    return services
