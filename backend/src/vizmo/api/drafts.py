"""Drafts: the unsaved edits of workspace files, shared by everyone in the workspace.

An edit (:mod:`vizmo.editing`) sent over the workspace WebSocket is applied here to the
file's draft, the domain object read from the file's newest revision when the first edit
came. Edits are applied one at a time per workspace, in the order of the ``scene_edit``
events that announce them, so every client that applies the announced edits in event order
sees the same scene. The scene and compute routes read a file's draft when it has one.
Saving writes the draft as the file's next revision, based on the revision the draft started
from: if the file got another revision meanwhile, the save is a 409 and the draft stays
(save it under another name, or discard it).

Drafts live in the memory of the API process that applied them (the default deployment has
one). After a restart they are read back from the event log (the edits announced since each
file's newest revision, applied again); a stale draft's edits stay in the log only."""

from __future__ import annotations

import json
import logging
import secrets
import threading
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import PurePosixPath
from typing import Literal, TypeVar

import numpy as np
from pydantic import BaseModel, Field, ValidationError
from sqlalchemy.orm import Session

from vizmo.api import workspace_files as loaded
from vizmo.api.problems import ApiError
from vizmo.api.services import Services
from vizmo.collision import check_batch, check_edges
from vizmo.editing import (
    Batch,
    Edit,
    EditError,
    PutEdges,
    PutMultibody,
    PutNodes,
    RemoveNodes,
    apply_edit,
)
from vizmo.editing.environment_edits import finite
from vizmo.editing.roadmap_edits import rows_of
from vizmo.errors import FormatError
from vizmo.formats import env as env_format
from vizmo.formats import path as path_format
from vizmo.formats import query as query_format
from vizmo.formats import roadmap as roadmap_format
from vizmo.formats.mesh import load_mesh
from vizmo.formats.registry import FileKind, kind_of
from vizmo.kinematics.forward import KinematicTree
from vizmo.model import Environment, EnvironmentVariant, MultiBody, Path, QuerySet, Roadmap
from vizmo.model.dofs import dof_layout
from vizmo.scene.positions import check_path_robots, components_by_size
from vizmo.store import events, files
from vizmo.store.names import workspace_path
from vizmo.store.tables import User

log = logging.getLogger(__name__)
Value = Environment | Roadmap | Path | QuerySet
MAX_EVENT_BYTES = 8 << 20
"""JSON of an applied edit (with its inverse), which every client in the workspace gets."""
WRITABLE = {".env": FileKind.ENVIRONMENT, ".map": FileKind.ROADMAP, ".path": FileKind.PATH}
WRITABLE[".query"] = FileKind.QUERY
EDITABLE = {FileKind.ENVIRONMENT, FileKind.PROBLEM, FileKind.ROADMAP, FileKind.PATH}
EDITABLE.add(FileKind.QUERY)


class EditRequest(BaseModel):
    """An edit of one file of the scene a client shows."""

    id: str = Field(min_length=1, max_length=64, description="the client's id for it")
    env: str = Field(description="the environment of the scene (others are read against it)")
    file: str = Field(description="the file edited")
    edit: Edit
    label: str = Field(default="", max_length=200, description="what the user did, in words")


class AppliedEdit(BaseModel):
    """Payload of a ``scene_edit`` event: an edit applied to a file's draft."""

    id: str = Field(description="the sender's id for the edit")
    connection: str | None = Field(description="the WebSocket connection that sent it")
    env: str
    file: str
    label: str
    edit: Edit = Field(description="the edit as applied (new ids filled in)")
    inverse: Edit = Field(description="the edit that undoes it")
    revision: int = Field(description="the revision of the file the draft started from")
    version: int = Field(description="edits in the draft now")
    invalid_nodes: list[int] = Field(
        default_factory=list, description="roadmap nodes put where the robot collides"
    )


class FileState(BaseModel):
    """A file as a scene shows it: saved, or with unsaved edits."""

    path: str
    revision: int = Field(description="the saved revision shown, or that the edits start from")
    edits: int = Field(description="unsaved edits (0: the file as saved)")
    stale: bool = Field(description="the file has a newer revision than the edits start from")


