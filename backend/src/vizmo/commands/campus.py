"""``vizmo campus``: a real campus from an OpenStreetMap extract or a GeoJSON file (see
:mod:`vizmo.navigator.importing`), stored in the database the server uses (``import``) or
written as JSON (``convert``)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import TypeVar

from vizmo.formats.textio import write_text_atomic
from vizmo.navigator.importing import load_campus
from vizmo.navigator.osmtags import NAME_LENGTH

P = TypeVar("P", bound=argparse.ArgumentParser)


def _name(text: str) -> str:
    name = text.strip()
    if not name or len(name) > NAME_LENGTH:
        raise argparse.ArgumentTypeError(f"expected 1 to {NAME_LENGTH} characters, got {text!r}")
    return name


def register(commands: argparse._SubParsersAction[P]) -> None:
    """Add ``vizmo campus import`` and ``vizmo campus convert`` to the ``vizmo`` parser."""
    campus = commands.add_parser("campus", help="import a campus from OpenStreetMap or GeoJSON")
    actions = campus.add_subparsers(
        dest="campus_command", metavar="COMMAND", required=True, parser_class=type(campus)
    )
    into = actions.add_parser(
        "import", help="store a campus in the server's database, in place of one of its name"
    )
    into.add_argument("file", metavar="FILE", help=".osm XML or GeoJSON")
    into.add_argument("--name", type=_name, help="the campus' name (default: the file's)")
    into.add_argument(
        "--data", default="data", metavar="DIR", help="the data folder, as for vizmo serve"
    )
    into.add_argument("--public", action="store_true", help="serve its routes without a login")
    into.set_defaults(run=_import)
    convert = actions.add_parser("convert", help="write a campus as JSON (no database)")
    convert.add_argument("file", metavar="FILE", help=".osm XML or GeoJSON")
    convert.add_argument("--name", type=_name, help="the campus' name (default: the file's)")
    convert.add_argument("--out", required=True, metavar="CAMPUS.json")
    convert.set_defaults(run=_convert)


def _import(args: argparse.Namespace) -> int:
    from vizmo.api.settings import Settings
    from vizmo.store.campuses import put_campus
    from vizmo.store.database import Database

    imported = load_campus(args.file, args.name)
    settings = Settings.from_environment(Path(args.data))
    if not settings.database_url:  # SQLite in the data folder, which vizmo serve makes too
        settings.data.mkdir(parents=True, exist_ok=True)
    database = Database(settings.url)
    try:
        database.migrate()
        with database.write() as session:
            put_campus(session, imported.campus, public=args.public)
    finally:
        database.dispose()
    print(json.dumps({**imported.summary(), "public": args.public}))
    return 0


def _convert(args: argparse.Namespace) -> int:
    imported = load_campus(args.file, args.name)
    write_text_atomic(args.out, imported.campus.model_dump_json(indent=1) + "\n")
    print(json.dumps({**imported.summary(), "out": args.out}))
    return 0
