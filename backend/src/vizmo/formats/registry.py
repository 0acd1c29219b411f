"""Which format a file is in, and reading any supported file into its domain model."""

from __future__ import annotations

import os
from enum import StrEnum
from pathlib import Path as FilePath

from vizmo.errors import FormatError
from vizmo.formats import (
    camera,
    env,
    graphml,
    mesh,
    ompl_path,
    ompl_problem,
    path,
    problem_xml,
    query,
    regions,
    replay,
    roadmap,
    skeleton,
    sketches,
    urdf,
)
from vizmo.formats.textio import read_text
from vizmo.model import (
    CameraView,
    Environment,
    Mesh,
    Path,
    Problem,
    QuerySet,
    RegionSet,
    Replay,
    Roadmap,
    Skeleton,
    SketchSet,
    XmlProblem,
)

Model = (
    Environment
    | Mesh
    | Roadmap
    | Path
    | QuerySet
    | Problem
    | XmlProblem
    | Replay
    | RegionSet
    | SketchSet
    | CameraView
    | Skeleton
)


class FileKind(StrEnum):
    ENVIRONMENT = "environment"
    GEOMETRY = "geometry"
    ROADMAP = "roadmap"
    PATH = "path"
    QUERY = "query"
    PROBLEM = "problem"
    REPLAY = "replay"
    REGIONS = "regions"
    SKETCH = "sketch"
    CAMERA = "camera"
    SKELETON = "skeleton"


_BY_EXTENSION = {
    ".env": FileKind.ENVIRONMENT,
    ".urdf": FileKind.ENVIRONMENT,
    ".robot": FileKind.ENVIRONMENT,
    ".map": FileKind.ROADMAP,
    ".cfgmap": FileKind.ROADMAP,
    ".graphml": FileKind.ROADMAP,
    ".path": FileKind.PATH,
    ".query": FileKind.QUERY,
    ".cfg": FileKind.PROBLEM,
    ".xml": FileKind.PROBLEM,
    ".vd": FileKind.REPLAY,
    ".regions": FileKind.REGIONS,
    ".pathmap": FileKind.SKETCH,
    ".userpath": FileKind.SKETCH,
    ".camera": FileKind.CAMERA,
    ".graph": FileKind.SKELETON,
}

EXTENSIONS = frozenset({*_BY_EXTENSION, *mesh.MESH_EXTENSIONS})
"""Every file name ending (lower case) that :func:`read` reads."""


def extension(name: str | os.PathLike[str]) -> str:
    return FilePath(name).suffix.lower()


def kind_of(name: str | os.PathLike[str]) -> FileKind:
    """The kind of file a name stands for, by its extension."""
    ext = extension(name)
    if ext in mesh.MESH_EXTENSIONS:
        return FileKind.GEOMETRY
    if ext in _BY_EXTENSION:
        return _BY_EXTENSION[ext]
    raise FormatError(
        "unknown file type",
        file=os.fspath(name),
        expected=" ".join(sorted(EXTENSIONS)),
        found=ext or "none",
    )


def is_ompl_path(text: str) -> bool:
    """OMPL.app writes bare state rows; PMPL paths start with their version line."""
    first = text.lstrip().split(maxsplit=1)[:1]
    return not first or first[0].upper() != "VIZMO_PATH_FILE"


def read_environment(name: str | os.PathLike[str], load_geometry: bool = True) -> Environment:
    """An environment from a ``.env``, a robot (URDF or ``.robot``), or a problem (an OMPL.app
    ``.cfg`` or a Vizmo/open-ppl XML problem)."""
    ext = extension(name)
    if ext == ".xml":
        return problem_xml.read(name, load_geometry=load_geometry).environment
    if ext == ".robot":
        return problem_xml.read_robot_environment(name, load_geometry=load_geometry)
    if ext == ".cfg":
        environment, _ = ompl_problem.problem_to_environment(ompl_problem.read(name))
        if load_geometry:
            env.load_geometry(environment)
        return environment
    if ext == ".urdf":
        return urdf.read(name, load_geometry=load_geometry)
    if kind_of(name) is not FileKind.ENVIRONMENT:
        raise FormatError(
            "not an environment", file=os.fspath(name), expected=".env, .urdf or .cfg"
        )
    return env.read(name, load_geometry=load_geometry)


def read_path(name: str | os.PathLike[str], environment: Environment | None = None) -> Path:
    """A ``.path`` in PMPL's or OMPL.app's format (told apart by the content)."""
    text = read_text(name)
    if is_ompl_path(text):
        return ompl_path.loads(text, file=os.fspath(name))
    return path.loads(text, file=os.fspath(name), environment=environment)


def read_roadmap(name: str | os.PathLike[str], environment: Environment | None = None) -> Roadmap:
    if extension(name) == ".graphml":
        return graphml.read(name)
    return roadmap.read(name, environment=environment)


def read(name: str | os.PathLike[str], environment: Environment | None = None) -> Model:
    """Any supported file as its domain model (geometry loaded for environments)."""
    kind = kind_of(name)
    if kind is FileKind.ENVIRONMENT:
        return read_environment(name)
    if kind is FileKind.GEOMETRY:
        return mesh.load_mesh(name)
    if kind is FileKind.ROADMAP:
        return read_roadmap(name, environment)
    if kind is FileKind.PATH:
        return read_path(name, environment)
    if kind is FileKind.QUERY:
        return query.read(name, environment=environment)
    if kind is FileKind.REPLAY:
        return replay.read(name, environment=environment)
    if kind is FileKind.REGIONS:
        return regions.read(name)
    if kind is FileKind.SKETCH:
        return sketches.read(name)
    if kind is FileKind.CAMERA:
        return camera.read(name)
    if kind is FileKind.SKELETON:
        return skeleton.read(name)
    if extension(name) == ".xml":
        return problem_xml.read(name)
    return ompl_problem.read(name)
