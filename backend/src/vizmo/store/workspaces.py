"""Workspaces and their members. Access is by membership alone: an admin who is not a member
of a workspace cannot open it either."""

from __future__ import annotations

import secrets

from sqlalchemy import func, select
from sqlalchemy.orm import Session

from vizmo.store.errors import ConflictError, InvalidInputError, NotFoundError
from vizmo.store.tables import Member, Role, User, Workspace

MAX_NAME = 200


def _check_name(name: str) -> str:
    cleaned = name.strip()
    if not cleaned or len(cleaned) > MAX_NAME:
        raise InvalidInputError(f"a workspace name is 1-{MAX_NAME} characters", name=name)
    return cleaned


def create_workspace(session: Session, owner: User, name: str, description: str = "") -> Workspace:
    workspace = Workspace(
        id=secrets.token_hex(8),
        name=_check_name(name),
        description=description,
        created_by=owner.id,
    )
    session.add(workspace)
    session.flush()  # the member row's foreign key needs the workspace row first
    session.add(Member(workspace_id=workspace.id, user_id=owner.id, role=Role.OWNER.value))
    session.flush()
    return workspace


def workspace_and_role(
    session: Session, workspace_id: str, user: User
) -> tuple[Workspace | None, Role | None]:
    """The workspace and the user's role in it (None if not a member), in one query."""
    row = session.execute(
        select(Workspace, Member.role)
        .outerjoin(Member, (Member.workspace_id == Workspace.id) & (Member.user_id == user.id))
        .where(Workspace.id == workspace_id)
    ).first()
    if row is None:
        return None, None
    return row[0], None if row[1] is None else Role(row[1])


def user_workspaces(session: Session, user: User) -> list[tuple[Workspace, Role]]:
    rows = session.execute(
        select(Workspace, Member.role)
        .join(Member, Member.workspace_id == Workspace.id)
        .where(Member.user_id == user.id)
        .order_by(Workspace.created_at, Workspace.id)
    )
    return [(workspace, Role(role)) for workspace, role in rows]


def get_workspace(session: Session, workspace_id: str) -> Workspace:
    workspace = session.get(Workspace, workspace_id)
    if workspace is None:
        raise NotFoundError("no such workspace")
    return workspace


def update_workspace(
    session: Session, workspace: Workspace, *, name: str | None, description: str | None
) -> None:
    if name is not None:
        workspace.name = _check_name(name)
    if description is not None:
        workspace.description = description


def delete_workspace(session: Session, workspace: Workspace) -> None:
    session.delete(workspace)


def members(session: Session, workspace_id: str) -> list[tuple[User, Role]]:
    rows = session.execute(
        select(User, Member.role)
        .join(Member, Member.user_id == User.id)
        .where(Member.workspace_id == workspace_id)
        .order_by(User.username)
    )
    return [(user, Role(role)) for user, role in rows]


def _owner_count(session: Session, workspace_id: str) -> int:
    return (
        session.scalar(
            select(func.count())
            .select_from(Member)
            .where(Member.workspace_id == workspace_id, Member.role == Role.OWNER.value)
        )
        or 0
    )


def set_member(session: Session, workspace_id: str, user: User, role: Role) -> None:
    """Add ``user`` with ``role``, or change the role; a workspace keeps at least one owner."""
    member = session.get(Member, (workspace_id, user.id))
    if member is None:
        session.add(Member(workspace_id=workspace_id, user_id=user.id, role=role.value))
        return
    if (
        member.role == Role.OWNER.value
        and role != Role.OWNER
        and _owner_count(session, workspace_id) <= 1
    ):
        raise ConflictError("a workspace needs at least one owner")
    member.role = role.value


def remove_member(session: Session, workspace_id: str, user: User) -> None:
    member = session.get(Member, (workspace_id, user.id))
    if member is None:
        raise NotFoundError(f"{user.username} is not a member")
    if member.role == Role.OWNER.value and _owner_count(session, workspace_id) <= 1:
        raise ConflictError("a workspace needs at least one owner")
    session.delete(member)
