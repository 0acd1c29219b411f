"""The workspace WebSocket's messages, and the payloads of the events it carries. Every
message is a JSON object with a ``type``; these models are its schema (exported to
``shared-schema/`` for the client)."""

from __future__ import annotations

from datetime import datetime
from typing import Annotated, Any, Literal

from pydantic import BaseModel, Field, TypeAdapter

from vizmo.jobs.records import JobFinished, JobProgressed
from vizmo.store.tables import Role


class ChangedFile(BaseModel):
    path: str
    revision: int
    deleted: bool = False


class FilesChanged(BaseModel):
    """Payload of a ``files_changed`` event: files saved, uploaded, restored or deleted."""

    files: list[ChangedFile]
    message: str = ""


class PresentUser(BaseModel):
    user_id: int
    username: str
    connections: int = Field(description="open connections of this user here")


class PresenceChanged(BaseModel):
    """Payload of a ``presence`` event: who is in the workspace now."""

    users: list[PresentUser]


class SceneEdit(BaseModel):
    """Payload of a ``scene_edit`` event: an edit applied to the shared scene by one client,
    for the others to apply (the editing commands define ``edit``)."""

    edit: dict[str, Any]
    connection: str | None = Field(
        default=None, description="the WebSocket connection that sent it, so it can skip it"
    )


EVENT_PAYLOADS: dict[str, type[BaseModel]] = {
    "files_changed": FilesChanged,
    "presence": PresenceChanged,
    "scene_edit": SceneEdit,
    "job_progress": JobProgressed,
    "job_finished": JobFinished,
}
"""Event type -> payload model; the jobs add theirs."""


class EventMessage(BaseModel):
    """Server -> client: one event of the workspace's log, in order of ``id``."""

    type: Literal["event"] = "event"
    id: int
    kind: str = Field(description="files_changed, presence, scene_edit, job_progress, ...")
    actor: str | None = Field(description="who caused it")
    created_at: datetime
    payload: dict[str, Any]


class HelloMessage(BaseModel):
    """Server -> client, first: the connection, the caller's role, who is here, and the id
    of the newest event (ask to resume after it when reconnecting)."""

    type: Literal["hello"] = "hello"
    connection: str
    role: Role
    last_event: int
    users: list[PresentUser]


class ErrorMessage(BaseModel):
    """Server -> client: a message that could not be taken (the connection stays open)."""

    type: Literal["error"] = "error"
    error: str
    message: str


class PongMessage(BaseModel):
    type: Literal["pong"] = "pong"


class PingMessage(BaseModel):
    """Client -> server: keep-alive; answered with ``pong``."""

    type: Literal["ping"] = "ping"


class SceneEditMessage(BaseModel):
    """Client -> server: apply an edit to the shared scene (editors and owners)."""

    type: Literal["scene_edit"] = "scene_edit"
    edit: dict[str, Any]


ClientMessage = Annotated[PingMessage | SceneEditMessage, Field(discriminator="type")]
ServerMessage = Annotated[
    HelloMessage | EventMessage | ErrorMessage | PongMessage, Field(discriminator="type")
]
CLIENT_MESSAGES: TypeAdapter[PingMessage | SceneEditMessage] = TypeAdapter(ClientMessage)
SERVER_MESSAGES: TypeAdapter[HelloMessage | EventMessage | ErrorMessage | PongMessage] = (
    TypeAdapter(ServerMessage)
)
