"""``vizmo load URL``: a bounded load run against a service (see :mod:`vizmo.client.load`):
simulated users for a while, then the WebSocket fan-out. Prints the figures as JSON and exits
1 when anything went wrong (each error on stderr too), 2 when the run could not start."""

from __future__ import annotations

import argparse
import asyncio
import getpass
import json
import os
import sys
from typing import TypeVar

P = TypeVar("P", bound=argparse.ArgumentParser)
EXIT_BAD_INPUT = 2


def register(commands: argparse._SubParsersAction[P]) -> None:
    """Add ``vizmo load`` to the ``vizmo`` parser's subcommands."""
    parser = commands.add_parser("load", help="load a service: users, jobs, snapshots, sockets")
    parser.add_argument("url", metavar="URL")
    parser.add_argument("--user", default="admin", help="an account that owns the demos")
    parser.add_argument("--password", help="default: VIZMO_PASSWORD, else a prompt")
    parser.add_argument("--users", type=int, default=50, help="simulated users (0: none)")
    parser.add_argument("--seconds", type=float, default=60.0, help="how long they act")
    parser.add_argument("--think", type=float, help="mean seconds between acts (default 2)")
    parser.add_argument("--sockets", type=int, default=200, help="WebSocket clients (0: none)")
    parser.add_argument("--broadcasts", type=int, default=20, help="events sent to them all")
    parser.add_argument("--demo", help="the demo workspace the run copies (default maze)")
    parser.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from vizmo.client.load import DEMO, THINK, RequestError, error_summary
    from vizmo.client.load import run as load

    password = args.password or os.environ.get("VIZMO_PASSWORD") or getpass.getpass()
    try:
        report = asyncio.run(
            load(
                args.url,
                args.user,
                password,
                users=args.users,
                seconds=args.seconds,
                sockets=args.sockets,
                broadcasts=args.broadcasts,
                demo=args.demo or DEMO,
                think=THINK if args.think is None else args.think,
            )
        )
    except (RequestError, LookupError) as error:  # it could not begin (or end)
        print(f"vizmo load: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    print(json.dumps(report.summary(), indent=2))
    for found in error_summary(report.errors):
        print(
            f"vizmo load: {found['action']}: {found['reason']} ({found['count']}x)", file=sys.stderr
        )
    return 1 if report.errors else 0
