"""Unsaved edits over HTTP: apply one (as the WebSocket's ``scene_edit`` does, for clients
without a socket), see which files have them, save them as a new revision, or discard them."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Depends, Query
from sqlalchemy.orm import Session
from starlette.concurrency import run_in_threadpool

from vizmo.api import drafts
from vizmo.api.auth import EditorDep, ViewerDep
from vizmo.api.routes import files as file_routes
from vizmo.api.schemas import FileOut
from vizmo.api.services import Services, get_services
from vizmo.store.files import RevisionInfo

router = APIRouter(prefix="/workspaces/{workspace_id}", tags=["edits"])
ServicesDep = Annotated[Services, Depends(get_services)]


@router.post("/edits", summary="Apply an edit to a file's draft (announced as scene_edit)")
async def post_edit(
    body: drafts.EditRequest, access: EditorDep, services: ServicesDep
) -> drafts.AppliedEdit:
    return await run_in_threadpool(
        drafts.apply, services, access.workspace.id, access.user, body, None
    )


@router.get("/edits", summary="The state of files: their revision and unsaved edits")
def get_states(
    access: ViewerDep,
    services: ServicesDep,
    paths: Annotated[list[str], Query(alias="path")],
) -> list[drafts.FileState]:
    return drafts.file_states(services, access.workspace.id, paths)


@router.post("/edits/save", summary="Save a file's unsaved edits as its next revision (409: stale)")
async def save_edits(body: drafts.SaveRequest, access: EditorDep, services: ServicesDep) -> FileOut:
    def announced(session: Session, info: RevisionInfo) -> None:
        file_routes.announce(session, access, [info], info.message)

    def save() -> FileOut:
        info = drafts.save(services, access.workspace.id, access.user, body, announced)
        services.hub.notify(access.workspace.id)
        return FileOut.of(info)

    return await run_in_threadpool(save)


@router.post("/edits/discard", status_code=204, summary="Drop a file's unsaved edits")
def discard_edits(access: EditorDep, services: ServicesDep, path: Annotated[str, Query()]) -> None:
    drafts.discard(services, access.workspace.id, access.user, path)
