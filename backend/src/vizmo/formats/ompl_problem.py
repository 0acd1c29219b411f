"""OMPL.app problems (``NAME.cfg``, ompl-notes 2.1): an INI file read into :class:`Problem`,
and the conversion between a problem and an environment plus its query.

The file is read as boost's option parser reads it: ``#`` starts a comment anywhere,
leading whitespace is not a continuation, a key given twice keeps its last value. Keys of
``[problem]`` with a :class:`Problem` field go there; any other (``control``,
``statespace``, ``longest_valid_segment_fraction``, ...) is kept in ``extra``, in order.
A problem is 3D when ``start.z`` or a ``start.axis`` key is present; it then needs every
3D key. Angles are radians (``theta`` about ``axis``; the yaw in 2D).
"""

from __future__ import annotations

import configparser
import math
import os
import re

import numpy as np

from vizmo.errors import FormatError
from vizmo.formats.mesh import load_mesh
from vizmo.formats.numbers import fmt
from vizmo.formats.textio import read_text, write_text_atomic
from vizmo.formats.tokens import is_number
from vizmo.kinematics.rotations import (
    axis_angle_to_matrix,
    euler_to_matrix,
    matrix_to_axis_angle,
    matrix_to_euler,
)
from vizmo.model import (
    BaseMotion,
    BaseType,
    Body,
    Boundary,
    BoundaryShape,
    Environment,
    MultiBody,
    MultiBodyKind,
    Pose,
    Problem,
    Query,
    QuerySet,
    Recenter,
)


class ConversionError(FormatError):
    """A model that the target format cannot express (e.g. an environment that is not one
    rigid robot among one world mesh, for an OMPL.app problem)."""


_AXES = ("x", "y", "z")
_SECTION = re.compile(r"\[([^\]]*)\]")
_NO_SECTION = "\x00"


class _Parser(configparser.ConfigParser):
    def optionxform(self, optionstr: str) -> str:
        return optionstr


def _delimiter(line: str) -> int:
    """Where the key of a ``key=value`` (or ``key:value``) line ends, -1 if nowhere."""
    found = [i for i in (line.find("="), line.find(":")) if i >= 0]
    return min(found, default=-1)


class _Sections:
    """The file's sections (names case-insensitive) with the line of each key.

    Lines are cleaned before configparser sees them: comments cut, whitespace stripped, the
    key's inner whitespace runs made single spaces, and lines that are neither a section nor
    ``key=value`` refused here. That is boost's syntax, and it keeps configparser's regular
    expressions from going quadratic on long runs of blanks.
    """

    def __init__(self, text: str, file: str | None) -> None:
        self.file = file
        self.lines: dict[tuple[str, str], int] = {}
        lines: list[str] = []
        section = ""
        for number, raw in enumerate(text.splitlines(), start=1):
            line = raw.split("#", 1)[0].strip()
            header = _SECTION.fullmatch(line)
            if header:
                section = header.group(1).lower()
                self.lines.setdefault((section, ""), number)
            elif line.startswith(";"):
                line = ""
            elif line:
                cut = _delimiter(line)
                if cut <= 0:
                    raise FormatError(
                        "bad INI line",
                        file=file,
                        line=number,
                        expected="[section] or key=value",
                        found=line,
                    )
                key = " ".join(line[:cut].split())
                self.lines[(section, key)] = number
                line = key + line[cut:]
            lines.append(line)
        parser = _Parser(interpolation=None, strict=False, default_section=_NO_SECTION)
        try:
            parser.read_string("\n".join(lines), source=file or "<input>")
        except configparser.Error as error:
            errors = getattr(error, "errors", None)
            line_number = errors[0][0] if errors else getattr(error, "lineno", None)
            found = lines[line_number - 1] if line_number and line_number <= len(lines) else ""
            raise FormatError(
                "bad INI line",
                file=file,
                line=line_number,
                expected="[section] or key=value",
                found=found,
            ) from None
        self.values: dict[str, dict[str, str]] = {}
        for name in parser.sections():
            self.values.setdefault(name.lower(), {}).update(parser[name])

    def error(self, section: str, key: str, message: str, expected: str) -> FormatError:
        line = self.lines.get((section, key), self.lines.get((section, "")))
        found = self.values.get(section, {}).get(key, "nothing")
        return FormatError(message, file=self.file, line=line, expected=expected, found=found)


