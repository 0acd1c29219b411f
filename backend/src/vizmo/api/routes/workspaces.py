"""Workspaces: create, list, rename, delete; members and roles; export and import as zip."""

from __future__ import annotations

import re
from typing import Annotated

from fastapi import APIRouter, Depends, Form, Response, UploadFile
from fastapi import File as FormFile

from vizmo.api.auth import CallerDep, OwnerDep, ViewerDep
from vizmo.api.limits import read_upload
from vizmo.api.schemas import MemberOut, MemberSet, WorkspaceCreate, WorkspaceOut, WorkspaceUpdate
from vizmo.api.services import Services, get_services
from vizmo.store import accounts, archive, files, workspaces
from vizmo.store.tables import Role

router = APIRouter(prefix="/workspaces", tags=["workspaces"])
ServicesDep = Annotated[Services, Depends(get_services)]


@router.get("", summary="The caller's workspaces")
def list_workspaces(caller: CallerDep, services: ServicesDep) -> list[WorkspaceOut]:
    with services.db.read() as session:
        found = workspaces.user_workspaces(session, caller.user)
        return [WorkspaceOut.of(workspace, role) for workspace, role in found]


@router.post("", status_code=201, summary="Create a workspace (the caller owns it)")
def create_workspace(
    body: WorkspaceCreate, caller: CallerDep, services: ServicesDep
) -> WorkspaceOut:
    with services.db.write() as session:
        workspace = workspaces.create_workspace(session, caller.user, body.name, body.description)
        return WorkspaceOut.of(workspace, Role.OWNER)


@router.post("/import", status_code=201, summary="Create a workspace from an exported zip")
def import_workspace(
    caller: CallerDep,
    services: ServicesDep,
    file: Annotated[UploadFile, FormFile(description="a zip, e.g. from /export")],
    name: Annotated[str, Form(max_length=200)],
) -> WorkspaceOut:
    limit = services.settings.max_upload
    content = read_upload(file, limit)
    entries = archive.read_zip(content, max_total=limit, name=file.filename or "upload")
    with services.db.write() as session:
        workspace = workspaces.create_workspace(session, caller.user, name)
        files.add_new(
            session, services.blobs, workspace.id, entries, author=caller.user, message="imported"
        )
        return WorkspaceOut.of(workspace, Role.OWNER)


@router.get("/{workspace_id}", summary="One workspace")
def get_workspace(access: ViewerDep) -> WorkspaceOut:
    return WorkspaceOut.of(access.workspace, access.role)


@router.patch("/{workspace_id}", summary="Rename or describe a workspace (owners)")
def update_workspace(
    body: WorkspaceUpdate, access: OwnerDep, services: ServicesDep
) -> WorkspaceOut:
    with services.db.write() as session:
        workspace = workspaces.get_workspace(session, access.workspace.id)
        workspaces.update_workspace(
            session, workspace, name=body.name, description=body.description
        )
        return WorkspaceOut.of(workspace, access.role)


@router.delete("/{workspace_id}", status_code=204, summary="Delete a workspace (owners)")
def delete_workspace(access: OwnerDep, services: ServicesDep) -> None:
    with services.db.write() as session:
        workspaces.delete_workspace(session, workspaces.get_workspace(session, access.workspace.id))


@router.get("/{workspace_id}/members", summary="Members and their roles")
def list_members(access: ViewerDep, services: ServicesDep) -> list[MemberOut]:
    with services.db.read() as session:
        found = workspaces.members(session, access.workspace.id)
        return [MemberOut(user_id=u.id, username=u.username, role=role) for u, role in found]


@router.put("/{workspace_id}/members/{username}", summary="Add a member or change a role")
def set_member(
    username: str, body: MemberSet, access: OwnerDep, services: ServicesDep
) -> MemberOut:
    with services.db.write() as session:
        user = accounts.user_by_name(session, username)
        workspaces.set_member(session, access.workspace.id, user, body.role)
        return MemberOut(user_id=user.id, username=user.username, role=body.role)


@router.delete("/{workspace_id}/members/{username}", status_code=204, summary="Remove a member")
def remove_member(username: str, access: OwnerDep, services: ServicesDep) -> None:
    with services.db.write() as session:
        user = accounts.user_by_name(session, username)
        workspaces.remove_member(session, access.workspace.id, user)


@router.get(
    "/{workspace_id}/export",
    summary="Every file at its newest revision, as a zip",
    response_class=Response,
    responses={200: {"content": {"application/zip": {}}}},
)
def export_workspace(access: ViewerDep, services: ServicesDep) -> Response:
    with services.db.read() as session:
        current = files.heads(session, access.workspace.id)
    content = archive.write_zip(
        [(path, services.blobs.get(blob)) for path, blob in current.items()]
    )
    stem = re.sub(r"[^A-Za-z0-9._-]+", "-", access.workspace.name).strip("-") or "workspace"
    return Response(
        content,
        media_type="application/zip",
        headers={"Content-Disposition": f'attachment; filename="{stem}.zip"'},
    )
