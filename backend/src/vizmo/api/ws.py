"""``/ws/workspaces/{id}``: presence, the workspace's events as they happen, and scene edits
sent by clients. On connect the server says ``hello`` (with the newest event id); a client
that reconnects with ``?after=N`` first gets every event after N, so nothing is missed.

Authentication is the session cookie (then the Origin must be this site's, against
cross-site WebSocket hijacking) or an API token (``Authorization: Bearer`` or
``?token=``). Refusals close the socket with 4401 (not logged in) or 4404 (no such
workspace, or not a member: the same answer)."""

from __future__ import annotations

import asyncio
import json
import logging
import secrets
from typing import Any
from urllib.parse import urlsplit

import anyio
from fastapi import APIRouter, WebSocket, WebSocketDisconnect
from pydantic import ValidationError
from sqlalchemy.exc import IntegrityError
from starlette.concurrency import run_in_threadpool

from vizmo.errors import FormatError
from vizmo.store import events
from vizmo.store.errors import StoreError
from vizmo.store.tables import Role, User, Workspace

from . import drafts
from .auth import Caller, check_access, identify
from .drafts import EditRequest
from .feeds import WorkspaceFeed, WorkspaceFeeds, events_after
from .messages import (
    CLIENT_MESSAGES,
    ErrorMessage,
    HelloMessage,
    PingMessage,
    PongMessage,
    PresenceChanged,
    PresentUser,
    SelectionChanged,
    SelectMessage,
)
from .problems import ApiError, from_store
from .services import Services, websocket_services

router = APIRouter()
log = logging.getLogger(__name__)
HEARTBEAT_SECONDS = 20.0
MAX_SELECTION = 2000
"""Characters of a selection message's JSON: a description, not data."""


def _same_origin(websocket: WebSocket) -> bool:
    origin = websocket.headers.get("origin")
    if origin is None:
        return True  # not a browser: browsers always send Origin on WebSockets
    return urlsplit(origin).netloc == websocket.headers.get("host")


def feeds_of(websocket: WebSocket) -> WorkspaceFeeds:
    feeds: WorkspaceFeeds = websocket.app.state.feeds
    return feeds


def _present(services: Services, workspace_id: str) -> list[PresentUser]:
    with services.db.read() as session:
        rows = events.present(session, workspace_id)
    return [PresentUser(user_id=i, username=name, connections=n) for i, name, n in rows]


def _arrive(services: Services, workspace_id: str, connection: str, user: User) -> int:
    """Join the presence table and announce it; the newest event id before the arrival."""
    with services.db.write() as session:
        newest = events.last_id(session, workspace_id)
        events.join(session, connection, workspace_id, user)
    users = _present(services, workspace_id)
    services.publish(workspace_id, "presence", user, PresenceChanged(users=users).model_dump())
    return newest


def _depart(services: Services, workspace_id: str, connection: str, user: User) -> None:
    with services.db.write() as session:
        events.leave(session, connection)
    users = _present(services, workspace_id)
    try:
        services.publish(workspace_id, "presence", user, PresenceChanged(users=users).model_dump())
    except IntegrityError:
        with services.db.read() as session:
            if session.get(Workspace, workspace_id) is not None:
                raise
        # The workspace was deleted meanwhile: no one is left to tell.
        log.info("workspace %s went before connection %s left it", workspace_id, connection)


def _heartbeat(services: Services, connection: str) -> None:
    with services.db.write() as session:
        events.heartbeat(session, connection)


