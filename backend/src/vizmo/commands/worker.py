"""``vizmo worker``: a Celery worker that runs planner jobs (``VIZMO_JOBS=celery``), reached
through the Redis at ``VIZMO_REDIS_URL`` (or ``--redis``). Each job runs in a process of its
own under one of the worker's ``--concurrency`` pool processes (see
:mod:`vizmo.jobs.celery_app`)."""

from __future__ import annotations

import argparse
import os
import sys
from typing import TypeVar

EXIT_BAD_INPUT = 2
P = TypeVar("P", bound=argparse.ArgumentParser)


def _positive(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a whole number: {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {value}")
    return value


def _default_concurrency() -> int:
    named = os.environ.get("VIZMO_JOB_WORKERS", "")
    return int(named) if named.isdigit() and int(named) > 0 else 2


def _worker(args: argparse.Namespace) -> int:
    url = args.redis or os.environ.get("VIZMO_REDIS_URL", "")
    if not url:
        print("vizmo worker: set VIZMO_REDIS_URL (or pass --redis URL)", file=sys.stderr)
        return EXIT_BAD_INPUT
    from vizmo.jobs.celery_app import create_celery

    argv = [
        "worker",
        f"--concurrency={args.concurrency}",
        "--pool=threads",
        f"--loglevel={args.loglevel}",
        "--without-gossip",
        "--without-mingle",
    ]
    if args.hostname:
        argv.append(f"--hostname={args.hostname}")
    create_celery(url).worker_main(argv)
    return 0


def register(commands: argparse._SubParsersAction[P]) -> None:
    """Add ``vizmo worker`` to the ``vizmo`` parser's subcommands."""
    worker = commands.add_parser("worker", help="run a Celery worker for planner jobs")
    worker.description = (
        "A Celery worker that runs planner jobs (VIZMO_JOBS=celery), reached through the "
        "Redis at VIZMO_REDIS_URL; each job runs in a process of its own."
    )
    worker.add_argument("--redis", metavar="URL", help="the broker (default: VIZMO_REDIS_URL)")
    worker.add_argument(
        "--concurrency",
        type=_positive,
        default=_default_concurrency(),
        metavar="N",
        help="jobs at once (default: VIZMO_JOB_WORKERS, else 2)",
    )
    worker.add_argument(
        "--loglevel",
        default="INFO",
        choices=["DEBUG", "INFO", "WARNING", "ERROR"],
        type=str.upper,
        help="Celery's log level",
    )
    worker.add_argument("--hostname", help="the worker's node name (default: celery@HOST)")
    worker.set_defaults(run=_worker)
