"""The shared schema (shared-schema/): generated deterministically from the models, committed
fresh (the TypeScript side is checked by ``make schema-check``), and its schemas accept what
the models produce and refuse what the server would refuse."""

from __future__ import annotations

import json
import tempfile
import typing
from collections.abc import Iterator
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import fastapi.routing
import jsonschema
import pytest
from fastapi import FastAPI
from fastapi.routing import APIRoute
from pydantic import BaseModel, TypeAdapter

from vizmo.api import schema_export
from vizmo.api.app import create_app
from vizmo.api.drafts import AppliedEdit, EditRequest
from vizmo.api.messages import (
    CLIENT_MESSAGES,
    EVENT_PAYLOADS,
    SERVER_MESSAGES,
    ChangedFile,
    ClientMessage,
    DraftDiscarded,
    ErrorMessage,
    EventMessage,
    FilesChanged,
    HelloMessage,
    PingMessage,
    PongMessage,
    PresenceChanged,
    PresentUser,
    SceneEditMessage,
    SelectionChanged,
    SelectMessage,
    ServerMessage,
)
from vizmo.api.settings import Settings
from vizmo.demo.scenes import arm, maze, narrow
from vizmo.editing import PutNodes, RemoveNodes, SetBoundary
from vizmo.jobs.records import (
    JobFileRef,
    JobFinished,
    JobProgressed,
    JobProgressValues,
    JobResult,
)
from vizmo.scene.document import SceneDocument, scene_document
from vizmo.scene.layouts import BUFFER_LAYOUTS, BufferLayout
from vizmo.store.tables import JobState, Role

SHARED = Path(__file__).resolve().parents[1] / "shared-schema"
NOW = datetime(2024, 5, 1, 12, 30, tzinfo=UTC)
USERS = [PresentUser(user_id=1, username="admin", connections=2)]

PAYLOADS: dict[str, BaseModel] = {
    "files_changed": FilesChanged(
        files=[ChangedFile(path="a/b.env", revision=3), ChangedFile(path="c.g", revision=2)],
        message="uploaded",
    ),
    "presence": PresenceChanged(users=USERS),
    "scene_edit": AppliedEdit(
        id="e1",
        connection="c1",
        env="a.env",
        file="a.map",
        label="add a node",
        edit=PutNodes(ids=[7], configs=[[0.0, 1.0]]),
        inverse=RemoveNodes(ids=[7]),
        revision=2,
        version=1,
        invalid_nodes=[7],
    ),
    "draft_discarded": DraftDiscarded(path="a.map"),
    "selection": SelectionChanged(connection="c1", selection={"kind": "node", "id": 7}),
    "job_progress": JobProgressed(
        job_id="j1",
        state=JobState.RUNNING,
        progress=JobProgressValues(
            elapsed=1.5, nodes=40, edges=80, components=2, collision_checks=9000
        ),
    ),
    "job_finished": JobFinished(
        job_id="j1",
        state=JobState.SUCCEEDED,
        result=JobResult(
            solved=True,
            exact=True,
            time=0.4,
            nodes=40,
            edges=80,
            connected_components=1,
            path_length=12.5,
            simplified_length=10.0,
            collision_checks=9000,
            files=[JobFileRef(path="a-PRM-7.map", revision=1)],
        ),
        error=None,
        files=[JobFileRef(path="a-PRM-7.map", revision=1)],
    ),
}
EDIT = EditRequest(id="e2", env="a.env", file="a.env", edit=SetBoundary(boundary=None))
CLIENT: list[BaseModel] = [
    PingMessage(),
    SceneEditMessage(edit=EDIT),
    SelectMessage(selection={"kind": "body", "index": 2}),
]
SERVER: list[BaseModel] = [
    HelloMessage(connection="c1", role=Role.EDITOR, last_event=7, users=USERS),
    *(
        EventMessage(
            id=8 + i, kind=kind, actor="admin", created_at=NOW, payload=p.model_dump(mode="json")
        )
        for i, (kind, p) in enumerate(PAYLOADS.items())
    ),
    EventMessage(id=20, kind="presence", actor=None, created_at=NOW, payload={"users": []}),
    ErrorMessage(error="bad_message", message="unknown message type"),
    PongMessage(),
]
REFUSED: list[dict[str, Any]] = [
    {},
    {"edit": {"op": "move"}},
    {"type": "nope"},
    {"type": "scene_edit"},
    {"type": "hello", "connection": "c1"},
    {"type": "hello", "connection": "c1", "role": "boss", "last_event": 1, "users": []},
]
"""Messages the models refuse either way; so must the schemas."""


@pytest.fixture(scope="module")
def files() -> dict[str, str]:
    return schema_export.generated_files()