class _ProblemReader:
    def __init__(self, sections: _Sections) -> None:
        self.sections = sections
        self.keys = dict(sections.values.get("problem", {}))
        self.used: set[str] = set()

    def text(self, key: str) -> str | None:
        if key not in self.keys:
            return None
        self.used.add(key)
        return self.keys[key]

    def optional(self, key: str) -> float | None:
        value = self.text(key)
        if value is None:
            return None
        if not is_number(value) or not math.isfinite(float(value)):
            raise self.sections.error("problem", key, f"bad number for {key}", "a finite number")
        return float(value)

    def required(self, key: str) -> float:
        value = self.optional(key)
        if value is None:
            raise self.sections.error("problem", key, f"missing key {key}", f"{key}=number")
        return value

    def volume(self, dims: tuple[str, ...]) -> dict[str, list[float]]:
        """The ``volume.*`` bounds; all may be left out (OMPL.app then infers them)."""
        keys = [f"volume.{bound}.{a}" for bound in ("min", "max") for a in dims]
        if not any(k in self.keys for k in keys):
            return {"volume_min": [], "volume_max": []}
        values = [self.required(k) for k in keys]
        return {"volume_min": values[: len(dims)], "volume_max": values[len(dims) :]}

    def pose(self, prefix: str, is_3d: bool) -> Pose:
        position = [self.required(f"{prefix}.{a}") for a in _AXES[: 3 if is_3d else 2]]
        angle = self.required(f"{prefix}.theta")
        if not is_3d:
            return Pose(position=(position[0], position[1], 0.0), angle=angle)
        axis = tuple(self.required(f"{prefix}.axis.{a}") for a in _AXES)
        return Pose(position=(position[0], position[1], position[2]), axis=axis, angle=angle)


def loads(text: str, file: str | None = None) -> Problem:
    sections = _Sections(text, file)
    if "problem" not in sections.values:
        raise FormatError(
            "no [problem] section", file=file, line=1, expected="[problem]", found="no such section"
        )
    reader = _ProblemReader(sections)
    robot = reader.text("robot")
    if not robot:
        raise sections.error("problem", "robot", "missing key robot", "robot=mesh file")
    is_3d = any(k in reader.keys for k in ("start.z", *(f"start.axis.{a}" for a in _AXES)))
    dims = _AXES[: 3 if is_3d else 2]
    fields = {
        "name": reader.text("name") or "",
        "world": reader.text("world") or None,
        "start": reader.pose("start", is_3d),
        "goal": reader.pose("goal", is_3d),
        **reader.volume(dims),
        "objective": reader.text("objective"),
        "objective_threshold": reader.optional("objective.threshold"),
        "threshold": reader.optional("threshold"),
        "sampler": reader.text("sampler"),
    }
    return Problem.model_validate(
        {
            **fields,
            "robot": robot,
            "is_3d": is_3d,
            "extra": {k: v for k, v in reader.keys.items() if k not in reader.used},
            "benchmark": sections.values.get("benchmark", {}),
            "planners": sections.values.get("planner", {}),
            "folder": os.path.dirname(os.path.abspath(file)) if file is not None else None,
        }
    )


def read(path: str | os.PathLike[str]) -> Problem:
    name = os.fspath(path)
    try:
        return loads(read_text(name), file=name)
    except FormatError as error:
        raise error.located(name) from None


def _line(key: str, value: str) -> str:
    """``key=value``, if it reads back as the same key and value."""
    readable = (
        key == key.strip()
        and value == value.strip()
        and key[:1] not in ("", "[", ";")
        and not any(c in key for c in "=:")
        and "#" not in key + value
        and len(f"{key}={value}".splitlines()) == 1
    )
    if not readable:
        raise ValueError(f"cannot write {key!r}={value!r} in an OMPL.app cfg")
    return f"{key}={value}"


def dumps(problem: Problem) -> str:
    dims = _AXES[: 3 if problem.is_3d else 2]
    keys: list[tuple[str, str]] = []
    if problem.name:
        keys.append(("name", problem.name))
    keys.append(("robot", problem.robot))
    if problem.world is not None:
        keys.append(("world", problem.world))
    for prefix, pose in (("start", problem.start), ("goal", problem.goal)):
        keys += [(f"{prefix}.{a}", fmt(v)) for a, v in zip(dims, pose.position, strict=False)]
        keys.append((f"{prefix}.theta", fmt(pose.angle)))
        if problem.is_3d:
            keys += [(f"{prefix}.axis.{a}", fmt(v)) for a, v in zip(_AXES, pose.axis, strict=True)]
    for bound, values in (("min", problem.volume_min), ("max", problem.volume_max)):
        if values:
            keys += [(f"volume.{bound}.{a}", fmt(v)) for a, v in zip(dims, values, strict=True)]
    optional = {
        "objective": problem.objective,
        "objective.threshold": None
        if problem.objective_threshold is None
        else fmt(problem.objective_threshold),
        "threshold": None if problem.threshold is None else fmt(problem.threshold),
        "sampler": problem.sampler,
    }
    keys += [(k, v) for k, v in optional.items() if v is not None]
    keys += list(problem.extra.items())
    lines = ["[problem]", *(_line(k, v) for k, v in keys)]
    for name, entries in (("benchmark", problem.benchmark), ("planner", problem.planners)):
        if entries:
            lines += ["", f"[{name}]", *(_line(k, v) for k, v in entries.items())]
    return "".join(line + "\n" for line in lines)


def write(problem: Problem, path: str | os.PathLike[str]) -> None:
    write_text_atomic(path, dumps(problem))


def _configuration(pose: Pose, is_3d: bool) -> list[float]:
    if not is_3d:
        return [pose.position[0], pose.position[1], pose.angle]
    rotation = axis_angle_to_matrix(np.array(pose.axis), pose.angle)
    return [*pose.position, *matrix_to_euler(rotation).tolist()]


