"""The event log of a workspace (files saved, scene edits, job progress, presence changes)
and the presence table. Events are rows with increasing ids, so a client that reconnects
asks for what came after the last id it saw, and every API process sees every event."""

from __future__ import annotations

from datetime import UTC, datetime, timedelta
from typing import Any

from sqlalchemy import delete, func, select, update
from sqlalchemy.orm import Session

from vizmo.store.tables import Event, Presence, User

PRESENCE_TIMEOUT = timedelta(seconds=60)
"""A connection not seen for this long counts as gone (its server may have died)."""
REPLAY_LIMIT = 1000
APPEND_LOCK = 0x76697A6D
"""The first key of the PostgreSQL advisory locks that order the appends of a workspace
(the second is a hash of the workspace id)."""


def _take_turn(session: Session, workspace_id: str) -> None:
    """Wait until no other transaction is appending to the workspace's log, and keep others
    waiting until this one ends. PostgreSQL gives an event its id at the insert but shows it
    at the commit, so of two events appended at once the higher id could be seen first, and
    a reader that follows the log by ``id > last`` (every WebSocket) would never see the
    lower one. SQLite's writes take turns anyway."""
    if session.get_bind().dialect.name == "postgresql":
        session.execute(
            select(func.pg_advisory_xact_lock(APPEND_LOCK, func.hashtext(workspace_id)))
        )


def append(
    session: Session, workspace_id: str, kind: str, actor: User | None, payload: dict[str, Any]
) -> Event:
    _take_turn(session, workspace_id)
    event = Event(
        workspace_id=workspace_id,
        type=kind,
        actor_id=None if actor is None else actor.id,
        payload=payload,
    )
    session.add(event)
    session.flush()
    return event


def after(
    session: Session, workspace_id: str, last_seen: int, limit: int = REPLAY_LIMIT
) -> list[tuple[Event, str | None]]:
    """Events after id ``last_seen``, oldest first, with the actor's user name."""
    rows = session.execute(
        select(Event, User.username)
        .outerjoin(User, User.id == Event.actor_id)
        .where(Event.workspace_id == workspace_id, Event.id > last_seen)
        .order_by(Event.id)
        .limit(limit)
    )
    return [(event, name) for event, name in rows]


def of_kinds(session: Session, workspace_id: str, kinds: list[str]) -> list[Event]:
    """Every event of some kinds in a workspace, oldest first."""
    rows = session.scalars(
        select(Event)
        .where(Event.workspace_id == workspace_id, Event.type.in_(kinds))
        .order_by(Event.id)
    )
    return list(rows)


def last_id(session: Session, workspace_id: str) -> int:
    found = session.scalar(
        select(Event.id)
        .where(Event.workspace_id == workspace_id)
        .order_by(Event.id.desc())
        .limit(1)
    )
    return found or 0


def join(session: Session, connection: str, workspace_id: str, user: User) -> None:
    session.add(Presence(id=connection, workspace_id=workspace_id, user_id=user.id))


def heartbeat(session: Session, connection: str) -> None:
    session.execute(
        update(Presence).where(Presence.id == connection).values(seen_at=datetime.now(UTC))
    )


def leave(session: Session, connection: str) -> None:
    session.execute(delete(Presence).where(Presence.id == connection))


def present(session: Session, workspace_id: str) -> list[tuple[int, str, int]]:
    """(user id, user name, open connections) of everyone here now, by name."""
    cutoff = datetime.now(UTC) - PRESENCE_TIMEOUT
    rows = session.execute(
        select(User.id, User.username)
        .join(Presence, Presence.user_id == User.id)
        .where(Presence.workspace_id == workspace_id, Presence.seen_at > cutoff)
    )
    counts: dict[tuple[int, str], int] = {}
    for user_id, name in rows:
        counts[(user_id, name)] = counts.get((user_id, name), 0) + 1
    return sorted(((i, n, c) for (i, n), c in counts.items()), key=lambda row: row[1])
