"""``vizmo convert``: from one supported file format to another.

Each supported pair of kinds has one small converter; the target's extension picks the
format within a kind (``.map`` or ``.graphml``, ``.obj`` or ``.g``, ...).
"""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path as FilePath
from typing import Any

from vizmo.errors import FormatError
from vizmo.formats import (
    camera,
    env,
    graphml,
    mesh,
    ompl_path,
    ompl_problem,
    path,
    query,
    regions,
    replay,
    roadmap,
    skeleton,
    sketches,
)
from vizmo.formats.registry import (
    FileKind,
    extension,
    is_ompl_path,
    kind_of,
    read,
    read_environment,
    read_path,
    read_roadmap,
)
from vizmo.formats.textio import read_text
from vizmo.model import (
    CameraView,
    Environment,
    EnvironmentVariant,
    PathVariant,
    RegionSet,
    Replay,
    Skeleton,
    SketchSet,
)


@dataclass(frozen=True)
class Request:
    source: str
    target: str
    variant: str | None
    context: Environment | None
    """The environment that gives cfg files their DOF units, if one was named."""

    @property
    def target_folder(self) -> str:
        return os.path.dirname(os.path.abspath(self.target))


def rebase(environment: Environment, folder: str) -> Environment:
    """The environment with its mesh names made relative to ``folder`` instead of its own."""
    old = environment.folder or "."
    names = {b.mesh for m in environment.multibodies for b in m.bodies}
    rename = {name: os.path.relpath(os.path.join(old, name), folder) for name in names}
    rebased = environment.model_copy(deep=True)
    for multibody in rebased.multibodies:
        for body in multibody.bodies:
            body.mesh = rename[body.mesh]
    rebased.meshes = {rename.get(k, k): v for k, v in environment.meshes.items()}
    rebased.folder = folder
    return rebased


def _choice(variant: str | None, default: str, choices: list[str], what: str) -> str:
    if variant is None:
        return default
    if variant not in choices:
        raise FormatError(f"unknown {what} variant", expected=", ".join(choices), found=variant)
    return variant


def _env_variant(request: Request) -> EnvironmentVariant:
    names = [v.value for v in EnvironmentVariant if v is not EnvironmentVariant.OPENPPL]
    return EnvironmentVariant(_choice(request.variant, "current", names, "environment"))


def _problem_to_env(request: Request) -> list[str]:
    environment, queries = ompl_problem.problem_to_environment(ompl_problem.read(request.source))
    environment = rebase(environment, request.target_folder)
    env.write(environment, request.target, _env_variant(request))
    query_file = str(FilePath(request.target).with_suffix(".query"))
    query.write(queries, query_file, environment=environment)
    return [request.target, query_file]


def _env_to_problem(request: Request) -> list[str]:
    environment = read_environment(request.source, load_geometry=False)
    query_file = FilePath(request.source).with_suffix(".query")
    queries = query.read(query_file, environment=environment) if query_file.exists() else None
    rebased = rebase(environment, request.target_folder)
    problem = ompl_problem.environment_to_problem(rebased, queries, FilePath(request.source).stem)
    ompl_problem.write(problem, request.target)
    return [request.target]


def _env_to_env(request: Request) -> list[str]:
    environment = read_environment(request.source, load_geometry=False)
    env.write(rebase(environment, request.target_folder), request.target, _env_variant(request))
    return [request.target]


def _mesh_to_mesh(request: Request) -> list[str]:
    mesh.save_mesh(mesh.load_mesh(request.source), request.target)
    return [request.target]


def _map_to_map(request: Request) -> list[str]:
    graph = read_roadmap(request.source, environment=request.context)
    if extension(request.target) == ".graphml":
        graphml.write(graph, request.target)
    else:
        legacy = _choice(request.variant, "current", list(roadmap.MAP_VARIANTS), "map") == "legacy"
        variant: roadmap.MapVariant = "legacy" if legacy else "current"
        roadmap.write(graph, request.target, environment=request.context, variant=variant)
    return [request.target]


def _path_to_path(request: Request) -> list[str]:
    names = [v.value for v in PathVariant]
    variant = PathVariant(_choice(request.variant, PathVariant.V2012.value, names, "path"))
    motion = read_path(request.source, environment=request.context)
    context = request.context
    if context is None and is_ompl_path(read_text(request.source)):
        context = ompl_path.state_space_environment(motion)
    path.write(motion, request.target, environment=context, variant=variant)
    return [request.target]


def _query_to_query(request: Request) -> list[str]:
    queries = query.read(request.source, environment=request.context)
    query.write(queries, request.target, environment=request.context)
    return [request.target]


def _rewrite(request: Request) -> list[str]:
    """Vizmo's own small formats: read and written again (``.pathmap`` <-> ``.userpath``, a
    pre-2012 ``.vd`` with robot indices, a file tidied into the canonical layout)."""
    model = read(request.source, environment=request.context)
    if isinstance(model, Replay):
        # Without an environment the angles cannot change units: keep the file's convention.
        indexed = model.indexed if request.context is None else True
        replay.write(model, request.target, environment=request.context, indexed=indexed)
    elif isinstance(model, RegionSet):
        regions.write(model, request.target)
    elif isinstance(model, SketchSet):
        sketches.write(model, request.target)
    elif isinstance(model, CameraView):
        camera.write(model, request.target)
    else:
        assert isinstance(model, Skeleton)
        skeleton.write(model, request.target)
    return [request.target]


CONVERTERS: dict[tuple[FileKind, FileKind], Callable[[Request], list[str]]] = {
    (FileKind.PROBLEM, FileKind.ENVIRONMENT): _problem_to_env,
    (FileKind.ENVIRONMENT, FileKind.PROBLEM): _env_to_problem,
    (FileKind.ENVIRONMENT, FileKind.ENVIRONMENT): _env_to_env,
    (FileKind.GEOMETRY, FileKind.GEOMETRY): _mesh_to_mesh,
    (FileKind.ROADMAP, FileKind.ROADMAP): _map_to_map,
    (FileKind.PATH, FileKind.PATH): _path_to_path,
    (FileKind.QUERY, FileKind.QUERY): _query_to_query,
    **{
        (kind, kind): _rewrite
        for kind in (
            FileKind.REPLAY,
            FileKind.REGIONS,
            FileKind.SKETCH,
            FileKind.CAMERA,
            FileKind.SKELETON,
        )
    },
}


def convert(
    source: str, target: str, variant: str | None = None, environment_file: str | None = None
) -> dict[str, Any]:
    """Read ``source`` and write it in ``target``'s format; returns what was written."""
    kinds = (kind_of(source), kind_of(target))
    converter = CONVERTERS.get(kinds)
    if converter is None:
        pairs = ", ".join(f"{a.value} to {b.value}" for a, b in CONVERTERS)
        raise FormatError(
            f"cannot convert {kinds[0].value} to {kinds[1].value}", file=target, expected=pairs
        )
    context = read_environment(environment_file, load_geometry=False) if environment_file else None
    try:
        written = converter(Request(source, target, variant, context))
    except ValueError as error:
        # Writers refuse models their format cannot express (e.g. joints in a Plum spherical).
        raise FormatError(f"cannot write this {kinds[1].value}: {error}", file=target) from None
    return {"input": source, "output": written, "kind": kinds[1].value}