def problem_to_environment(problem: Problem) -> tuple[Environment, QuerySet]:
    """The problem as an environment (one rigid robot centred on its vertex mean, as OMPL.app
    centres it; the world as one obstacle mesh) and its start-goal query."""
    base = BaseType.VOLUMETRIC if problem.is_3d else BaseType.PLANAR
    robot = MultiBody(
        kind=MultiBodyKind.ACTIVE,
        bodies=[
            Body(
                mesh=problem.robot,
                recenter=Recenter.COM,
                base_type=base,
                base_motion=BaseMotion.ROTATIONAL,
            )
        ],
    )
    multibodies = [robot]
    if problem.world is not None:
        world = Body(mesh=problem.world, recenter=Recenter.NONE)
        multibodies.append(MultiBody(kind=MultiBodyKind.PASSIVE, bodies=[world]))
    waypoints = np.array(
        [_configuration(problem.start, problem.is_3d), _configuration(problem.goal, problem.is_3d)]
    )
    if problem.volume_min:
        ranges = list(zip(problem.volume_min, problem.volume_max, strict=True))
    else:
        ranges = _inferred_volume(problem, waypoints)
    environment = Environment(
        boundary=Boundary(shape=BoundaryShape.BOX, ranges=ranges),
        multibodies=multibodies,
        folder=problem.folder,
    )
    return environment, QuerySet(queries=[Query(waypoints={0: waypoints})])


def _inferred_volume(problem: Problem, waypoints: np.ndarray) -> list[tuple[float, float]]:
    """The bounds OMPL.app infers when a problem gives none: the box around the world mesh's
    vertices, grown to hold the start and goal positions."""
    dims = 3 if problem.is_3d else 2
    points = [waypoints[:, :dims]]
    if problem.world is not None:
        world = load_mesh(os.path.join(problem.folder or ".", problem.world))
        points.append(world.vertices[:, :dims])
    every = np.concatenate(points)
    return list(zip(every.min(axis=0).tolist(), every.max(axis=0).tolist(), strict=True))


def _pose(configuration: np.ndarray, is_3d: bool) -> Pose:
    if not is_3d:
        x, y, yaw = configuration.tolist()
        return Pose(position=(x, y, 0.0), angle=yaw)
    x, y, z, *angles = configuration.tolist()
    axis, angle = matrix_to_axis_angle(euler_to_matrix(np.array(angles)))
    ax, ay, az = axis.tolist()
    return Pose(position=(x, y, z), axis=(ax, ay, az), angle=float(angle))


def environment_to_problem(
    environment: Environment, queries: QuerySet | None, name: str = ""
) -> Problem:
    """The OMPL.app problem of an environment that is one rigid robot (a single free,
    rotating body recentred on its vertex mean) and at most one obstacle mesh placed as is,
    with a query of one start and one goal. Anything else raises :class:`ConversionError`."""
    robots = environment.robots
    if len(robots) != 1 or len(robots[0].bodies) != 1 or robots[0].joints:
        raise ConversionError("an OMPL.app problem has exactly one robot of one rigid body")
    body = robots[0].bodies[0]
    if body.base_type not in (BaseType.PLANAR, BaseType.VOLUMETRIC):
        raise ConversionError("the OMPL.app robot must have a free (planar or volumetric) base")
    if body.base_motion is not BaseMotion.ROTATIONAL or body.recenter is not Recenter.COM:
        raise ConversionError("the OMPL.app robot rotates and is centred on its vertex mean")
    obstacles = environment.obstacles
    if len(obstacles) > 1 or any(len(o.bodies) != 1 or o.moving for o in obstacles):
        raise ConversionError("an OMPL.app problem has at most one world mesh")
    world = obstacles[0].bodies[0] if obstacles else None
    if world is not None and (
        world.recenter is not Recenter.NONE or not world.transform.is_identity
    ):
        raise ConversionError("the OMPL.app world mesh is used as is (no recentring, no transform)")
    if environment.boundary is None:
        raise ConversionError("an OMPL.app problem needs a boundary (the volume)")
    is_3d = body.base_type is BaseType.VOLUMETRIC
    ranges = environment.boundary.position_ranges()[: 3 if is_3d else 2]
    if len(ranges) != (3 if is_3d else 2):
        raise ConversionError("the boundary has fewer dimensions than the robot moves in")
    if queries is None:
        raise ConversionError("an OMPL.app problem needs a start and a goal: give a query")
    if len(queries.queries) != 1 or set(queries.queries[0].waypoints) != {0}:
        raise ConversionError("an OMPL.app problem has one query of the one robot")
    waypoints = queries.queries[0].waypoints[0]
    if waypoints.shape != (2, 6 if is_3d else 3):
        raise ConversionError("an OMPL.app query is one start and one goal of the robot")
    return Problem(
        name=name,
        robot=body.mesh,
        world=None if world is None else world.mesh,
        is_3d=is_3d,
        start=_pose(waypoints[0], is_3d),
        goal=_pose(waypoints[1], is_3d),
        volume_min=[lo for lo, _ in ranges],
        volume_max=[hi for _, hi in ranges],
        folder=environment.folder,
    )
