"""The shared schema: the files of ``shared-schema/`` that the web client imports, all
generated from the pydantic models, which are the one source.

- ``openapi.json``: the REST API, its components extended with the WebSocket messages, the
  event payloads, the scene document and the buffer layouts, so that one TypeScript
  generation (openapi-typescript, ``make schema``) covers everything;
- ``ws-messages.schema.json``: JSON Schema of the WebSocket messages and event payloads;
- ``buffers.schema.json`` and ``buffers.json``: the binary buffer layouts, as a schema and as
  data;
- ``README.md``: the binary buffers byte by byte, and how to regenerate.

``python -m vizmo.api.schema_export [--check] [DIR]`` writes them into DIR (default
``shared-schema`` in the current folder); with ``--check`` it writes nothing and exits 1,
naming the stale files, when DIR's differ from freshly generated ones.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import tempfile
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from vizmo.scene.layouts import BUFFER_LAYOUTS, BufferLayout, BufferSection

from .app import create_app
from .openapi import message_definitions, scene_definitions
from .settings import Settings

JsonObject = dict[str, Any]

DIALECT = "https://json-schema.org/draft/2020-12/schema"
JSON_SCHEMA_REFS = "#/$defs/{model}"

OPENAPI = "openapi.json"
WS_MESSAGES = "ws-messages.schema.json"
BUFFERS_SCHEMA = "buffers.schema.json"
BUFFERS = "buffers.json"
README = "README.md"

TYPED_ARRAYS = {
    "float32": "Float32Array",
    "float64": "Float64Array",
    "int8": "Int8Array",
    "int16": "Int16Array",
    "int32": "Int32Array",
    "uint8": "Uint8Array",
    "uint16": "Uint16Array",
    "uint32": "Uint32Array",
}
"""dtype -> the JavaScript typed array that views it."""


def json_text(value: object) -> str:
    """The one JSON style of the generated files: sorted keys, 2-space indent, newline."""
    return json.dumps(value, indent=2, sort_keys=True, ensure_ascii=False) + "\n"


def openapi_document() -> JsonObject:
    """The app's OpenAPI document (see :mod:`vizmo.api.openapi`). The app is made over a
    throwaway data folder (and never started), so the real one is not touched."""
    with tempfile.TemporaryDirectory(prefix="vizmo-schema-") as folder:
        app = create_app(Settings(data=Path(folder), seed_demos=False))
        try:
            document: JsonObject = json.loads(json.dumps(app.openapi()))
        finally:
            app.state.services.db.dispose()
    return document


def messages_schema() -> JsonObject:
    return {
        "$schema": DIALECT,
        "title": "Vizmo WebSocket messages",
        "description": "A message of the workspace WebSocket, either way (ClientMessage: client "
        "to server, ServerMessage: server to client). EventPayloads gives the payload model of "
        "each event kind.",
        "anyOf": [{"$ref": "#/$defs/ClientMessage"}, {"$ref": "#/$defs/ServerMessage"}],
        "$defs": message_definitions(JSON_SCHEMA_REFS),
    }


def buffers_schema() -> JsonObject:
    definitions = scene_definitions(JSON_SCHEMA_REFS)
    keep = {"BufferLayouts", BufferLayout.__name__, BufferSection.__name__}
    return {
        "$schema": DIALECT,
        "title": "Vizmo binary buffer layouts",
        "description": "The content of buffers.json: buffer kind -> its layout.",
        "$ref": "#/$defs/BufferLayouts",
        "$defs": {name: schema for name, schema in definitions.items() if name in keep},
    }


def buffer_layouts() -> JsonObject:
    return {kind: layout.model_dump(mode="json") for kind, layout in BUFFER_LAYOUTS.items()}


def _itemsize(dtype: str) -> int:
    return np.dtype(dtype).itemsize


def _size_terms(section: BufferSection) -> tuple[int, tuple[str, ...]]:
    """A section's byte size as (constant factor, the counts it is multiplied by)."""
    factor = _itemsize(section.dtype)
    counts: list[str] = []
    for dimension in section.shape:
        if dimension.isdigit():
            factor *= int(dimension)
        else:
            counts.append(dimension)
    return factor, tuple(counts)


def _expression(constant: int, terms: Mapping[tuple[str, ...], int]) -> str:
    parts = [str(constant)] if constant or not terms else []
    parts += ["·".join([str(factor), *counts]) for counts, factor in terms.items()]
    return " + ".join(parts)