@pytest.fixture(scope="module")
def openapi(files: dict[str, str]) -> dict[str, Any]:
    document: dict[str, Any] = json.loads(files[schema_export.OPENAPI])
    return document


def union_members(union: object) -> list[type[BaseModel]]:
    (members, *_metadata) = typing.get_args(union)
    return list(typing.get_args(members))


def test_generation_is_deterministic(files: dict[str, str]) -> None:
    assert schema_export.generated_files() == files
    assert list(files) == sorted(files)
    assert all(text.endswith("\n") and not text.endswith("\n\n") for text in files.values())


def test_committed_files_are_fresh(files: dict[str, str]) -> None:
    stale = schema_export.stale_files(SHARED, files)
    assert not stale, f"shared-schema is stale: run make schema ({', '.join(stale)})"


def test_no_machine_paths(files: dict[str, str]) -> None:
    for name, text in files.items():
        assert tempfile.gettempdir() not in text, name
        assert "vizmo-schema-" not in text, name
        assert str(Path.home()) not in text, name


def test_app_creation_keeps_out_of_the_data_folder(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    schema_export.openapi_document()
    assert list(tmp_path.iterdir()) == []


def test_command_line_writes_and_checks(
    tmp_path: Path,
    files: dict[str, str],
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    monkeypatch.setattr(schema_export, "generated_files", lambda: files)
    folder = tmp_path / "shared"
    assert schema_export.main(["--check", str(folder)]) == 1
    assert schema_export.main([str(folder)]) == 0
    assert {str(p.relative_to(folder)) for p in folder.rglob("*") if p.is_file()} == set(files)
    assert schema_export.main(["--check", str(folder)]) == 0
    capsys.readouterr()
    (folder / schema_export.BUFFERS).write_text("{}\n")
    assert schema_export.main(["--check", str(folder)]) == 1
    assert schema_export.BUFFERS in capsys.readouterr().err
    assert schema_export.main([str(folder)]) == 0
    assert capsys.readouterr().out.strip() == f"wrote {folder / schema_export.BUFFERS}"


def test_messages_round_trip() -> None:
    for message in CLIENT:
        assert CLIENT_MESSAGES.validate_json(message.model_dump_json()) == message
    for message in SERVER:
        assert SERVER_MESSAGES.validate_json(message.model_dump_json()) == message
    for kind, payload in PAYLOADS.items():
        assert EVENT_PAYLOADS[kind].model_validate_json(payload.model_dump_json()) == payload


def validators(files: dict[str, str], openapi: dict[str, Any], name: str) -> Iterator[Any]:
    """Validators of the schema ``name`` in ws-messages.schema.json and in openapi.json."""
    messages = json.loads(files[schema_export.WS_MESSAGES])
    jsonschema.Draft202012Validator.check_schema(messages)
    messages.pop("anyOf")  # any message: the root, here replaced by the schema asked for
    yield jsonschema.Draft202012Validator({**messages, "$ref": f"#/$defs/{name}"})
    yield jsonschema.Draft202012Validator(
        {
            "$schema": schema_export.DIALECT,
            "components": openapi["components"],
            "$ref": f"#/components/schemas/{name}",
        }
    )


def test_message_schemas_accept_the_models_messages(
    files: dict[str, str], openapi: dict[str, Any]
) -> None:
    for name, messages in [("ClientMessage", CLIENT), ("ServerMessage", SERVER)]:
        for validator in validators(files, openapi, name):
            for message in messages:
                validator.validate(message.model_dump(mode="json"))
    any_message = jsonschema.Draft202012Validator(json.loads(files[schema_export.WS_MESSAGES]))
    for message in [*CLIENT, *SERVER]:
        any_message.validate(message.model_dump(mode="json"))
    for validator in validators(files, openapi, "EventPayloads"):
        validator.validate({kind: p.model_dump(mode="json") for kind, p in PAYLOADS.items()})


def test_message_schemas_refuse_what_the_models_refuse(
    files: dict[str, str], openapi: dict[str, Any]
) -> None:
    for refused in REFUSED:
        assert _accepting(refused) == [], refused
    for name in ["ClientMessage", "ServerMessage"]:
        for validator in validators(files, openapi, name):
            for refused in REFUSED:
                assert not validator.is_valid(refused), (name, refused)
            other = SERVER if name == "ClientMessage" else CLIENT
            for message in other:
                assert not validator.is_valid(message.model_dump(mode="json")), (name, message)


def _accepting(value: dict[str, Any]) -> list[TypeAdapter[Any]]:
    """The message adapters that take ``value``."""
    out: list[TypeAdapter[Any]] = []
    for adapter in (CLIENT_MESSAGES, SERVER_MESSAGES):
        try:
            adapter.validate_python(value)
        except ValueError:
            continue
        out.append(adapter)
    return out


def test_event_payloads_cover_every_event_kind(openapi: dict[str, Any]) -> None:
    payloads = openapi["components"]["schemas"]["EventPayloads"]
    assert sorted(payloads["properties"]) == sorted(EVENT_PAYLOADS)
    for kind, model in EVENT_PAYLOADS.items():
        ref = payloads["properties"][kind]["$ref"]
        assert ref == f"#/components/schemas/{model.__name__}"
    assert set(PAYLOADS) <= set(EVENT_PAYLOADS)


def test_scene_documents_match_the_schema(files: dict[str, str], openapi: dict[str, Any]) -> None:
    validator = jsonschema.Draft202012Validator(
        {
            "$schema": schema_export.DIALECT,
            "components": openapi["components"],
            "$ref": "#/components/schemas/SceneDocument",
        }
    )
    for demo in (narrow(), arm(), maze()):
        document = scene_document(demo.environment, queries=demo.queries)
        data = document.model_dump(mode="json")
        validator.validate(data)
        assert SceneDocument.model_validate(data) == document


def test_buffer_layouts_are_data_and_schema(files: dict[str, str]) -> None:
    layouts = TypeAdapter(dict[str, BufferLayout]).validate_json(files[schema_export.BUFFERS])
    assert layouts == BUFFER_LAYOUTS
    for layout in BUFFER_LAYOUTS.values():
        assert f"magic `{layout.magic}`" in files[schema_export.README]
    schema = json.loads(files[schema_export.BUFFERS_SCHEMA])
    jsonschema.Draft202012Validator.check_schema(schema)
    validator = jsonschema.Draft202012Validator(schema)
    validator.validate(json.loads(files[schema_export.BUFFERS]))
    assert not validator.is_valid({"mesh": {"kind": "mesh", "magic": "VZMS"}})


def test_readme_gives_section_offsets(files: dict[str, str]) -> None:
    readme = files[schema_export.README]
    assert "| 16 + 12·V | indices | uint32 | (F, 3) | 12·F | Uint32Array |" in readme
    assert "| 16 + 12·N + 8·E | components | uint32 | (N) | 4·N | Uint32Array |" in readme
    assert "Total: 16 + 28·T·B bytes." in readme
    assert "make schema" in readme


def response_models(annotation: object) -> Iterator[type[BaseModel]]:
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        yield annotation
    for argument in typing.get_args(annotation):
        yield from response_models(argument)


def api_routes(app: FastAPI) -> list[APIRoute]:
    """The app's API routes, its included routers' too (newer FastAPI keeps those apart)."""
    contexts = getattr(fastapi.routing, "iter_route_contexts", None)
    routes = app.routes if contexts is None else [c.original_route for c in contexts(app.routes)]
    return [route for route in routes if isinstance(route, APIRoute)]


def test_every_response_model_is_a_component(tmp_path: Path, openapi: dict[str, Any]) -> None:
    schemas = openapi["components"]["schemas"]
    app = create_app(Settings(data=tmp_path, seed_demos=False))
    models = {model for route in api_routes(app) for model in response_models(route.response_model)}
    app.state.services.db.dispose()
    assert {"Health", "Me", "FileOut", "WorkspaceOut"} <= {m.__name__ for m in models}
    missing = [
        m.__name__
        for m in models
        if m.__name__ not in schemas and f"{m.__name__}-Output" not in schemas
    ]
    assert not missing


def references(value: object) -> Iterator[str]:
    if isinstance(value, dict):
        for key, item in value.items():
            if key == "$ref" and isinstance(item, str):
                yield item
            else:
                yield from references(item)
    elif isinstance(value, list):
        for item in value:
            yield from references(item)


def test_every_reference_resolves(files: dict[str, str], openapi: dict[str, Any]) -> None:
    components = {f"#/components/schemas/{name}" for name in openapi["components"]["schemas"]}
    assert set(references(openapi)) <= components
    for name in [schema_export.WS_MESSAGES, schema_export.BUFFERS_SCHEMA]:
        schema = json.loads(files[name])
        assert set(references(schema)) <= {f"#/$defs/{name}" for name in schema["$defs"]}


def test_shared_models_are_components(openapi: dict[str, Any]) -> None:
    schemas = openapi["components"]["schemas"]
    models: list[type[BaseModel]] = [
        *union_members(ClientMessage),
        *union_members(ServerMessage),
        *EVENT_PAYLOADS.values(),
        SceneDocument,
        BufferLayout,
    ]
    assert {m.__name__ for m in models} <= set(schemas)
    for name in ["ClientMessage", "ServerMessage", "EventPayloads", "BufferLayouts"]:
        assert name in schemas
    for name in ["ClientMessage", "ServerMessage"]:
        for ref in schemas[name]["discriminator"]["mapping"].values():
            member = schemas[ref.rsplit("/", 1)[1]]
            assert "type" in member["required"], ref