class SaveRequest(BaseModel):
    path: str = Field(description="the file whose draft (or content) to save")
    env: str | None = Field(
        default=None, description="the environment a roadmap, path or query is written for"
    )
    revision: int = Field(ge=0, description="the revision the client's edits are based on")
    save_as: str | None = Field(
        default=None, description="a new file to write instead (its extension picks the format)"
    )
    variant: Literal["current", "own"] = Field(
        default="own", description="the format's current syntax, or the file's own variant"
    )
    components: list[int] | None = Field(
        default=None,
        description="a roadmap's connected components to write (numbered by decreasing size, "
        "as the scene shows them) into save_as; the roadmap itself keeps its edits",
    )
    message: str = Field(default="", max_length=1000)


@dataclass(frozen=True)
class Draft:
    path: str
    revision: int
    value: Value
    version: int
    env: loaded.LoadedEnvironment | None = None
    """Environment drafts: the value with its collision world (built when first asked)."""
    generation: str = field(default_factory=lambda: secrets.token_hex(6))
    """Tells this draft from an earlier one of the same file and revision (discarded, or lost
    with a restart), in the keys of what is cached from it."""
    next_id: int = 0
    """Roadmaps: the least id for new nodes, so an id freed by a deletion is not given again
    (an undo of that deletion must find its id free)."""


class _Drafts:
    def __init__(self) -> None:
        self.items: dict[tuple[str, str], Draft] = {}
        self.locks: dict[str, threading.RLock] = {}
        self.guard = threading.Lock()
        self.restored: set[str] = set()
        """Workspaces whose drafts this process has read back from the event log."""

    def lock(self, workspace_id: str) -> threading.RLock:
        with self.guard:
            return self.locks.setdefault(workspace_id, threading.RLock())


def _drafts(services: Services) -> _Drafts:
    found = services.cache.get("drafts")
    if found is None:
        found = services.cache.setdefault("drafts", _Drafts())
    assert isinstance(found, _Drafts)
    return found


def draft(services: Services, workspace_id: str, path: str) -> Draft | None:
    store = _drafts(services)
    if workspace_id not in store.restored:
        _restore(services, workspace_id)
    return store.items.get((workspace_id, workspace_path(path)))


def file_states(services: Services, workspace_id: str, paths: list[str]) -> list[FileState]:
    """Each of ``paths`` (workspace files) with its draft, if it has one."""
    with services.db.read() as session:
        heads = {i.path: i.number for i in files.list_files(session, workspace_id)}
    states = []
    for path in dict.fromkeys(workspace_path(p) for p in paths):
        held = draft(services, workspace_id, path)
        head = heads.get(path, 0)
        if held is None:
            states.append(FileState(path=path, revision=head, edits=0, stale=False))
        else:
            stale = head != held.revision
            states.append(
                FileState(path=path, revision=held.revision, edits=held.version, stale=stale)
            )
    return states


# ---------------------------------------------------------------- reading, draft first


def environment(services: Services, found: loaded.Checkout, path: str) -> loaded.LoadedEnvironment:
    held = draft(services, found.workspace_id, path)
    if held is not None and held.env is not None:
        return held.env
    return loaded.environment(services, found, path)


Read = TypeVar("Read", Roadmap, Path, QuerySet)


def _drafted(
    services: Services,
    found: loaded.Checkout,
    env: loaded.LoadedEnvironment,
    path: str,
    *,
    kind: type[Read],
    read: Callable[[Services, loaded.Checkout, loaded.LoadedEnvironment, str], Read],
) -> Read:
    held = draft(services, found.workspace_id, path)
    if held is not None and isinstance(held.value, kind):
        return held.value
    return read(services, found, env, path)


def roadmap(
    services: Services, found: loaded.Checkout, env: loaded.LoadedEnvironment, path: str
) -> Roadmap:
    return _drafted(services, found, env, path, kind=Roadmap, read=loaded.roadmap)


def robot_path(
    services: Services, found: loaded.Checkout, env: loaded.LoadedEnvironment, path: str
) -> Path:
    return _drafted(services, found, env, path, kind=Path, read=loaded.robot_path)


