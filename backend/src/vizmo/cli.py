"""The ``vizmo`` command: JSON on stdout, ``FILE:LINE: message`` on stderr, exit 2 on bad input."""

from __future__ import annotations

import argparse
import copy
import json
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, NoReturn

from vizmo.commands import campus, load, plan, remote, snapshot, worker
from vizmo.errors import FormatError

EXIT_BAD_INPUT = 2


class _Parser(argparse.ArgumentParser):
    """argparse that reports usage errors in the command's one error form (exit 2)."""

    def error(self, message: str) -> NoReturn:
        self.print_usage(sys.stderr)
        print(f"{self.prog}: {message}", file=sys.stderr)
        sys.exit(EXIT_BAD_INPUT)


def _emit(document: dict[str, Any]) -> None:
    print(json.dumps(document, allow_nan=False, default=_json_default))


def _json_default(value: object) -> object:
    tolist = getattr(value, "tolist", None)
    if callable(tolist):
        return tolist()
    raise TypeError(f"not JSON serializable: {type(value).__name__}")


def _info(args: argparse.Namespace) -> int:
    from vizmo.formats.registry import read
    from vizmo.summary import summarize

    status = 0
    for name in args.files:
        try:
            _emit({"file": name, **summarize(read(name))})
        except FormatError as error:
            print(error.located(name), file=sys.stderr)
            status = EXIT_BAD_INPUT
    return status


def _convert(args: argparse.Namespace) -> int:
    from vizmo.conversion import convert

    _emit(convert(args.input, args.output, variant=args.variant, environment_file=args.env))
    return 0


def _check(args: argparse.Namespace) -> int:
    from vizmo.checking import check_files

    _emit(
        check_files(
            args.env,
            query_file=args.query,
            path_file=args.path,
            map_file=args.map,
            cfgs=args.cfg or [],
        )
    )
    return 0


def _demo(args: argparse.Namespace) -> int:
    from vizmo.demo.scenes import write_demos

    _emit({"written": [str(p) for p in write_demos(Path(args.folder))]})
    return 0


KEEP_ALIVE_SECONDS = 30
"""How long an idle connection stays open: longer than clients keep theirs (httpx 5 s), so
that the client closes first. With uvicorn's 5 s, a request sent on a connection as the
server closed it was reset (the load run's lone errors)."""


def _log_config() -> dict[str, Any]:
    """uvicorn's logging, and the root logger's, every record passed through the filter that
    redacts credentials (uvicorn's lines carry the WebSocket's ``?token=``)."""
    from uvicorn.config import LOGGING_CONFIG

    config = copy.deepcopy(LOGGING_CONFIG)
    config["filters"] = {"redact": {"()": "vizmo.redact.RedactSecrets"}}
    for handler in config["handlers"].values():
        handler["filters"] = ["redact"]
    # The app's own loggers (and the libraries'), warnings and up, through the same filter.
    config["root"] = {"handlers": ["default"], "level": "WARNING"}
    return config


def _serve(args: argparse.Namespace) -> int:
    import uvicorn

    from vizmo.api.app import create_app
    from vizmo.api.settings import Settings

    settings = Settings.from_environment(Path(args.data), render_at_start=True)
    app = create_app(settings)
    uvicorn.run(
        app,
        host=args.host,
        port=args.port,
        log_level="info",
        log_config=_log_config(),
        timeout_keep_alive=KEEP_ALIVE_SECONDS,
    )
    return 0


def build_parser() -> _Parser:
    parser = _Parser(prog="vizmo", description=__doc__)
    commands = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    info = commands.add_parser("info", help="summarize files: kind and counts")
    info.add_argument("files", nargs="+", metavar="FILE")
    info.set_defaults(run=_info)

    convert = commands.add_parser("convert", help="convert a file to another format")
    convert.add_argument("input", metavar="IN")
    convert.add_argument("output", metavar="OUT")
    convert.add_argument("--variant", help="the variant to write (e.g. current, legacy, plum)")
    convert.add_argument("--env", help="environment that gives the DOF units of cfg files")
    convert.set_defaults(run=_convert)

    check = commands.add_parser("check", help="validity of configurations and roadmap edges")
    check.add_argument("env", metavar="ENV")
    check.add_argument("--query")
    check.add_argument("--path")
    check.add_argument("--map")
    check.add_argument("--cfg", action="append", help='a configuration line, e.g. "0 1.5 2"')
    check.set_defaults(run=_check)

    demo = commands.add_parser("demo", help="write the demo problems into a folder")
    demo.add_argument("folder")
    demo.set_defaults(run=_demo)

    serve = commands.add_parser("serve", help="run the web app (API, WebSocket, SPA)")
    serve.add_argument("--host", default="127.0.0.1")
    serve.add_argument("--port", type=int, default=8000)
    serve.add_argument("--data", default="data", help="the data folder (database, files)")
    serve.set_defaults(run=_serve)

    worker.register(commands)
    remote.register(commands)
    plan.register(commands)
    snapshot.register(commands)
    load.register(commands)
    campus.register(commands)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    run: Callable[[argparse.Namespace], int] = args.run
    try:
        return run(args)
    except FormatError as error:
        print(error, file=sys.stderr)
        return EXIT_BAD_INPUT
    except OSError as error:
        print(f"{error.filename or 'vizmo'}: {error.strerror or error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except Exception as error:  # a bug, not bad input: say so in one line, exit 1
        print(f"vizmo: internal error: {type(error).__name__}: {error}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
