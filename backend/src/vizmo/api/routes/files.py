"""Files: list, upload (several at once, folders, zips), download at a revision, save with
``If-Match``, delete, history and restore. Every change is a new revision and an event."""

from __future__ import annotations

import mimetypes
import re
from collections.abc import Callable
from typing import Annotated

from fastapi import APIRouter, Depends, Form, Header, Query, Request, Response, UploadFile
from fastapi import File as FormFile
from sqlalchemy.orm import Session
from starlette.concurrency import run_in_threadpool

from vizmo.api.auth import Access, EditorDep, ViewerDep
from vizmo.api.limits import read_body, read_upload, too_large
from vizmo.api.messages import ChangedFile, FilesChanged
from vizmo.api.problems import ApiError
from vizmo.api.schemas import FileOut, RestoreRequest
from vizmo.api.services import Services, get_services
from vizmo.store import archive, events, files
from vizmo.store.errors import InvalidInputError
from vizmo.store.files import RevisionInfo
from vizmo.store.names import workspace_path

router = APIRouter(prefix="/workspaces/{workspace_id}", tags=["files"])
ServicesDep = Annotated[Services, Depends(get_services)]
ETAG = re.compile(r'^\s*(?:W/)?"?(\d+)"?\s*$')


def announce(session: Session, access: Access, changed: list[RevisionInfo], message: str) -> None:
    """Tell the workspace of new revisions (a ``files_changed`` event), in the transaction
    that makes them: no one can read a revision (and edit it, say) before it is announced,
    and none is made without its event."""
    payload = FilesChanged(
        files=[ChangedFile(path=i.path, revision=i.number, deleted=i.deleted) for i in changed],
        message=message,
    )
    events.append(session, access.workspace.id, "files_changed", access.user, payload.model_dump())


def _changed(
    services: Services,
    access: Access,
    change: Callable[[Session], list[RevisionInfo]],
    message: str | None = None,
) -> list[RevisionInfo]:
    """Make some revisions and announce them (with ``message``, or the first one's own)."""
    with services.db.write() as session:
        changed = change(session)
        announce(session, access, changed, changed[0].message if message is None else message)
    services.hub.notify(access.workspace.id)
    return changed


def base_revision(if_match: str | None, if_none_match: str | None) -> int:
    """The revision a save is based on: ``If-Match: "N"``, or ``If-None-Match: *`` (or
    ``If-Match: "0"``) for a file that must not exist yet."""
    if if_none_match is not None and if_none_match.strip() == "*":
        return 0
    if if_match is None:
        raise ApiError(
            428,
            "precondition_required",
            'send If-Match: "<revision>" (or If-None-Match: * for a new file)',
        )
    found = ETAG.match(if_match)
    if found is None:
        raise ApiError(400, "invalid", f'If-Match must be "<revision>", got {if_match!r}')
    return int(found.group(1))


def optional_base(if_match: Annotated[str | None, Header()] = None) -> int | None:
    """The revision in an optional ``If-Match``: without one, the change applies to
    whatever is newest (a delete or restore loses nothing: it adds a revision)."""
    return None if if_match is None else base_revision(if_match, None)


OptionalBase = Annotated[int | None, Depends(optional_base)]


def _upload_entries(
    uploads: list[UploadFile], folder: str, unpack: bool, limit: int
) -> list[tuple[str, bytes]]:
    prefix = workspace_path(folder) + "/" if folder.strip() else ""
    entries: list[tuple[str, bytes]] = []
    total = 0
    for upload in uploads:
        name = upload.filename or ""
        content = read_upload(upload, limit - total, total_limit=limit)
        total += len(content)
        if unpack and name.lower().endswith(".zip"):
            unpacked = archive.read_zip(content, max_total=limit - total, name=name)
            total += sum(len(data) for _, data in unpacked)
            entries.extend((prefix + path, data) for path, data in unpacked)
        else:
            entries.append((prefix + workspace_path(name), content))
        if total > limit:
            raise too_large(limit)
    paths = [path for path, _ in entries]
    if len(set(paths)) != len(paths):
        raise InvalidInputError("the upload names a file twice")
    return entries