def queries(
    services: Services, found: loaded.Checkout, env: loaded.LoadedEnvironment, path: str
) -> QuerySet:
    return _drafted(services, found, env, path, kind=QuerySet, read=loaded.queries)


def version(
    services: Services,
    found: loaded.Checkout,
    env: loaded.LoadedEnvironment,
    paths: list[str | None],
) -> str:
    """A fingerprint of the revisions of the environment's files and of ``paths``, followed
    by the draft version of each of ``paths`` that has a draft: what a cached value made
    from these files depends on."""
    named = [workspace_path(path) for path in paths if path is not None]
    parts = [found.version([*env.sources, *named])]
    for path in paths:
        held = None if path is None else draft(services, found.workspace_id, path)
        if held is not None:
            parts.append(f"{held.path}@{held.revision}.{held.generation}.{held.version}")
    return "|".join(parts)


def overlaid(
    env: loaded.LoadedEnvironment, multibodies: dict[int, MultiBody]
) -> loaded.LoadedEnvironment:
    """The environment with some multibodies put in place of its own (a world of its own)."""
    if not multibodies:
        return env
    environment = env.environment
    replaced = list(environment.multibodies)
    for index, multibody in multibodies.items():
        if not 0 <= index < len(replaced):
            raise ApiError(422, "invalid", f"multibodies: there is no multibody {index}")
        unknown = [b.mesh for b in multibody.bodies if b.mesh not in environment.meshes]
        if unknown:
            raise ApiError(422, "invalid", f"multibodies.{index}: no mesh {unknown[0]!r} loaded")
        if multibody.is_robot != replaced[index].is_robot:
            raise ApiError(422, "invalid", f"multibodies.{index}: a robot stays a robot")
        if not finite(multibody.model_dump()):
            raise ApiError(422, "invalid", f"multibodies.{index}: numbers must be finite")
        replaced[index] = multibody
    changed = environment.model_copy(update={"multibodies": replaced})
    _check_structure(changed)
    return loaded.LoadedEnvironment(env.path, changed)


# ---------------------------------------------------------------- applying edits


def _head_revision(services: Services, workspace_id: str, path: str) -> int:
    with services.db.read() as session:
        return files.revision(session, workspace_id, path, None).number


def _start(services: Services, found: loaded.Checkout, name: str, env_path: str) -> Draft:
    """A draft of file ``name`` as saved (a roadmap, path or query read for ``env_path``)."""
    kind = kind_of(name)
    if kind not in EDITABLE:
        raise ApiError(422, "invalid", f"{name}: a {kind.value} file cannot be edited here")
    with services.db.read() as session:
        head = files.revision(session, found.workspace_id, name, None)
    revision = head.number
    if found.heads.get(name) != head.blob:  # saved meanwhile: read it as of that revision
        found = loaded.checkout(services, found.workspace_id)
    if found.heads.get(name) != head.blob:
        raise ApiError(409, "conflict", f"{name} is being saved; try the edit again")
    if kind in (FileKind.ENVIRONMENT, FileKind.PROBLEM):
        env = loaded.environment(services, found, name)
        return Draft(name, revision, env.environment, 0, env)
    env = environment(services, found, env_path)
    value: Value
    if kind is FileKind.ROADMAP:
        value = loaded.roadmap(services, found, env, name)
    elif kind is FileKind.PATH:
        value = loaded.robot_path(services, found, env, name)
    else:
        value = loaded.queries(services, found, env, name)
    return Draft(name, revision, value, 0)


def _new_meshes(
    found: loaded.Checkout, env_path: str, before: Environment, after: Environment
) -> Environment:
    """``after`` with the meshes its bodies name that ``before`` has not loaded, read from
    the workspace (named relative to the environment file, as in the file)."""
    missing = [n for n in env_format.mesh_names(after) if n not in before.meshes]
    if not missing:
        return after
    meshes = dict(before.meshes)
    folder = PurePosixPath(env_path).parent
    for name in missing:
        local = found.folder / folder / name
        inside = local.resolve().is_relative_to(found.folder.resolve())
        if not inside or not local.is_file():
            raise ApiError(422, "invalid", f"no mesh {name!r} next to {env_path}")
        try:
            meshes[name] = load_mesh(local)
        except FormatError as error:
            raise ApiError(
                422, "format_error", f"{name}: {found.relative(error.message)}"
            ) from None
    return after.model_copy(update={"meshes": meshes})


