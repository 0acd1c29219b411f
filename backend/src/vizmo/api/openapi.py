"""The OpenAPI document the app serves: FastAPI's, its components extended with the schemas
that no route names but the client needs: the WebSocket messages, the event payloads, the
scene document and the binary buffer layouts (so one TypeScript generation covers them)."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

from fastapi import FastAPI
from fastapi.openapi.utils import get_openapi
from pydantic import TypeAdapter
from pydantic.json_schema import JsonSchemaMode

from vizmo.scene.document import SceneDocument
from vizmo.scene.layouts import BufferLayout

from .messages import CLIENT_MESSAGES, EVENT_PAYLOADS, SERVER_MESSAGES
from .problems import ErrorBody

JsonObject = dict[str, Any]
OPENAPI_REFS = "#/components/schemas/{model}"


def _definitions(
    named: Mapping[str, tuple[JsonSchemaMode, TypeAdapter[Any]]], ref_template: str
) -> tuple[dict[str, JsonObject], dict[str, JsonObject]]:
    """(name -> the type's schema, a ``$ref`` for a model; every definition they use), from
    one pydantic generation so that shared models are defined once."""
    inputs = [(name, mode, adapter) for name, (mode, adapter) in named.items()]
    keyed, top = TypeAdapter.json_schemas(inputs, ref_template=ref_template)
    schemas = {name: dict(keyed[name, mode]) for name, (mode, _adapter) in named.items()}
    return schemas, dict(top.get("$defs", {}))


def _ref_name(ref: str, ref_template: str) -> str:
    prefix = ref_template.removesuffix("{model}")
    if not ref.startswith(prefix):
        raise ValueError(f"{ref!r} is not a reference made with {ref_template!r}")
    return ref.removeprefix(prefix)


def _require_discriminator(
    union: JsonObject, definitions: dict[str, JsonObject], ref_template: str
) -> None:
    """Mark the discriminator required in each member of a tagged union: the models give it
    a default, but validation needs it in the input and serialization always writes it."""
    tag = union["discriminator"]["propertyName"]
    for ref in union["discriminator"]["mapping"].values():
        member = definitions[_ref_name(ref, ref_template)]
        required = {*member.get("required", []), tag}
        member["required"] = [name for name in member["properties"] if name in required]


def message_definitions(ref_template: str) -> dict[str, JsonObject]:
    """The schemas of the WebSocket messages: ``ClientMessage`` and ``ServerMessage`` (tagged
    unions on ``type``), every message model, and ``EventPayloads`` (event kind -> its
    payload model)."""
    named: dict[str, tuple[JsonSchemaMode, TypeAdapter[Any]]] = {
        "ClientMessage": ("validation", CLIENT_MESSAGES),
        "ServerMessage": ("serialization", SERVER_MESSAGES),
    }
    kinds = sorted(EVENT_PAYLOADS)
    for kind in kinds:
        named[f"payload {kind}"] = ("serialization", TypeAdapter(EVENT_PAYLOADS[kind]))
    schemas, definitions = _definitions(named, ref_template)
    unions = {
        "ClientMessage": "A message from the client to the server.",
        "ServerMessage": "A message from the server to the client.",
    }
    for name, description in unions.items():
        union = {"title": name, "description": description, **schemas[name]}
        _require_discriminator(union, definitions, ref_template)
        _add(definitions, name, union)
    _add(
        definitions,
        "EventPayloads",
        {
            "title": "EventPayloads",
            "description": "Event kind -> the model of its payload (the payload of an event "
            "message of that kind).",
            "type": "object",
            "properties": {kind: schemas[f"payload {kind}"] for kind in kinds},
            "required": kinds,
            "additionalProperties": False,
        },
    )
    return definitions


def scene_definitions(ref_template: str) -> dict[str, JsonObject]:
    """The schemas of the scene document and of the buffer layouts (``BufferLayouts``: the
    type of ``buffers.json``)."""
    named: dict[str, tuple[JsonSchemaMode, TypeAdapter[Any]]] = {
        "SceneDocument": ("serialization", TypeAdapter(SceneDocument)),
        "BufferLayouts": ("serialization", TypeAdapter(dict[str, BufferLayout])),
    }
    schemas, definitions = _definitions(named, ref_template)
    layouts = {
        "title": "BufferLayouts",
        "description": "Buffer kind -> its layout (the content of buffers.json).",
        **schemas["BufferLayouts"],
    }
    _add(definitions, "BufferLayouts", layouts)
    return definitions


def _without_null_defaults(schema: Any) -> Any:
    """The schema without ``"default": null`` entries, which FastAPI leaves out of the
    schemas it makes and pydantic writes: the same model, either way."""
    if isinstance(schema, dict):
        return {
            k: _without_null_defaults(v)
            for k, v in schema.items()
            if not (k == "default" and v is None)
        }
    if isinstance(schema, list):
        return [_without_null_defaults(v) for v in schema]
    return schema


def _add(definitions: dict[str, JsonObject], name: str, schema: JsonObject) -> None:
    if name in definitions:
        if _without_null_defaults(definitions[name]) != _without_null_defaults(schema):
            raise ValueError(f"two different schemas are named {name!r}: rename a model")
        return
    definitions[name] = schema


def _merge(definitions: dict[str, JsonObject], more: Mapping[str, JsonObject]) -> None:
    for name, schema in more.items():
        _add(definitions, name, schema)


def _declare_errors(document: JsonObject, schemas: dict[str, JsonObject]) -> None:
    """Every operation's refusals and errors (4XX, 5XX) declared as what the app answers,
    its one error shape, in place of FastAPI's own 422 body, which the app never sends."""
    schemas["ErrorBody"] = ErrorBody.model_json_schema(ref_template=OPENAPI_REFS)
    error = {
        "description": "A refusal or an error (see its `error` and `message`)",
        "content": {
            "application/json": {"schema": {"$ref": OPENAPI_REFS.format(model="ErrorBody")}}
        },
    }
    for operations in document.get("paths", {}).values():
        for operation in operations.values():
            responses = operation.setdefault("responses", {})
            responses.pop("422", None)
            responses.setdefault("4XX", error)
            responses.setdefault("5XX", error)
    for unused in ("HTTPValidationError", "ValidationError"):
        schemas.pop(unused, None)


def extend(document: JsonObject) -> JsonObject:
    """``document`` with the message, scene and buffer schemas added to its components, and
    the errors each operation may answer."""
    components = document.setdefault("components", {})
    schemas: dict[str, JsonObject] = components.setdefault("schemas", {})
    _merge(schemas, message_definitions(OPENAPI_REFS))
    _merge(schemas, scene_definitions(OPENAPI_REFS))
    _declare_errors(document, schemas)
    return document


def openapi_of(app: FastAPI) -> Callable[[], JsonObject]:
    """The function to install as ``app.openapi``: builds the extended document once."""

    def build() -> JsonObject:
        if app.openapi_schema is None:
            document = get_openapi(
                title=app.title,
                version=app.version,
                summary=app.summary,
                routes=app.routes,
            )
            app.openapi_schema = extend(document)
        return app.openapi_schema

    return build
