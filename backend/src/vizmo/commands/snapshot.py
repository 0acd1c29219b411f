"""``vizmo snapshot``: a PNG of an environment with its query, roadmap and path, or a movie
of its path playing (an ``--out`` ending in .mp4 or .webm), drawn by the same renderer as the
server's (the web app's render page in headless Chromium)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import TypeVar, cast

from vizmo.errors import FormatError
from vizmo.formats import query
from vizmo.formats.registry import read_environment, read_path, read_roadmap
from vizmo.formats.textio import write_bytes_atomic
from vizmo.model import Path as RobotPath
from vizmo.render import CAMERAS, Renderer, RendererUnavailableError, View, scene_job
from vizmo.render.job import MEDIA_TYPES, Movie, MovieFormat

P = TypeVar("P", bound=argparse.ArgumentParser)
EXIT_BAD_INPUT = 2


def _size(text: str) -> tuple[int, int]:
    width, sep, height = text.lower().partition("x")
    if not sep or not width.isdigit() or not height.isdigit():
        raise argparse.ArgumentTypeError(f"expected WIDTHxHEIGHT, e.g. 1280x720, got {text!r}")
    return int(width), int(height)


def register(commands: argparse._SubParsersAction[P]) -> None:
    """Add ``vizmo snapshot`` to the ``vizmo`` parser's subcommands."""
    parser = commands.add_parser("snapshot", help="render a scene to a PNG, or a path to a movie")
    parser.add_argument("env", metavar="ENV")
    parser.add_argument("--query")
    parser.add_argument("--map")
    parser.add_argument("--path")
    parser.add_argument("--size", type=_size, default=(1280, 720), metavar="WxH")
    parser.add_argument("--camera", choices=CAMERAS, help="a preset view (default: the fit)")
    parser.add_argument(
        "--frame", type=int, default=0, help="the path frame shown (a movie's first)"
    )
    parser.add_argument("--fps", type=float, default=30.0, help="a movie's frames a second")
    parser.add_argument(
        "--every", type=int, default=1, metavar="K", help="a movie shows every K-th path frame"
    )
    parser.add_argument("--out", required=True, metavar="FILE.png|.mp4|.webm")
    parser.set_defaults(run=run)


def _movie(args: argparse.Namespace, path: RobotPath | None) -> Movie | None:
    """The movie ``--out`` asks for (None: a picture); a ValueError when it cannot be."""
    kind = Path(args.out).suffix.lower().removeprefix(".")
    if kind not in MEDIA_TYPES:
        return None
    if path is None:
        raise ValueError("a movie plays a path: give --path")
    if args.every < 1:
        raise ValueError("--every is a whole number from 1")
    frames = tuple(range(args.frame, path.frame_count, args.every))
    if not frames:
        raise ValueError(f"the path has {path.frame_count} frames: none from --frame {args.frame}")
    return Movie(format=cast(MovieFormat, kind), fps=args.fps, frames=frames)


def run(args: argparse.Namespace) -> int:
    from vizmo.api.settings import Settings

    width, height = args.size
    try:
        view = View(width, height, camera=args.camera, frame=args.frame)
    except ValueError as error:
        print(f"vizmo snapshot: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    environment = read_environment(args.env)
    roadmap = read_roadmap(args.map, environment) if args.map else None
    path = read_path(args.path, environment) if args.path else None
    queries = query.read(args.query, environment=environment) if args.query else None
    try:
        movie = _movie(args, path)
    except ValueError as error:
        print(f"vizmo snapshot: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    try:
        job = scene_job(
            environment, roadmap=roadmap, path=path, queries=queries, view=view, movie=movie
        )
    except ValueError as error:
        shown = args.path or args.map or args.query or args.env
        raise FormatError(f"these files do not fit together: {error}", file=shown) from None
    frontend = Settings.from_environment(Path(".")).frontend
    try:
        with Renderer(frontend) as renderer:
            drawn = renderer.render(job)
    except RendererUnavailableError as error:
        print(f"vizmo snapshot: {error}", file=sys.stderr)
        return 1
    write_bytes_atomic(args.out, drawn)
    told = {"out": args.out, "width": width, "height": height, "bytes": len(drawn)}
    if movie is not None:
        told["frames"] = len(movie.frames)
    print(json.dumps(told))
    return 0
