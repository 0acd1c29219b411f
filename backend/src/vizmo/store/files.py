"""Files with every revision kept. A save names the revision it was based on; it wins only
if that is still the head (a compare-and-swap on ``files.head``), so of two saves from the
same base exactly one lands and the other is told the current revision."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from datetime import datetime

from sqlalchemy import Select, select, update
from sqlalchemy.exc import IntegrityError
from sqlalchemy.orm import Session

from vizmo.store.blobs import BlobStore
from vizmo.store.errors import ConflictError, NotFoundError
from vizmo.store.names import workspace_path
from vizmo.store.tables import File, Revision, User


@dataclass(frozen=True)
class RevisionInfo:
    path: str
    number: int
    size: int
    blob: str | None
    """SHA-256 of the content; None when this revision deleted the file."""
    author: str | None
    created_at: datetime
    message: str

    @property
    def deleted(self) -> bool:
        return self.blob is None


def _info(path: str, revision: Revision, author: str | None) -> RevisionInfo:
    return RevisionInfo(
        path,
        revision.number,
        revision.size,
        revision.blob,
        author,
        revision.created_at,
        revision.message,
    )


def _revisions(workspace_id: str) -> Select[str, Revision, str]:
    return (
        select(File.path, Revision, User.username)
        .join(Revision, Revision.file_id == File.id)
        .outerjoin(User, User.id == Revision.author_id)
        .where(File.workspace_id == workspace_id)
    )


def list_files(session: Session, workspace_id: str) -> list[RevisionInfo]:
    """The head revision of every file that exists now, by path."""
    rows = session.execute(
        _revisions(workspace_id)
        .where(Revision.number == File.head, Revision.blob.is_not(None))
        .order_by(File.path)
    )
    return [_info(path, revision, author) for path, revision, author in rows]


def history(session: Session, workspace_id: str, path: str) -> list[RevisionInfo]:
    """Every revision of a file, newest first."""
    rows = session.execute(
        _revisions(workspace_id)
        .where(File.path == workspace_path(path))
        .order_by(Revision.number.desc())
    )
    found = [_info(name, revision, author) for name, revision, author in rows]
    if not found:
        raise NotFoundError(f"no file {path!r}", path=path)
    return found


def revision(
    session: Session, workspace_id: str, path: str, number: int | None = None
) -> RevisionInfo:
    """A revision of a file: the head when ``number`` is None (NotFoundError if it is deleted)."""
    name = workspace_path(path)
    query = _revisions(workspace_id).where(File.path == name)
    query = query.where(Revision.number == (File.head if number is None else number))
    row = session.execute(query).first()
    if row is None:
        raise NotFoundError(
            f"no file {path!r}" + ("" if number is None else f" at revision {number}")
        )
    info = _info(row[0], row[1], row[2])
    if info.deleted and number is None:
        raise NotFoundError(f"no file {path!r} (deleted at revision {info.number})", path=path)
    return info


def _file_row(
    session: Session, workspace_id: str, path: str, *, create: bool, lock: bool = False
) -> File | None:
    """The file's row; with ``lock``, locked until the transaction ends (PostgreSQL: a save
    that waited for a concurrent one then reads the head that one wrote)."""
    query = select(File).where(File.workspace_id == workspace_id, File.path == path)
    if lock:
        query = query.with_for_update().execution_options(populate_existing=True)
    row = session.scalar(query)
    if row is not None or not create:
        return row
    try:
        with session.begin_nested():
            row = File(workspace_id=workspace_id, path=path, head=0)
            session.add(row)
    except IntegrityError:  # created meanwhile by a concurrent save
        row = session.scalar(query)
        assert row is not None
    return row


def _append(
    session: Session,
    workspace_id: str,
    path: str,
    *,
    blob: str | None,
    size: int,
    base: int | None,
    author: User | None,
    message: str,
) -> RevisionInfo:
    name = workspace_path(path)
    # A save that names no base (uploads) lands after whatever is there, even a revision
    # written meanwhile: without the lock it would read a head a concurrent save has moved.
    row = _file_row(session, workspace_id, name, create=blob is not None, lock=base is None)
    if row is None:
        raise NotFoundError(f"no file {path!r}", path=path)
    current = row.head
    if base is not None and base != current:
        raise ConflictError(
            f"{name} was saved meanwhile: revision {current} is newer than {base}",
            path=name,
            current_revision=current,
        )
    moved = session.execute(
        update(File)
        .where(File.id == row.id, File.head == current)
        .values(head=current + 1)
        .execution_options(synchronize_session=False)
    )
    if moved.rowcount != 1:  # type: ignore[attr-defined]
        session.expire(row)
        raise ConflictError(f"{name} was saved meanwhile", path=name, current_revision=row.head)
    created = Revision(
        file_id=row.id,
        number=current + 1,
        blob=blob,
        size=size,
        author_id=None if author is None else author.id,
        message=message,
    )
    session.add(created)
    session.flush()
    return _info(name, created, None if author is None else author.username)


def save(
    session: Session,
    blobs: BlobStore,
    workspace_id: str,
    path: str,
    data: bytes,
    *,
    base: int | None,
    author: User | None,
    message: str = "",
) -> RevisionInfo:
    """A new revision of ``path`` with ``data``. ``base`` is the revision the save started
    from (0 for a new file); None saves over whatever is there (uploads do this: nothing
    is lost, since the previous content stays in the history)."""
    name = workspace_path(path)
    blob = blobs.put(data)
    return _append(
        session,
        workspace_id,
        name,
        blob=blob,
        size=len(data),
        base=base,
        author=author,
        message=message,
    )


def add_new(
    session: Session,
    blobs: BlobStore,
    workspace_id: str,
    contents: Iterable[tuple[str, bytes]],
    *,
    author: User | None,
    message: str,
) -> list[RevisionInfo]:
    """Revision 1 of each of several new files (an imported or seeded workspace)."""
    return [
        save(session, blobs, workspace_id, path, data, base=0, author=author, message=message)
        for path, data in contents
    ]


def delete(
    session: Session,
    workspace_id: str,
    path: str,
    *,
    base: int | None,
    author: User | None,
    message: str = "",
) -> RevisionInfo:
    """Delete a file by a revision without content; its history stays."""
    revision(session, workspace_id, path)  # NotFoundError when there is nothing to delete
    return _append(
        session, workspace_id, path, blob=None, size=0, base=base, author=author, message=message
    )


def restore(
    session: Session,
    workspace_id: str,
    path: str,
    number: int,
    *,
    base: int | None,
    author: User | None,
) -> RevisionInfo:
    """A new revision with the content of revision ``number``."""
    old = revision(session, workspace_id, path, number)
    if old.blob is None:
        raise NotFoundError(f"revision {number} of {path!r} deleted the file; nothing to restore")
    return _append(
        session,
        workspace_id,
        path,
        blob=old.blob,
        size=old.size,
        base=base,
        author=author,
        message=f"restore revision {number}",
    )


def heads(session: Session, workspace_id: str) -> dict[str, str]:
    """Path -> blob of every file that exists now (a lean query: the compute routes ask it
    on every call)."""
    rows = session.execute(
        select(File.path, Revision.blob)
        .join(Revision, (Revision.file_id == File.id) & (Revision.number == File.head))
        .where(File.workspace_id == workspace_id, Revision.blob.is_not(None))
    )
    return {path: blob for path, blob in rows if blob is not None}
