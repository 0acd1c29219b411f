"""One reader of a workspace's events per process, shared by all its WebSocket connections.

A workspace with 200 sockets open would otherwise ask the database 200 times for the same
new event and encode it 200 times. Its :class:`WorkspaceFeed` asks once per wake (the
:class:`~vizmo.api.services.EventHub`'s, or every ``POLL_SECONDS`` for events written by
other processes), encodes each event once, and keeps the latest ``WINDOW`` in memory; a
connection sends from there, and only one that is further behind (a reconnect with an old
``?after=``, a slow client) reads its own way up from the database."""

from __future__ import annotations

import asyncio
import bisect
import contextlib
import logging
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager
from dataclasses import dataclass
from typing import TYPE_CHECKING

from starlette.concurrency import run_in_threadpool

from vizmo.store import events
from vizmo.store.database import Database

from .messages import EventMessage

if TYPE_CHECKING:
    from .services import EventHub

log = logging.getLogger(__name__)
POLL_SECONDS = 1.0
"""How often a feed looks for events written by other processes."""
WINDOW = 1000
"""Events a feed keeps for its connections, at most."""
WINDOW_BYTES = 32 * 1024 * 1024
"""Characters of events a feed keeps, at most (a scene edit may be megabytes)."""


@dataclass(frozen=True)
class FedEvent:
    id: int
    text: str
    """The ``EventMessage`` as JSON, encoded once for every connection."""


def events_after(db: Database, workspace_id: str, last: int) -> list[FedEvent]:
    """Up to ``events.REPLAY_LIMIT`` events after id ``last``, oldest first."""
    with db.read() as session:
        return [
            FedEvent(
                event.id,
                EventMessage(
                    id=event.id,
                    kind=event.type,
                    actor=actor,
                    created_at=event.created_at,
                    payload=event.payload,
                ).model_dump_json(),
            )
            for event, actor in events.after(session, workspace_id, last)
        ]


class WorkspaceFeed:
    """The events of one workspace after id ``floor``, as this process learns of them.

    Every event after ``floor`` up to ``latest`` is in ``recent``; ``floor`` rises as old
    events leave the window."""

    def __init__(self, db: Database, workspace_id: str, after: int, wake: asyncio.Event) -> None:
        self.db, self.workspace_id, self.wake = db, workspace_id, wake
        self.floor = self.latest = after
        self.recent: list[FedEvent] = []
        self.size = 0
        """Characters in ``recent``."""
        self._news = asyncio.Event()
        self.members = 0

    def since(self, last: int) -> list[FedEvent] | None:
        """The events after ``last``; None when some of them have left the window (or
        came before the feed), so the caller must read them from the database."""
        if last < self.floor:
            return None
        return self.recent[bisect.bisect_right(self.recent, last, key=lambda e: e.id) :]

    async def news_after(self, last: int, timeout: float) -> None:
        """Return once the feed has an event after ``last``, or after ``timeout`` s."""
        news = self._news
        if self.latest <= last:
            with contextlib.suppress(TimeoutError):
                await asyncio.wait_for(news.wait(), timeout)

    def _add(self, found: list[FedEvent]) -> None:
        self.recent.extend(found)
        self.size += sum(len(event.text) for event in found)
        self.latest = found[-1].id
        dropped = 0
        while dropped < len(self.recent) and (
            len(self.recent) - dropped > WINDOW or self.size > WINDOW_BYTES
        ):
            self.size -= len(self.recent[dropped].text)
            dropped += 1
        if dropped:
            self.floor = self.recent[dropped - 1].id
            del self.recent[:dropped]
        news, self._news = self._news, asyncio.Event()
        news.set()

    async def run(self) -> None:
        """Read new events whenever woken, and at least every ``POLL_SECONDS``."""
        while True:
            self.wake.clear()
            try:
                found = await run_in_threadpool(
                    events_after, self.db, self.workspace_id, self.latest
                )
            except Exception:  # the database is away for a moment: try again at the next poll
                log.exception("reading the events of %s failed", self.workspace_id)
                found = []
            if found:
                self._add(found)
                if len(found) == events.REPLAY_LIMIT:
                    continue  # more are waiting
            with contextlib.suppress(TimeoutError):
                await asyncio.wait_for(self.wake.wait(), POLL_SECONDS)


class WorkspaceFeeds:
    """The feeds of this process, one per workspace (and event loop) with a connection."""

    def __init__(self, db: Database, hub: EventHub) -> None:
        self.db, self.hub = db, hub
        self._feeds: dict[tuple[asyncio.AbstractEventLoop, str], WorkspaceFeed] = {}
        self._tasks: dict[tuple[asyncio.AbstractEventLoop, str], asyncio.Task[None]] = {}

    @asynccontextmanager
    async def joined(self, workspace_id: str, after: int) -> AsyncIterator[WorkspaceFeed]:
        """The workspace's feed while the caller uses it: started by its first user (reading
        from event id ``after``) and stopped when its last leaves."""
        key = (asyncio.get_running_loop(), workspace_id)
        if key not in self._feeds:
            wake = self.hub.subscribe(workspace_id)
            feed = WorkspaceFeed(self.db, workspace_id, after, wake)
            self._feeds[key] = feed
            self._tasks[key] = asyncio.create_task(feed.run())
        feed = self._feeds[key]
        feed.members += 1
        try:
            yield feed
        finally:
            feed.members -= 1
            if feed.members == 0:
                del self._feeds[key]
                self._tasks.pop(key).cancel()
                self.hub.unsubscribe(workspace_id, feed.wake)