def _check_structure(environment: Environment) -> None:
    for index, multibody in enumerate(environment.multibodies):
        try:
            KinematicTree(multibody).rest_transforms()
            dof_layout(multibody, environment.boundary)
        except (ValueError, IndexError, KeyError) as error:
            raise ApiError(422, "invalid", f"multibody {index}: {error}") from None


def _steps(edit: Edit) -> list[Edit]:
    return [s for e in edit.edits for s in _steps(e)] if isinstance(edit, Batch) else [edit]


def _check_roadmap_edit(env: loaded.LoadedEnvironment, after: Roadmap, applied: Edit) -> list[int]:
    """Refuse new edges (those to ``check``) that the local planner finds colliding; the
    ids of nodes put where the robot collides (they are kept, and marked)."""
    robot = after.robot
    put_ids: list[int] = []
    for step in _steps(applied):
        if isinstance(step, PutNodes) and step.ids is not None:
            put_ids += step.ids
        if isinstance(step, PutEdges) and step.check:
            ends = rows_of(after, [i for r in step.edges for i in (r.source, r.target)])
            ends = ends.reshape(-1, 2)
            with env.lock:
                result = check_edges(
                    env.world,
                    {robot: after.configs[ends[:, 0]]},
                    {robot: after.configs[ends[:, 1]]},
                )
            bad = np.flatnonzero(~result.valid)
            if len(bad):
                row = step.edges[int(bad[0])]
                where = float(result.first_invalid[bad[0]])
                raise ApiError(
                    422,
                    "collides",
                    f"the edge from node {row.source} to node {row.target} collides "
                    f"{where:.0%} of the way along; it was not added",
                )
    if not put_ids:
        return []
    configs = after.configs[rows_of(after, put_ids)]
    with env.lock:
        valid = check_batch(env.world, {robot: configs}, names=False).valid
    return [i for i, ok in zip(put_ids, valid.tolist(), strict=True) if not ok]


def _edited(
    services: Services, found: loaded.Checkout, current: Draft, edit: Edit
) -> tuple[Value, Edit, Edit, loaded.LoadedEnvironment | None]:
    """The draft's value after an edit, the edit as applied, its inverse, and (environments)
    the value with its own collision world."""
    value, applied, inverse = apply_edit(current.value, edit)
    if not isinstance(value, Environment):
        return value, applied, inverse, None
    assert isinstance(current.value, Environment)
    value = _new_meshes(found, current.path, current.value, value)
    if any(isinstance(s, PutMultibody) for s in _steps(applied)):
        _check_structure(value)
    return value, applied, inverse, loaded.LoadedEnvironment(current.path, value)


def _restore(services: Services, workspace_id: str) -> None:
    """The drafts of a workspace as the event log has them (after a restart, say): the
    edits announced since each file's newest revision, applied again in order. Edits of an
    older revision (a draft that went stale), and a draft whose replay breaks (an edit that no
    longer applies, a gap in its versions), stay only in the log."""
    store = _drafts(services)
    with store.lock(workspace_id):
        if workspace_id in store.restored:
            return
        # Marked first: reading a roadmap's environment asks for drafts again.
        store.restored.add(workspace_id)
        try:
            restored = _replayed(services, workspace_id)
        except Exception:
            log.exception("the drafts of workspace %s could not be read back", workspace_id)
            return
        for path, held in restored.items():
            store.items.setdefault((workspace_id, path), held)


