"""Workspace files as domain objects: the readers work on files in a folder (an environment
names its meshes relative to itself), so a workspace's newest revisions are checked out into
a folder of hard links to their blobs, named by a fingerprint of the whole set. Parsed
environments (with their collision worlds), roadmaps, paths and queries are cached by the
revisions of the files they were read from, so the compute routes cost a parse once and
then only the computation, and a save of one file keeps what other files made."""

from __future__ import annotations

import hashlib
import math
import os
import secrets
import shutil
import tempfile
import threading
import time
from collections import OrderedDict
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any, TypeVar

from vizmo.collision import CollisionWorld
from vizmo.errors import FormatError
from vizmo.formats import env as env_format
from vizmo.formats import opened
from vizmo.formats import query as query_format
from vizmo.formats.registry import read_environment, read_path, read_roadmap
from vizmo.model import Environment, QuerySet, Roadmap
from vizmo.model import Path as RobotPath
from vizmo.store import files
from vizmo.store.names import workspace_path

from .problems import ApiError, not_found
from .services import Services

T = TypeVar("T")
CACHE_ENTRIES = 32
KEPT_CHECKOUTS = 4
"""Checkouts kept per workspace whatever their age; older ones go once unused for
:data:`CHECKOUT_GRACE`."""
CHECKOUT_GRACE = 120.0
"""Seconds a checkout is kept after its last use: a request that took one reads its files
for a while after (under many saves, a checkout went before the request that took it had
read its files: a 500, or a 422 blaming a file that is there)."""


@dataclass(frozen=True)
class Checkout:
    workspace_id: str
    folder: Path
    fingerprint: str
    heads: dict[str, str]
    """Path -> blob of every file."""

    def local(self, path: str) -> Path:
        name = workspace_path(path)
        if name not in self.heads:
            raise not_found(f"no file {name!r} in this workspace")
        return self.folder / name

    def relative(self, text: str) -> str:
        return text.replace(str(self.folder) + os.sep, "")

    def version(self, paths: Iterable[str]) -> str:
        """A fingerprint of the revisions of some files (of their absence, for those not
        here): what a value made from them depends on."""
        return _fingerprint({path: self.heads.get(path, "") for path in paths})


@dataclass
class LoadedEnvironment:
    path: str
    environment: Environment
    """Its ``folder`` is where it was read from; it may be gone (the meshes are loaded)."""
    sources: dict[str, str] = field(default_factory=dict)
    """Workspace path -> blob of each file read for it: itself, its meshes, the robot and
    environment files it names; none for an environment made in memory (a draft)."""
    lock: threading.Lock = field(default_factory=threading.Lock)
    """fcl objects are not thread-safe: one computation at a time per world."""
    made: str = field(default_factory=lambda: secrets.token_hex(8))
    """Tells apart environments made in memory, which have no sources."""

    @cached_property
    def world(self) -> CollisionWorld:
        return CollisionWorld(self.environment)

    @property
    def version(self) -> str:
        """A fingerprint of its files' revisions (of itself, if made in memory): what a value
        made with it depends on."""
        return _fingerprint(self.sources) if self.sources else self.made

    def fresh_in(self, found: Checkout) -> bool:
        """Whether the checkout has the revisions of every file it was read from."""
        return all(found.heads.get(path) == blob for path, blob in self.sources.items())


class _Lru:
    def __init__(self, size: int) -> None:
        self.size = size
        self.items: OrderedDict[tuple[Any, ...], Any] = OrderedDict()
        self.lock = threading.Lock()

    def peek(self, key: tuple[Any, ...]) -> Any:
        """The value kept under ``key`` (None if none), now the most recently used."""
        with self.lock:
            if key not in self.items:
                return None
            self.items.move_to_end(key)
            return self.items[key]

    def put(self, key: tuple[Any, ...], value: T) -> T:
        with self.lock:
            self.items[key] = value
            self.items.move_to_end(key)
            while len(self.items) > self.size:
                self.items.popitem(last=False)
        return value

    def get(self, key: tuple[Any, ...], build: Callable[[], T]) -> T:
        found: T | None = self.peek(key)
        return self.put(key, build()) if found is None else found


def _cache(services: Services) -> _Lru:
    cache = services.cache.get("workspace_files")
    if cache is None:
        cache = services.cache.setdefault("workspace_files", _Lru(CACHE_ENTRIES))
    assert isinstance(cache, _Lru)
    return cache


def _fingerprint(heads: dict[str, str]) -> str:
    text = "\n".join(f"{path}\0{blob}" for path, blob in sorted(heads.items()))
    return hashlib.sha256(text.encode()).hexdigest()[:32]


