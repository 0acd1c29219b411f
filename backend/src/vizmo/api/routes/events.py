"""The event log over HTTP, for clients that poll instead of holding a WebSocket."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Depends, Query

from vizmo.api.auth import ViewerDep
from vizmo.api.schemas import EventOut
from vizmo.api.services import Services, get_services
from vizmo.store import events

router = APIRouter(prefix="/workspaces/{workspace_id}", tags=["events"])


@router.get("/events", summary="Events after id ?after=N, oldest first")
def list_events(
    access: ViewerDep,
    services: Annotated[Services, Depends(get_services)],
    after: Annotated[int, Query(ge=0)] = 0,
    limit: Annotated[int, Query(ge=1, le=events.REPLAY_LIMIT)] = 100,
) -> list[EventOut]:
    with services.db.read() as session:
        found = events.after(session, access.workspace.id, after, limit)
        return [
            EventOut(
                id=event.id,
                type=event.type,
                actor=actor,
                created_at=event.created_at,
                payload=event.payload,
            )
            for event, actor in found
        ]
