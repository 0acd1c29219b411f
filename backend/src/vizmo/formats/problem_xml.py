"""XML problem files of Vizmo (formats.md 1.8) and open-ppl (1.2), and open-ppl ``.robot`` files.

Read: ``<MotionPlanning>`` with the inputs in ``<Input>`` (Vizmo) or ``<Problem>`` (open-ppl)
and the solvers in ``<MPProblem>`` or ``<Library>``. Element names are case-insensitive,
attribute names are not; names of files resolve against the folder of the file naming them.

- ``<Environment filename>``: the ``.env`` (any era; open-ppl's hold only obstacles).
- ``<Robot label filename>``: a ``.robot`` file (an Active block without ``Active``), a mesh
  file (one rigid body: ``baseType`` planar|volumetric|fixed and ``baseMovement``
  rotational|translational as open-ppl gives them for URDFs, volumetric rotational by
  default), a ``.urdf`` (those attributes too; a fixed base by default) or an ``.xml`` file
  whose root is a ``<Robot>``. Without a filename, a ``<MultiBody>`` child holds the robot:
  a ``filename`` of its own, or ``type="active"`` with one ``<Base>`` and ``<Link>`` bodies
  (``type movement transform filename comAdjustment color textureFile mass``), each link
  with one ``<Connection parentIndex childIndex joint range range2 transformParentToDH
  initialDHParams transformDHToChild>``. Transforms are ``x y z rx ry rz`` in degrees,
  ranges ``lo:hi`` in units of pi (lengths for prismatic joints), DH angles radians.
- ``<Query filename>`` (a ``.query``) and ``<Task robot>`` with ``<StartConstraints>`` and
  ``<GoalConstraints>`` of ``<CSpaceConstraint point>`` (angles in units of pi). A task with
  other constraints (``<Random/>``, boundaries) has no fixed configurations and is skipped.
- ``<Solver mpStrategyLabel seed baseFilename>``, other attributes kept.

The model's mesh names are relative to the ``.env``'s folder: names from files elsewhere are
rebased. Documents with a DOCTYPE are refused, so no entity is ever expanded.

Written (:func:`write`): the XML in the problem's style, ``STEM.env`` with every multibody
but the labelled robots, ``STEM-K.robot`` for labelled robot K, and the queries as tasks
(open-ppl style, when each names one labelled robot) or as ``STEM.query``. Reading that
back gives an equal problem.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from lxml import etree

from vizmo.errors import FormatError
from vizmo.formats import env as env_format
from vizmo.formats import query as query_format
from vizmo.formats import urdf
from vizmo.formats.cfg import LARGEST, CfgUnits, in_range
from vizmo.formats.mesh import is_mesh_file
from vizmo.formats.numbers import DEGREE, PI, fmt
from vizmo.formats.textio import read_text, write_text_atomic
from vizmo.formats.tokens import is_number
from vizmo.formats.xmltext import parse_xml
from vizmo.model import (
    BaseMotion,
    BaseType,
    Body,
    DHParams,
    Environment,
    Joint,
    JointKind,
    MultiBody,
    MultiBodyKind,
    Query,
    QuerySet,
    Recenter,
    Solver,
    Transform,
    XmlProblem,
    XmlStyle,
)
from vizmo.model.environment import Range

_SEED = re.compile(r"[+-]?[0-9]{1,19}")
_INDEX = re.compile(r"[0-9]{1,9}")
_SOLVER_ATTRIBUTES = ("mpStrategyLabel", "seed", "baseFilename")
_BASES = {"planar": BaseType.PLANAR, "volumetric": BaseType.VOLUMETRIC, "fixed": BaseType.FIXED}
_MOTIONS = {"rotational": BaseMotion.ROTATIONAL, "translational": BaseMotion.TRANSLATIONAL}
_RECENTERS = {"com": Recenter.COM, "surface": Recenter.SURFACE, "none": Recenter.NONE}
_JOINTS = {kind.value: kind for kind in JointKind}
_T_WHAT = "x y z rx ry rz (degrees)"
_SECTIONS = {XmlStyle.VIZMO: ("Input", "MPProblem"), XmlStyle.OPENPPL: ("Problem", "Library")}
_BAKED = "#"
"""Mesh names holding this are built in memory (URDF primitives), not files."""

# ----------------------------------------------------------------------------- reading


def _name(element: Any) -> str:
    return str(element.tag).rsplit("}", 1)[-1].lower()


def _children(element: Any, name: str) -> list[Any]:
    return [child for child in element if _name(child) == name]


@dataclass(frozen=True)
class _Document:
    """One XML file: its name for errors, the folder its names resolve in, its root."""

    file: str
    root: Any

    @property
    def folder(self) -> str:
        return os.path.dirname(os.path.abspath(self.file))

    @classmethod
    def load(cls, file: str) -> _Document:
        return cls(file, parse_xml(read_text(file), file))

    def error(
        self, element: Any, message: str, expected: str | None = None, found: str | None = None
    ) -> FormatError:
        return FormatError(
            message, file=self.file, line=element.sourceline, expected=expected, found=found
        )

    def attribute(self, element: Any, name: str) -> str:
        value = element.get(name)
        if value is None:
            raise self.error(element, f"<{element.tag}> without {name}", f'{name}="..."')
        return str(value)

    def choice(self, element: Any, name: str, options: dict[str, Any], default: str | None) -> Any:
        """The option an attribute names (case-insensitive)."""
        text = element.get(name, default)
        if text is None:
            text = self.attribute(element, name)
        value = options.get(text.strip().lower())
        if value is None:
            raise self.error(element, f"bad {name}", " or ".join(options), text)
        return value

    def numbers(self, element: Any, name: str, count: int | None, what: str) -> list[float]:
        text = self.attribute(element, name)
        words = text.split()
        values = []
        for word in words:
            if not is_number(word) or not in_range(float(word)):
                raise self.error(
                    element,
                    f"bad number in {name}",
                    f"decimal numbers of at most {LARGEST:g}",
                    word,
                )
            values.append(float(word))
        if count is not None and len(values) != count:
            raise self.error(element, f"wrong number of values in {name}", f"{count} {what}", text)
        return values

    def transform(self, element: Any, name: str) -> Transform:
        v = self.numbers(element, name, 6, _T_WHAT)
        return Transform(
            position=(v[0], v[1], v[2]), rotation=(v[3] * DEGREE, v[4] * DEGREE, v[5] * DEGREE)
        )

    def range(self, element: Any, name: str, factor: float) -> Range:
        text = self.attribute(element, name)
        parts = text.split(":")
        if len(parts) != 2 or not all(is_number(p.strip()) for p in parts):
            raise self.error(element, f"bad {name}", "min:max", text)
        low, high = (float(p) * factor for p in parts)
        if not (np.isfinite(low) and np.isfinite(high)) or low > high:
            raise self.error(element, f"bad {name}", "finite min:max with min <= max", text)
        return (low, high)

    def index(self, element: Any, name: str) -> int:
        text = self.attribute(element, name).strip()
        if _INDEX.fullmatch(text) is None:
            raise self.error(element, f"bad {name}", "a body index", text)
        return int(text)

    def path(self, element: Any, name: str) -> str:
        """The file an attribute names, which must exist (relative to this file's folder)."""
        filename = self.attribute(element, name)
        path = os.path.join(os.path.dirname(self.file), filename)
        if not os.path.isfile(path):
            raise self.error(element, "no such file", "an existing file", filename)
        return path


def _rebased(name: str, source: str | None, target: str) -> str:
    """A file name relative to folder ``source`` as a name relative to folder ``target``."""
    if source is None or source == target:
        return name
    return os.path.relpath(os.path.join(source, name), target)


def _base(
    doc: _Document, element: Any, default: tuple[BaseType, BaseMotion | None]
) -> tuple[BaseType, BaseMotion | None]:
    """open-ppl's ``baseType`` and ``baseMovement`` of a robot given by one file."""
    if element.get("baseType") is None and element.get("baseMovement") is None:
        return default
    base = doc.choice(element, "baseType", _BASES, "volumetric")
    if base is BaseType.FIXED:
        if element.get("baseMovement", "fixed").strip().lower() != "fixed":
            raise doc.error(element, "a fixed base does not move", 'baseMovement="fixed"')
        return base, None
    return base, doc.choice(element, "baseMovement", _MOTIONS, "rotational")


def _robot_file(doc: _Document, element: Any) -> Environment:
    """A robot from the file ``element`` names: ``.robot``, mesh, ``.urdf`` or ``.xml``."""
    path = doc.path(element, "filename")
    lower = path.lower()
    if lower.endswith(".urdf"):
        base, motion = _base(doc, element, (BaseType.FIXED, None))
        return urdf.read(path, load_geometry=False, base_type=base, base_motion=motion)
    if lower.endswith(".xml"):
        inner = _Document.load(path)
        if _name(inner.root) != "robot":
            raise inner.error(inner.root, "not a robot file", "<Robot>", str(inner.root.tag))
        return _robot_content(inner, inner.root)
    if is_mesh_file(path):
        base, motion = _base(doc, element, (BaseType.VOLUMETRIC, BaseMotion.ROTATIONAL))
        name = doc.attribute(element, "filename")
        body = Body(mesh=name, base_type=base, base_motion=motion)
        robot = Environment(
            multibodies=[MultiBody(kind=MultiBodyKind.ACTIVE, bodies=[body])], folder=doc.folder
        )
        robot._mesh_sources = {name: (doc.file, element.sourceline or 1)}
        return robot
    return read_robot_environment(path, load_geometry=False)


def _robot_content(doc: _Document, element: Any) -> Environment:
    """The robot of a ``<Robot>`` element without a filename: its ``<MultiBody>``."""
    multibodies = _children(element, "multibody")
    if not multibodies:
        raise doc.error(element, "a robot without a body", 'filename="..." or a <MultiBody>')
    if len(multibodies) > 1:
        raise doc.error(multibodies[1], "a second <MultiBody> in one robot", "one <MultiBody>")
    multibody = multibodies[0]
    if multibody.get("filename") is not None:
        return _robot_file(doc, multibody)
    if doc.attribute(multibody, "type").strip().lower() != "active":
        raise doc.error(multibody, "a robot's multibody is active", 'type="active"')
    return _xml_multibody(doc, multibody)


def _xml_body(doc: _Document, element: Any, link: bool) -> Body:
    kinds = {"joint": BaseType.JOINT} if link else _BASES
    base = doc.choice(element, "type", kinds, None)
    motion = None
    if base in (BaseType.PLANAR, BaseType.VOLUMETRIC):
        motion = doc.choice(element, "movement", _MOTIONS, None)
    elif element.get("movement") is not None:
        raise doc.error(element, "fixed and joint bodies have no movement", "no movement")
    color = None
    if element.get("color") is not None:
        rgba = doc.numbers(element, "color", None, "r g b [a]")
        if len(rgba) not in (3, 4):
            raise doc.error(element, "bad color", "r g b [a]", element.get("color"))
        color = (rgba[0], rgba[1], rgba[2], rgba[3] if len(rgba) == 4 else 1.0)
    mass = None
    if element.get("mass") is not None:
        mass = doc.numbers(element, "mass", 1, "mass")[0]
    return Body(
        mesh=doc.attribute(element, "filename"),
        color=color,
        texture=element.get("textureFile"),
        recenter=doc.choice(element, "comAdjustment", _RECENTERS, "none"),
        transform=doc.transform(element, "transform") if base is BaseType.FIXED else Transform(),
        base_type=base,
        base_motion=motion,
        mass=mass,
    )


def _connection(doc: _Document, element: Any) -> Joint:
    kind = doc.choice(element, "joint", _JOINTS, None)
    limits: list[Range] = []
    if kind is JointKind.PRISMATIC:
        if element.get("range") is not None:
            limits = [doc.range(element, "range", 1.0)]
    elif kind is not JointKind.NONACTUATED:
        limits = [doc.range(element, "range", PI)]
        if kind is JointKind.SPHERICAL:
            limits.append(doc.range(element, "range2", PI))
    alpha, a, d, theta = doc.numbers(element, "initialDHParams", 4, "alpha a d theta (radians)")
    return Joint(
        parent=doc.index(element, "parentIndex"),
        child=doc.index(element, "childIndex"),
        kind=kind,
        limits=limits,
        to_dh=doc.transform(element, "transformParentToDH"),
        dh=DHParams(alpha=alpha, a=a, d=d, theta=theta),
        to_child=doc.transform(element, "transformDHToChild"),
    )


def _xml_multibody(doc: _Document, element: Any) -> Environment:
    """open-ppl's ``<MultiBody type="active">``: one ``<Base>``, ``<Link>``s with connections."""
    parts = [c for c in element if _name(c) in ("base", "link")]
    bases = [c for c in parts if _name(c) == "base"]
    if len(bases) != 1:
        where = bases[1] if bases else element
        raise doc.error(where, f"a multibody with {len(bases)} bases", "one <Base>")
    bodies: list[Body] = []
    joints: list[tuple[Joint, Any]] = []
    for position, part in enumerate(parts):
        link = _name(part) == "link"
        index = part.get("index")
        if index is not None and index.strip() != str(position):
            raise doc.error(part, "bodies are indexed in file order", f'index="{position}"', index)
        bodies.append(_xml_body(doc, part, link))
        if link:
            connections = list(part)
            if len(connections) != 1 or _name(connections[0]) != "connection":
                raise doc.error(part, "a link holds one connection", "one <Connection>")
            joint = _connection(doc, connections[0])
            if joint.child != position or joint.parent == position:
                raise doc.error(
                    connections[0],
                    "a link's connection moves the link from another body",
                    f'childIndex="{position}" and another parentIndex',
                )
            if joint.parent >= len(parts):
                raise doc.error(connections[0], "no such body", f"parentIndex < {len(parts)}")
            joints.append((joint, connections[0]))
    parent_of = {j.child: (j.parent, e) for j, e in joints}
    for start in parent_of:
        seen, node = set(), start
        while node in parent_of:
            if node in seen:
                raise doc.error(parent_of[node][1], "connections form a loop", "a tree of bodies")
            seen.add(node)
            node = parent_of[node][0]
    robot = MultiBody(kind=MultiBodyKind.ACTIVE, bodies=bodies, joints=[j for j, _ in joints])
    environment = Environment(multibodies=[robot], folder=doc.folder)
    for body, part in zip(bodies, parts, strict=True):
        environment._mesh_sources.setdefault(body.mesh, (doc.file, part.sourceline or 1))
    return environment


def _robot(doc: _Document, element: Any, folder: str) -> tuple[MultiBody, Environment]:
    """A ``<Robot>``, its names rebased to ``folder``; the environment it came in holds its
    baked meshes and the sources of its mesh names."""
    label = doc.attribute(element, "label")
    if element.get("filename") is not None:
        part = _robot_file(doc, element)
    else:
        part = _robot_content(doc, element)
    robot = part.multibodies[0]
    robot.label = label
    for body in robot.bodies:
        if body.mesh not in part.meshes:
            body.mesh = _rebased(body.mesh, part.folder, folder)
        if body.texture is not None:
            body.texture = _rebased(body.texture, part.folder, folder)
    part._mesh_sources = {
        (name if name in part.meshes else _rebased(name, part.folder, folder)): source
        for name, source in part._mesh_sources.items()
    }
    return robot, part


def _task(
    doc: _Document, element: Any, labels: list[str], units: CfgUnits, robots: int
) -> Query | None:
    """A task's start and goals as a query, or None if they are not all fixed points."""
    name = element.get("robot")
    if name is None and robots != 1:
        raise doc.error(element, "a task names its robot", 'robot="label"')
    robot = 0 if name is None else labels.index(name) if name in labels else -1
    if robot < 0:
        raise doc.error(element, "no robot has this label", " or ".join(labels) or "a robot", name)
    groups = [_children(element, "startconstraints"), _children(element, "goalconstraints")]
    constraints = [[c for g in group for c in g] for group in groups]
    if len(constraints[0]) != 1 or not constraints[1]:
        return None
    if any(_name(c) != "cspaceconstraint" for group in constraints for c in group):
        return None
    dofs = units.dofs(robot)
    rows = [doc.numbers(c, "point", dofs, "configuration values") for g in constraints for c in g]
    return Query(waypoints={robot: units.to_model(rows, robot, indexed=True)})


def _solver(doc: _Document, element: Any) -> Solver:
    seed = element.get("seed")
    if seed is not None and _SEED.fullmatch(seed.strip()) is None:
        raise doc.error(element, "bad seed", "an integer", seed)
    return Solver(
        strategy=doc.attribute(element, "mpStrategyLabel"),
        seed=None if seed is None else int(seed),
        base_filename=element.get("baseFilename"),
        extra={str(k): str(v) for k, v in element.attrib.items() if k not in _SOLVER_ATTRIBUTES},
    )


def read(path: str | os.PathLike[str], load_geometry: bool = True) -> XmlProblem:
    """A problem file with the files it names; with ``load_geometry`` the meshes are read."""
    doc = _Document.load(os.fspath(path))
    root = doc.root
    if _name(root) != "motionplanning":
        raise doc.error(root, "not a problem file", "<MotionPlanning>", str(root.tag))
    style = XmlStyle.OPENPPL if _children(root, "problem") else XmlStyle.VIZMO
    inputs = [c for s in root if _name(s) in ("input", "problem") for c in s]
    environments = [c for c in inputs if _name(c) == "environment"]
    if len(environments) != 1:
        where = environments[1] if environments else root
        raise doc.error(where, f"{len(environments)} environments", "one <Environment filename>")
    env_path = doc.path(environments[0], "filename")
    environment = env_format.read(env_path, load_geometry=False)
    folder = os.path.dirname(os.path.abspath(env_path))
    labels: list[str] = []
    robots: list[MultiBody] = []
    env_sources = dict(environment._mesh_sources)
    for element in (c for c in inputs if _name(c) == "robot"):
        robot, part = _robot(doc, element, folder)
        if robot.label in labels:
            raise doc.error(element, "two robots with one label", "a new label", robot.label)
        labels.append(str(robot.label))
        robots.append(robot)
        environment.meshes.update(part.meshes)
        for name, source in part._mesh_sources.items():
            environment._mesh_sources.setdefault(name, source)
    environment._mesh_sources.update(env_sources)
    environment.multibodies = robots + environment.multibodies
    queries: list[Query] = []
    units = CfgUnits(environment)
    for element in inputs:
        if _name(element) == "query":
            queries += query_format.read(doc.path(element, "filename"), environment).queries
        elif _name(element) == "task":
            task = _task(doc, element, labels, units, len(environment.robots))
            queries += [task] if task is not None else []
    solvers = [
        _solver(doc, c)
        for s in root
        if _name(s) in ("mpproblem", "library")
        for c in s
        if _name(c) == "solver"
    ]
    if load_geometry:
        env_format.load_geometry(environment)
    return XmlProblem(
        environment=environment,
        queries=QuerySet(queries=queries),
        solvers=solvers,
        style=style,
        folder=doc.folder,
    )


def read_robot_environment(path: str | os.PathLike[str], load_geometry: bool = True) -> Environment:
    """An open-ppl ``.robot`` file as an environment holding just that robot."""
    name = os.fspath(path)
    folder = os.path.dirname(os.path.abspath(name))
    environment = env_format.loads_robot(read_text(name), file=name, folder=folder)
    if load_geometry:
        env_format.load_geometry(environment)
    return environment


def read_robot(path: str | os.PathLike[str]) -> MultiBody:
    """The robot of an open-ppl ``.robot`` file (mesh names relative to its folder)."""
    return read_robot_environment(path, load_geometry=False).multibodies[0]


# ----------------------------------------------------------------------------- writing


def _declared(environment: Environment) -> list[MultiBody]:
    """The robots written as ``<Robot>`` elements: those with a label."""
    return [m for m in environment.multibodies if m.is_robot and m.label is not None]


def _task_robots(problem: XmlProblem) -> list[int] | None:
    """Each query's robot when the queries are written as open-ppl tasks: in that style,
    when every query has one labelled robot."""
    if problem.style is not XmlStyle.OPENPPL or not problem.queries.queries:
        return None
    robots = problem.environment.robots
    found = []
    for query in problem.queries.queries:
        if len(query.waypoints) != 1:
            return None
        (robot,) = query.waypoints
        if robot >= len(robots) or robots[robot].label is None:
            return None
        found.append(robot)
    return found


def dump_files(problem: XmlProblem, stem: str) -> dict[str, str]:
    """The files the XML of :func:`dumps` names, by name: the ``.env``, each labelled
    robot's ``.robot`` and, unless the queries are written as tasks, the ``.query``."""
    environment = problem.environment
    declared = _declared(environment)
    rest = [m for m in environment.multibodies if not any(m is d for d in declared)]
    files = {f"{stem}.env": env_format.dumps(environment.model_copy(update={"multibodies": rest}))}
    for number, robot in enumerate(declared):
        baked = next((b.mesh for b in robot.bodies if _BAKED in b.mesh), None)
        if baked is not None:
            raise ValueError(f"robot {robot.label!r}: the geometry {baked!r} is not a mesh file")
        files[f"{stem}-{number}.robot"] = env_format.dumps_robot(robot)
    if problem.queries.queries and _task_robots(problem) is None:
        files[f"{stem}.query"] = query_format.dumps(problem.queries, environment)
    return files


def _point(values: np.ndarray) -> str:
    return " ".join(fmt(v) for v in values.tolist())


def dumps(problem: XmlProblem, stem: str) -> str:
    """The XML text of a problem whose other files are :func:`dump_files` (same ``stem``)."""
    environment = problem.environment
    inputs_tag, solvers_tag = _SECTIONS[problem.style]
    root = etree.Element("MotionPlanning")
    inputs = etree.SubElement(root, inputs_tag)
    etree.SubElement(inputs, "Environment", filename=f"{stem}.env")
    for number, declared in enumerate(_declared(environment)):
        etree.SubElement(
            inputs, "Robot", label=str(declared.label), filename=f"{stem}-{number}.robot"
        )
    task_robots = _task_robots(problem)
    if task_robots is not None:
        units = CfgUnits(environment)
        robots = environment.robots
        for number, (query, robot) in enumerate(
            zip(problem.queries.queries, task_robots, strict=True)
        ):
            task = etree.SubElement(
                inputs, "Task", label=f"task{number}", robot=str(robots[robot].label)
            )
            values = units.to_file(query.waypoints[robot], robot, indexed=True)
            for group, rows in (("StartConstraints", values[:1]), ("GoalConstraints", values[1:])):
                holder = etree.SubElement(task, group)
                for row in rows:
                    etree.SubElement(holder, "CSpaceConstraint", point=_point(row))
    elif problem.queries.queries:
        etree.SubElement(inputs, "Query", filename=f"{stem}.query")
    section = etree.SubElement(root, solvers_tag)
    for solver in problem.solvers:
        element = etree.SubElement(section, "Solver", mpStrategyLabel=solver.strategy)
        if solver.seed is not None:
            element.set("seed", str(solver.seed))
        if solver.base_filename is not None:
            element.set("baseFilename", solver.base_filename)
        for key, value in solver.extra.items():
            element.set(key, value)
    text: bytes = etree.tostring(root, pretty_print=True, xml_declaration=True, encoding="UTF-8")
    return text.decode("utf-8")


def write(problem: XmlProblem, path: str | os.PathLike[str]) -> None:
    """The XML at ``path`` and its files next to it, named after its stem."""
    target = Path(path)
    for name, text in dump_files(problem, target.stem).items():
        write_text_atomic(target.with_name(name), text)
    write_text_atomic(target, dumps(problem, target.stem))