def _replayed(services: Services, workspace_id: str) -> dict[str, Draft]:
    with services.db.read() as session:
        found_events = events.of_kinds(session, workspace_id, ["scene_edit", "draft_discarded"])
        heads = {i.path: i.number for i in files.list_files(session, workspace_id)}
    found = loaded.checkout(services, workspace_id)
    restored: dict[str, Draft] = {}
    broken: set[str] = set()
    for event in found_events:
        if event.type == "draft_discarded":
            path = str(event.payload.get("path"))
            restored.pop(path, None)
            broken.discard(path)
            continue
        try:
            applied = AppliedEdit.model_validate(event.payload)
        except ValidationError:  # an edit of an older version of the service
            continue
        if heads.get(applied.file) != applied.revision or applied.file in broken:
            continue
        current = restored.get(applied.file)
        if current is not None and current.revision != applied.revision:
            current = None
        if applied.version != (0 if current is None else current.version) + 1:
            restored.pop(applied.file, None)
            broken.add(applied.file)
            continue
        try:
            current = current or _start(services, found, applied.file, applied.env)
            value, _done, _undo, env = _edited(services, found, current, applied.edit)
        except (ApiError, FormatError, EditError, ValueError, OverflowError):
            restored.pop(applied.file, None)  # no longer fits what is saved: left out
            broken.add(applied.file)
            continue
        next_id = current.next_id
        if isinstance(current.value, Roadmap) and len(current.value.ids):
            next_id = max(next_id, int(current.value.ids.max()) + 1)
        _edit, next_id = _numbered(applied.edit, next_id)
        restored[applied.file] = replace(
            current, value=value, version=applied.version, env=env, next_id=next_id
        )
    return restored


def _numbered(edit: Edit, next_id: int) -> tuple[Edit, int]:
    """The edit with ids given to the new nodes it asks for (``ids`` null), from ``next_id``
    on; and the next id after them."""
    if isinstance(edit, Batch):
        steps = []
        for step in edit.edits:
            done, next_id = _numbered(step, next_id)
            steps.append(done)
        return edit.model_copy(update={"edits": steps}), next_id
    if isinstance(edit, PutNodes) and edit.ids is None:
        ids = list(range(next_id, next_id + len(edit.configs)))
        return edit.model_copy(update={"ids": ids}), next_id + len(ids)
    if isinstance(edit, PutNodes) and edit.ids:
        return edit, max(next_id, max(edit.ids) + 1)
    return edit, next_id


def apply(
    services: Services,
    workspace_id: str,
    user: User,
    request: EditRequest,
    connection: str | None,
) -> AppliedEdit:
    """Apply an edit to its file's draft and announce it (a ``scene_edit`` event)."""
    store = _drafts(services)
    with store.lock(workspace_id):
        _restore(services, workspace_id)
        found = loaded.checkout(services, workspace_id)
        key = (workspace_id, workspace_path(request.file))
        current = store.items.get(key) or _start(services, found, key[1], request.env)
        edit = request.edit
        next_id = current.next_id
        if isinstance(current.value, Roadmap):
            known = int(current.value.ids.max()) + 1 if len(current.value.ids) else 0
            next_id = max(next_id, known)
            edit, next_id = _numbered(edit, next_id)
        try:
            value, applied, inverse, env = _edited(services, found, current, edit)
            invalid: list[int] = []
            if isinstance(value, Roadmap):
                scene_env = environment(services, found, request.env)
                invalid = _check_roadmap_edit(scene_env, value, applied)
            elif isinstance(value, Path):
                check_path_robots(environment(services, found, request.env).environment, value)
        except (EditError, ValueError, OverflowError) as error:
            raise ApiError(422, "invalid", f"{current.path}: {error}") from None
        event = AppliedEdit(
            id=request.id,
            connection=connection,
            env=workspace_path(request.env),
            file=current.path,
            label=request.label,
            edit=applied,
            inverse=inverse,
            revision=current.revision,
            version=current.version + 1,
            invalid_nodes=invalid,
        )
        payload = event.model_dump(mode="json")
        if len(json.dumps(payload)) > MAX_EVENT_BYTES:
            raise ApiError(
                413,
                "too_large",
                f"the edit and its undo come to more than {MAX_EVENT_BYTES >> 20} MiB, too "
                "much to send to everyone: edit fewer at once",
            )
        store.items[key] = replace(
            current, value=value, version=current.version + 1, env=env, next_id=next_id
        )
        services.publish(workspace_id, "scene_edit", user, payload)
        return event


# ---------------------------------------------------------------- saving