def _layout_section(layout: BufferLayout) -> list[str]:
    lines = [
        f"### `{layout.kind}`: magic `{layout.magic}`, version {layout.version}",
        "",
        layout.description,
        "",
        "| Offset | Header field | Type |",
        "| ---: | --- | --- |",
        f"| 0 | magic `{layout.magic}` | 4 ASCII bytes |",
        f"| 4 | version ({layout.version}) | uint32 |",
    ]
    lines += [f"| {8 + 4 * i} | {count} | uint32 |" for i, count in enumerate(layout.counts)]
    lines += [
        "",
        "| Offset | Section | dtype | Shape | Bytes | View |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    constant = layout.header_size
    terms: dict[tuple[str, ...], int] = {}
    aligned = True
    for section in layout.sections:
        itemsize = _itemsize(section.dtype)
        alignment = math.gcd(constant, *terms.values())
        aligned = aligned and alignment % itemsize == 0
        factor, counts = _size_terms(section)
        size = _expression(0, {counts: factor}) if counts else str(factor)
        shape = "(" + ", ".join(section.shape) + ")"
        view = TYPED_ARRAYS.get(section.dtype, "DataView")
        lines.append(
            f"| {_expression(constant, terms)} | {section.name} | {section.dtype} | {shape} "
            f"| {size} | {view} |"
        )
        if counts:
            terms[counts] = terms.get(counts, 0) + factor
        else:
            constant += factor
    lines += ["", f"Total: {_expression(constant, terms)} bytes."]
    if aligned:
        lines.append(
            "Every section starts at a multiple of its element size, so it can be viewed in "
            "place (for example `new Float32Array(buffer, offset, length)`), without copying."
        )
    else:
        lines.append(
            "Some sections do not start at a multiple of their element size: read them with "
            "a `DataView`, or copy them before viewing them as typed arrays."
        )
    return [*lines, ""]


def readme(layouts: Iterable[BufferLayout]) -> str:
    lines = [
        "# shared-schema",
        "",
        "Generated from the backend's pydantic models, the one source of the API's types, by",
        "`python -m vizmo.api.schema_export`, then `ts/api.d.ts` from `openapi.json`; only",
        "`package.json`, `package-lock.json`, `tsconfig.json`, `ts/index.ts` and `ts/checks.ts`",
        "are written by hand. Regenerate everything with `make schema`; `make schema-check`",
        "(part of `make test`) fails when a file is stale or the TypeScript does not check.",
        "",
        "| File | Content |",
        "| --- | --- |",
        f"| `{OPENAPI}` | The REST API (OpenAPI), its `components.schemas` extended with the "
        "WebSocket messages, the event payloads, the scene document and the buffer layouts |",
        f"| `{WS_MESSAGES}` | JSON Schema (draft 2020-12) of the WebSocket messages "
        "(`ClientMessage`, `ServerMessage`) and of the event payloads (`EventPayloads`) |",
        f"| `{BUFFERS_SCHEMA}` | JSON Schema of `{BUFFERS}` |",
        f"| `{BUFFERS}` | The binary buffer layouts, as data: buffer kind -> layout |",
        f"| `ts/api.d.ts` | TypeScript types generated from `{OPENAPI}` by openapi-typescript |",
        "| `ts/index.ts` | Short names for those types, checked by `tsc` |",
        "| `ts/checks.ts` | Compile-time checks that the message unions narrow on `type` |",
        "",
        "## Binary buffers",
        "",
        "Heavy arrays travel as binary buffers, all little-endian. A buffer starts with a",
        "header: its magic (4 ASCII bytes), a uint32 version, then one uint32 per count. The",
        "sections follow without padding, each one contiguous array of its dtype in C order",
        "(the last dimension varies fastest); a shape's dimensions are counts of the header",
        "or literal sizes.",
        "",
    ]
    for layout in layouts:
        lines += _layout_section(layout)
    return "\n".join(lines)


def generated_files() -> dict[str, str]:
    """Path inside ``shared-schema/`` -> content, for every file generated from Python."""
    files = {
        OPENAPI: json_text(openapi_document()),
        WS_MESSAGES: json_text(messages_schema()),
        BUFFERS_SCHEMA: json_text(buffers_schema()),
        BUFFERS: json_text(buffer_layouts()),
        README: readme(BUFFER_LAYOUTS.values()),
    }
    return dict(sorted(files.items()))


def write_files(directory: Path, files: Mapping[str, str]) -> list[str]:
    """Write the files that differ (others keep their times); the paths written."""
    written = []
    for name, text in files.items():
        target = directory / name
        if target.is_file() and target.read_text(encoding="utf-8") == text:
            continue
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_text(text, encoding="utf-8", newline="\n")
        written.append(name)
    return written


def stale_files(directory: Path, files: Mapping[str, str]) -> list[str]:
    """The files missing from ``directory`` or different there."""
    return [
        name
        for name, text in files.items()
        if not (directory / name).is_file()
        or (directory / name).read_text(encoding="utf-8") != text
    ]


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m vizmo.api.schema_export",
        description="Write the shared schema (OpenAPI, JSON Schemas, buffer layouts, README) "
        "generated from the pydantic models.",
    )
    parser.add_argument(
        "--check",
        action="store_true",
        help="write nothing; exit 1, naming them, if some files are missing or stale",
    )
    parser.add_argument(
        "directory",
        nargs="?",
        type=Path,
        default=Path("shared-schema"),
        help="where the files go (default: shared-schema)",
    )
    args = parser.parse_args(argv)
    directory: Path = args.directory
    files = generated_files()
    if args.check:
        stale = stale_files(directory, files)
        if stale:
            print(f"{directory} is stale (run make schema): {', '.join(stale)}", file=sys.stderr)
            return 1
        return 0
    for name in write_files(directory, files):
        print(f"wrote {directory / name}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