@router.get("/files", summary="Every file at its newest revision")
def list_files(access: ViewerDep, services: ServicesDep) -> list[FileOut]:
    with services.db.read() as session:
        return [FileOut.of(info) for info in files.list_files(session, access.workspace.id)]


@router.post("/files", status_code=201, summary="Upload files (field 'files'; paths kept)")
def upload_files(
    *,
    access: EditorDep,
    services: ServicesDep,
    uploads: Annotated[
        list[UploadFile],
        FormFile(alias="files", description="one or more files; a file name may hold folders"),
    ],
    folder: Annotated[str, Form(description="a folder to put them in")] = "",
    unpack: Annotated[bool, Form(description="unpack .zip files into their files")] = False,
    message: Annotated[str, Form(max_length=1000)] = "",
) -> list[FileOut]:
    entries = _upload_entries(uploads, folder, unpack, services.settings.max_upload)

    def save(session: Session) -> list[RevisionInfo]:
        return [
            files.save(
                session,
                services.blobs,
                access.workspace.id,
                path,
                data,
                base=None,
                author=access.user,
                message=message or "upload",
            )
            for path, data in entries
        ]

    return [FileOut.of(info) for info in _changed(services, access, save, message or "upload")]


@router.get(
    "/files/{path:path}",
    summary="Download a file, at its newest revision or at ?revision=N",
    response_class=Response,
    responses={200: {"content": {"application/octet-stream": {}}}},
)
def download_file(
    path: str,
    access: ViewerDep,
    services: ServicesDep,
    revision: Annotated[int | None, Query(ge=1)] = None,
) -> Response:
    with services.db.read() as session:
        info = files.revision(session, access.workspace.id, path, revision)
    if info.blob is None:
        raise ApiError(404, "not_found", f"revision {info.number} of {path!r} deleted the file")
    media = mimetypes.guess_type(info.path)[0] or "application/octet-stream"
    headers = {"ETag": f'"{info.number}"', "X-Vizmo-Revision": str(info.number)}
    if revision is not None:
        headers["Cache-Control"] = "private, max-age=31536000, immutable"
    return Response(services.blobs.get(info.blob), media_type=media, headers=headers)


@router.put("/files/{path:path}", summary="Save a file: the body is its new content")
async def save_file(
    *,
    path: str,
    request: Request,
    response: Response,
    access: EditorDep,
    services: ServicesDep,
    if_match: Annotated[str | None, Header()] = None,
    if_none_match: Annotated[str | None, Header()] = None,
    message: Annotated[str, Query(max_length=1000)] = "",
) -> FileOut:
    base = base_revision(if_match, if_none_match)
    content = await read_body(request, services.settings.max_upload)

    def save(session: Session) -> list[RevisionInfo]:
        info = files.save(
            session,
            services.blobs,
            access.workspace.id,
            path,
            content,
            base=base,
            author=access.user,
            message=message,
        )
        return [info]

    [info] = await run_in_threadpool(_changed, services, access, save, message)
    response.headers["ETag"] = f'"{info.number}"'
    response.status_code = 201 if base == 0 else 200
    return FileOut.of(info)


@router.delete("/files/{path:path}", summary="Delete a file (its history stays)")
def delete_file(
    path: str,
    access: EditorDep,
    services: ServicesDep,
    base: OptionalBase,
) -> FileOut:
    def delete(session: Session) -> list[RevisionInfo]:
        return [files.delete(session, access.workspace.id, path, base=base, author=access.user)]

    [info] = _changed(services, access, delete, "delete")
    return FileOut.of(info)


@router.get("/history/{path:path}", summary="Every revision of a file, newest first")
def file_history(path: str, access: ViewerDep, services: ServicesDep) -> list[FileOut]:
    with services.db.read() as session:
        return [FileOut.of(info) for info in files.history(session, access.workspace.id, path)]


@router.post("/restore/{path:path}", summary="Make an old revision's content the newest")
def restore_file(
    path: str,
    body: RestoreRequest,
    access: EditorDep,
    services: ServicesDep,
    base: OptionalBase,
) -> FileOut:
    def restore(session: Session) -> list[RevisionInfo]:
        restored = files.restore(
            session, access.workspace.id, path, body.revision, base=base, author=access.user
        )
        return [restored]

    [info] = _changed(services, access, restore)
    return FileOut.of(info)