class _Connection:
    def __init__(
        self, websocket: WebSocket, services: Services, workspace_id: str, caller: Caller
    ) -> None:
        self.websocket, self.services, self.workspace_id = websocket, services, workspace_id
        self.caller = caller
        self.id = secrets.token_hex(8)
        self.sending = asyncio.Lock()

    async def send(self, message: Any) -> None:
        await self.send_text(message.model_dump_json())

    async def send_text(self, text: str) -> None:
        async with self.sending:
            await self.websocket.send_text(text)

    async def forward_events(self, last: int, feed: WorkspaceFeed) -> None:
        """Send every event after id ``last`` as it comes, from the workspace's feed (or
        from the database, while this connection is further behind than the feed)."""
        clock = asyncio.get_running_loop()
        beat = clock.time()
        while True:
            found = feed.since(last)
            if found is None:
                found = await run_in_threadpool(
                    events_after, self.services.db, self.workspace_id, last
                )
                if not found:  # none after ``last``, so none up to the feed's floor either
                    last = max(last, feed.floor)
            for event in found:
                await self.send_text(event.text)
                last = event.id
            await feed.news_after(last, max(0.0, beat + HEARTBEAT_SECONDS - clock.time()))
            if clock.time() >= beat + HEARTBEAT_SECONDS:
                await run_in_threadpool(_heartbeat, self.services, self.id)
                beat = clock.time()

    async def receive(self, role: Role) -> None:
        while True:
            text = await self.websocket.receive_text()
            try:
                message = CLIENT_MESSAGES.validate_json(text)
            except ValidationError as error:
                first = error.errors()[0]
                where = ".".join(str(part) for part in first["loc"]) or "message"
                await self.send(ErrorMessage(error="invalid", message=f"{where}: {first['msg']}"))
                continue
            if isinstance(message, PingMessage):
                await self.send(PongMessage())
            elif isinstance(message, SelectMessage):
                await self.select(message.selection)
            elif role.rank < Role.EDITOR.rank:
                await self.send(
                    ErrorMessage(error="forbidden", message="viewers cannot edit the scene")
                )
            else:
                await self.edit(message.edit)

    async def select(self, selection: dict[str, Any]) -> None:
        if len(json.dumps(selection)) > MAX_SELECTION:
            await self.send(ErrorMessage(error="invalid", message="selection: too large"))
            return
        payload = SelectionChanged(connection=self.id, selection=selection).model_dump()
        await run_in_threadpool(
            self.services.publish, self.workspace_id, "selection", self.caller.user, payload
        )

    def _apply(self, request: EditRequest) -> None:
        # The role as it is now: a member made a viewer (or removed) meanwhile edits no more.
        check_access(self.services, self.workspace_id, self.caller.user, Role.EDITOR)
        drafts.apply(self.services, self.workspace_id, self.caller.user, request, self.id)

    async def edit(self, request: EditRequest) -> None:
        """Apply an edit to its draft; the event announcing it reaches everyone, a refusal
        only the sender (whose connection stays open, whatever went wrong)."""
        try:
            await run_in_threadpool(self._apply, request)
        except ApiError as error:
            await self.send(
                ErrorMessage(error=error.error, message=error.message, edit_id=request.id)
            )
        except StoreError as error:
            refused = from_store(error)
            await self.send(
                ErrorMessage(error=refused.error, message=refused.message, edit_id=request.id)
            )
        except FormatError as error:
            await self.send(
                ErrorMessage(error="format_error", message=str(error), edit_id=request.id)
            )
        except Exception:
            log.exception("edit %s of %s failed", request.id, self.workspace_id)
            await self.send(
                ErrorMessage(error="internal", message="the edit failed", edit_id=request.id)
            )


@router.websocket("/ws/workspaces/{workspace_id}")
async def workspace_socket(
    websocket: WebSocket, workspace_id: str, after: int | None = None
) -> None:
    services = websocket_services(websocket)
    caller = await run_in_threadpool(identify, services, websocket)
    await websocket.accept()
    if caller is None or (caller.csrf is not None and not _same_origin(websocket)):
        await websocket.close(code=4401, reason="log in or send an API token")
        return
    try:
        _workspace, role = await run_in_threadpool(
            check_access, services, workspace_id, caller.user, Role.VIEWER
        )
    except ApiError:
        await websocket.close(code=4404, reason="no such workspace")
        return
    connection = _Connection(websocket, services, workspace_id, caller)
    newest = await run_in_threadpool(_arrive, services, workspace_id, connection.id, caller.user)
    tasks: list[asyncio.Task[None]] = []
    try:
        async with feeds_of(websocket).joined(workspace_id, newest) as feed:
            users = await run_in_threadpool(_present, services, workspace_id)
            await connection.send(
                HelloMessage(connection=connection.id, role=role, last_event=newest, users=users)
            )
            first = newest if after is None else after
            tasks = [
                asyncio.create_task(connection.forward_events(first, feed)),
                asyncio.create_task(connection.receive(role)),
            ]
            done, pending = await asyncio.wait(tasks, return_when=asyncio.FIRST_EXCEPTION)
            for task in pending:
                task.cancel()
            for task in done:
                error = task.exception()
                if error is not None and not isinstance(error, WebSocketDisconnect):
                    raise error
    except WebSocketDisconnect:
        pass
    finally:
        for task in tasks:  # when this handler is cancelled (the server stops), they still run
            task.cancel()
        # Shielded: a cancelled handler must still leave the presence table and say so.
        with anyio.CancelScope(shield=True):
            await run_in_threadpool(_depart, services, workspace_id, connection.id, caller.user)