def checkout(services: Services, workspace_id: str) -> Checkout:
    with services.db.read() as session:
        heads = files.heads(session, workspace_id)
    fingerprint = _fingerprint(heads)
    root = services.settings.data / "checkouts" / workspace_id
    folder = root / fingerprint
    try:
        os.utime(folder)  # used now: kept for CHECKOUT_GRACE more
    except FileNotFoundError:
        root.mkdir(parents=True, exist_ok=True)
        building = Path(tempfile.mkdtemp(dir=root, prefix=".building-"))
        for path, blob in heads.items():
            target = building / path
            target.parent.mkdir(parents=True, exist_ok=True)
            source = services.blobs.path(blob)
            try:
                os.link(source, target)
            except OSError:  # another file system: copy instead
                shutil.copyfile(source, target)
        try:
            building.rename(folder)
        except OSError:  # built meanwhile by another request
            shutil.rmtree(building, ignore_errors=True)
        _prune(root, keep=folder)
    return Checkout(workspace_id, folder, fingerprint, heads)


def _last_used(folder: Path) -> float:
    try:
        return folder.stat().st_mtime
    except FileNotFoundError:  # pruned meanwhile by another request
        return math.inf


def _prune(root: Path, keep: Path) -> None:
    """Remove the checkouts beyond the newest :data:`KEPT_CHECKOUTS` that have gone unused
    for :data:`CHECKOUT_GRACE`."""
    used = {p: _last_used(p) for p in root.iterdir() if not p.name.startswith(".") and p != keep}
    done = sorted(used, key=used.__getitem__)
    stale = time.time() - CHECKOUT_GRACE
    for old in done[: max(0, len(done) - (KEPT_CHECKOUTS - 1))]:
        if used[old] < stale:
            shutil.rmtree(old, ignore_errors=True)


def _read(found: Checkout, path: str, reader: Callable[[Path], T]) -> T:
    """Run a reader on a checked-out file; errors name workspace paths, not the folder."""
    local = found.local(path)
    try:
        return reader(local)
    except FormatError as error:
        if error.file is not None:
            error.file = found.relative(error.file)
        error.message = found.relative(error.message)
        raise error.located(workspace_path(path)) from None
    except OSError as error:
        name = found.relative(str(error.filename or path))
        raise ApiError(
            422,
            "format_error",
            f"{name}: {error.strerror or error}",
            file=name,
        ) from None


def contained_geometry(environment: Environment, root: Path) -> None:
    """Load the meshes of an environment read from a checkout, if every one is inside the
    checkout: a file may not name a mesh elsewhere on the server (``../..``, ``/etc``)."""
    folder = Path(environment.folder or root)
    inside = root.resolve()
    for name in env_format.mesh_names(environment):
        if not (folder / name).resolve().is_relative_to(inside):
            raise ApiError(422, "invalid", f"the mesh {name!r} is outside the workspace")
    env_format.load_geometry(environment)


def _sources(found: Checkout, read: list[str]) -> dict[str, str]:
    """The workspace files (path -> blob) among files read from the checkout."""
    root = os.path.abspath(found.folder)
    paths = (os.path.relpath(path, root).replace(os.sep, "/") for path in read)
    return {path: found.heads[path] for path in paths if path in found.heads}


def environment(services: Services, found: Checkout, path: str) -> LoadedEnvironment:
    """The environment file, parsed once for as long as its files keep their revisions."""
    name = workspace_path(path)
    key = ("env", found.workspace_id, name)
    cache = _cache(services)
    held: LoadedEnvironment | None = cache.peek(key)
    if held is not None and held.fresh_in(found):
        return held

    def read(local: Path) -> Environment:
        environment = read_environment(local, load_geometry=False)
        contained_geometry(environment, found.folder)
        return environment

    with opened.recording() as read_files:
        environment = _read(found, name, read)
    sources = {name: found.heads[name], **_sources(found, read_files)}
    return cache.put(key, LoadedEnvironment(name, environment, sources))


def _file_key(kind: str, found: Checkout, env: LoadedEnvironment, name: str) -> tuple[Any, ...]:
    """The cache key of a file read with an environment: both files' revisions."""
    return (kind, found.workspace_id, env.path, env.version, name, found.heads.get(name))


def roadmap(services: Services, found: Checkout, env: LoadedEnvironment, path: str) -> Roadmap:
    name = workspace_path(path)
    return _cache(services).get(
        _file_key("map", found, env, name),
        lambda: _read(found, name, lambda p: read_roadmap(p, environment=env.environment)),
    )


def robot_path(services: Services, found: Checkout, env: LoadedEnvironment, path: str) -> RobotPath:
    name = workspace_path(path)
    return _cache(services).get(
        _file_key("path", found, env, name),
        lambda: _read(found, name, lambda p: read_path(p, environment=env.environment)),
    )


def queries(services: Services, found: Checkout, env: LoadedEnvironment, path: str) -> QuerySet:
    name = workspace_path(path)
    return _cache(services).get(
        _file_key("query", found, env, name),
        lambda: _read(found, name, lambda p: query_format.read(p, environment=env.environment)),
    )


def cached(services: Services, key: tuple[Any, ...], build: Callable[[], T]) -> T:
    """Any other value derived from a checkout (encoded buffers, say), cached alike."""
    return _cache(services).get(key, build)