def _text(value: Value, kind: FileKind, env: Environment | None, own: bool) -> str:
    try:
        if kind is FileKind.ENVIRONMENT and isinstance(value, Environment):
            return env_format.dumps(value, value.variant if own else EnvironmentVariant.CURRENT)
        if kind is FileKind.ROADMAP and isinstance(value, Roadmap):
            legacy = own and value.legacy is not None
            return roadmap_format.dumps(value, env, "legacy" if legacy else "current")
        if kind is FileKind.PATH and isinstance(value, Path):
            return path_format.dumps(value, env, value.variant if own else None)
        if kind is FileKind.QUERY and isinstance(value, QuerySet):
            return query_format.dumps(value, env)
    except ValueError as error:
        raise ApiError(422, "invalid", f"cannot write it so: {error}") from None
    raise ApiError(422, "invalid", f"a {kind.value} cannot be written as this file")


def save(
    services: Services,
    workspace_id: str,
    user: User,
    body: SaveRequest,
    announce: Callable[[Session, files.RevisionInfo], None],
) -> files.RevisionInfo:
    """Write a file's draft (or, without one, the file again, in the chosen variant) as a new
    revision of it or of ``save_as``; the draft is then gone (its edits are the file's).
    ``announce`` tells of the revision in the transaction that makes it, so that no edit of
    the new revision is in the event log before the event that announces it."""
    store = _drafts(services)
    name = workspace_path(body.path)
    target = workspace_path(body.save_as) if body.save_as is not None else name
    kind = WRITABLE.get(PurePosixPath(target).suffix.lower())
    if kind is None:
        formats = ", ".join(sorted(WRITABLE))
        raise ApiError(422, "invalid", f"{target}: save as one of {formats}")
    with store.lock(workspace_id):
        _restore(services, workspace_id)
        found = loaded.checkout(services, workspace_id)
        held = store.items.get((workspace_id, name))
        base = held.revision if held is not None else _head_revision(services, workspace_id, name)
        if base != body.revision:
            raise ApiError(
                409,
                "conflict",
                f"{name}: the edits are of revision {base}, not {body.revision}",
                detail={"path": name, "current_revision": base},  # as the store's 409 says
            )
        env = None if body.env is None else environment(services, found, body.env)
        value = (held or _start(services, found, name, body.env or name)).value
        if body.components is not None:
            value = _components(value, body.components, target == name)
        text = _text(value, kind, None if env is None else env.environment, body.variant == "own")
        with services.db.write() as session:
            info = files.save(
                session,
                services.blobs,
                workspace_id,
                target,
                text.encode(),
                base=base if target == name else 0,
                author=user,
                message=body.message or ("save edits" if held is not None else "save"),
            )
            announce(session, info)
        # The edits are the file's now (a save of chosen components leaves them to the map).
        dropped = body.components is None and (workspace_id, name) in store.items
        if dropped:
            del store.items[(workspace_id, name)]
        if dropped and target != name:
            services.publish(workspace_id, "draft_discarded", user, {"path": name})
    return info


def _components(value: Value, components: list[int], same_file: bool) -> Roadmap:
    """The roadmap with only the nodes (and edges) of some connected components."""
    if not isinstance(value, Roadmap):
        raise ApiError(422, "invalid", "only a roadmap has connected components to save")
    if same_file:
        raise ApiError(422, "invalid", "save the chosen components as a new file (save_as)")
    ranks = components_by_size(value)
    count = int(ranks.max()) + 1 if len(ranks) else 0
    if not components or any(not 0 <= c < count for c in components):
        raise ApiError(422, "invalid", f"the roadmap has components 0 to {count - 1}")
    others = value.ids[~np.isin(ranks, components)]
    if len(others) == 0:
        return value
    kept, _applied, _undo = apply_edit(value, RemoveNodes(ids=others.tolist()))
    return kept


def discard(services: Services, workspace_id: str, user: User, path: str) -> None:
    """Drop a file's draft: everyone goes back to the file as saved."""
    store = _drafts(services)
    name = workspace_path(path)
    with store.lock(workspace_id):
        _restore(services, workspace_id)
        if store.items.pop((workspace_id, name), None) is None:
            raise ApiError(404, "not_found", f"{name} has no unsaved edits")
        services.publish(workspace_id, "draft_discarded", user, {"path": name})
