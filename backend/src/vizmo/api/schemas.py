"""Request and response bodies of the REST API (the source of the OpenAPI document and of
the TypeScript types in ``shared-schema/``)."""

from __future__ import annotations

from datetime import datetime
from typing import Any

from pydantic import BaseModel, ConfigDict, Field

from vizmo.store.files import RevisionInfo
from vizmo.store.tables import Role, User, Workspace


class Health(BaseModel):
    status: str = Field(description="'ok' when the database answers")
    version: str
    database: str = Field(description="the database backend: sqlite or postgresql")


class LoginRequest(BaseModel):
    username: str = Field(max_length=64)
    password: str = Field(max_length=1024)


class UserOut(BaseModel):
    id: int
    username: str
    is_admin: bool
    disabled: bool
    created_at: datetime

    @classmethod
    def of(cls, user: User) -> UserOut:
        return cls(
            id=user.id,
            username=user.username,
            is_admin=user.is_admin,
            disabled=user.disabled,
            created_at=user.created_at,
        )


class Me(BaseModel):
    user: UserOut
    csrf: str | None = Field(
        description="with a session cookie: the value to send as X-CSRF-Token on unsafe "
        "requests (the same as the vizmo_csrf cookie); None with an API token"
    )


class PasswordChange(BaseModel):
    old_password: str = Field(max_length=1024)
    new_password: str = Field(max_length=1024)


class UserCreate(BaseModel):
    username: str = Field(max_length=64)
    password: str = Field(max_length=1024)
    is_admin: bool = False


class UserUpdate(BaseModel):
    password: str | None = Field(default=None, max_length=1024, description="reset it")
    is_admin: bool | None = None
    disabled: bool | None = None


class TokenCreate(BaseModel):
    name: str = Field(max_length=100)


class TokenOut(BaseModel):
    id: int
    name: str
    prefix: str = Field(description="the token's first characters, to recognize it")
    created_at: datetime
    last_used_at: datetime | None


class TokenCreated(TokenOut):
    token: str = Field(description="the secret, shown this once; send it as Bearer token")


class WorkspaceCreate(BaseModel):
    name: str = Field(max_length=200)
    description: str = Field(default="", max_length=10_000)


class WorkspaceUpdate(BaseModel):
    name: str | None = Field(default=None, max_length=200)
    description: str | None = Field(default=None, max_length=10_000)


class WorkspaceOut(BaseModel):
    id: str
    name: str
    description: str
    created_at: datetime
    role: Role = Field(description="the caller's role in it")

    @classmethod
    def of(cls, workspace: Workspace, role: Role) -> WorkspaceOut:
        return cls(
            id=workspace.id,
            name=workspace.name,
            description=workspace.description,
            created_at=workspace.created_at,
            role=role,
        )


class MemberOut(BaseModel):
    user_id: int
    username: str
    role: Role


class MemberSet(BaseModel):
    role: Role


class FileOut(BaseModel):
    model_config = ConfigDict(title="FileRevision")

    path: str
    revision: int = Field(description="revision number; send it as If-Match to save")
    size: int
    sha256: str | None = Field(description="content hash; None if this revision deleted it")
    author: str | None
    created_at: datetime
    message: str
    deleted: bool

    @classmethod
    def of(cls, info: RevisionInfo) -> FileOut:
        return cls(
            path=info.path,
            revision=info.number,
            size=info.size,
            sha256=info.blob,
            author=info.author,
            created_at=info.created_at,
            message=info.message,
            deleted=info.deleted,
        )


class RestoreRequest(BaseModel):
    revision: int = Field(ge=1, description="the revision whose content becomes the newest")


class EventOut(BaseModel):
    id: int
    type: str
    actor: str | None
    created_at: datetime
    payload: dict[str, Any]
