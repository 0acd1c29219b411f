"""The workspace WebSocket's messages, and the payloads of the events it carries. Every
message is a JSON object with a ``type``; these models are its schema (exported to
``shared-schema/`` for the client)."""

from __future__ import annotations

from datetime import datetime
from typing import Annotated, Any, Literal

from pydantic import BaseModel, Field, TypeAdapter

from vizmo.api.drafts import AppliedEdit, EditRequest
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


class DraftDiscarded(BaseModel):
    """Payload of a ``draft_discarded`` event: a file's unsaved edits were dropped (or saved
    under another name); it shows as saved again."""

    path: str


class SelectionChanged(BaseModel):
    """Payload of a ``selection`` event: what one connection has selected now (the client's
    own description of it, e.g. ``{"kind": "node", "id": 7}``), for the others to show."""

    connection: str
    selection: dict[str, Any]


EVENT_PAYLOADS: dict[str, type[BaseModel]] = {
    "files_changed": FilesChanged,
    "presence": PresenceChanged,
    "scene_edit": AppliedEdit,
    "draft_discarded": DraftDiscarded,
    "selection": SelectionChanged,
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
    edit_id: str | None = Field(default=None, description="the id of the edit refused")


class PongMessage(BaseModel):
    type: Literal["pong"] = "pong"


class PingMessage(BaseModel):
    """Client -> server: keep-alive; answered with ``pong``."""

    type: Literal["ping"] = "ping"


class SceneEditMessage(BaseModel):
    """Client -> server: apply an edit to a file's draft (editors and owners). It comes back
    to everyone as a ``scene_edit`` event, or to the sender as an ``error`` with its id."""

    type: Literal["scene_edit"] = "scene_edit"
    edit: EditRequest


class SelectMessage(BaseModel):
    """Client -> server: what this connection has selected (any member; shown to the others)."""

    type: Literal["select"] = "select"
    selection: dict[str, Any] = Field(description="small: at most 2,000 characters as JSON")


ClientMessage = Annotated[
    PingMessage | SceneEditMessage | SelectMessage, Field(discriminator="type")
]
ServerMessage = Annotated[
    HelloMessage | EventMessage | ErrorMessage | PongMessage, Field(discriminator="type")
]
CLIENT_MESSAGES: TypeAdapter[PingMessage | SceneEditMessage | SelectMessage] = TypeAdapter(
    ClientMessage
)
SERVER_MESSAGES: TypeAdapter[HelloMessage | EventMessage | ErrorMessage | PongMessage] = (
    TypeAdapter(ServerMessage)
)
