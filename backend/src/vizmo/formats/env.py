"""PMPL/Vizmo environment files (``.env``) of every era (formats.md 1.1 and 1.2).

Reading detects the era from the content:

- current (Jul 2015 on): ``Boundary Box [a:b ; c:d ; e:f]`` (or Box2D, Sphere, Sphere2D),
  resolution tags, ``Multibodies N``, bodies with ``-c/-t/-a`` options, connections with
  limits in units of pi and DH angles in radians;
- 2013-2015: the boundary without brackets, ``#VIZMO_COLOR r g b`` before bodies, any word
  as the connections keyword, joints without limits;
- Plum (2000-2012): the multibody count first, ``MultiBody Active|Passive`` blocks of
  ``FreeBody``/``FixedBody`` lines, connections with DH angles in degrees, no boundary;
- open-ppl (2018 on): obstacles only, under an ``Obstacles N`` header.

Body rotations are degrees in every era; the model gets radians. Where the spec describes
a parser accident rather than the format, the reader is lenient: brackets, semicolons and
colons may touch their numbers or stand apart everywhere, a joint without a range gets the
full range (which also reads files saved by PMPL's lossy writer: one ``Spherical`` range,
``Unknown Joint Type`` for NonActuated), and ``Adjacencies`` may follow ``Connections``.

Vizmo's directive ``#VIZMO_MOVING [Planar|Volumetric Translational|Rotational]`` before a
multibody marks it moving (an obstacle names the base its DOFs move); PMPL skips it as a
comment. Writing the current era is complete: read -> write -> read gives an equal model and
a second write is byte-identical. The other eras are written as far as they can express the
model (see :func:`dumps`); a model no era can hold raises :class:`ValueError`.
"""

from __future__ import annotations

import os
import re
from collections.abc import Iterable, Sequence

import numpy as np

from vizmo.errors import FormatError
from vizmo.formats.mesh import load_mesh
from vizmo.formats.numbers import DEGREE, PI, fmt, unscale
from vizmo.formats.textio import read_text, write_text_atomic
from vizmo.formats.tokens import Token, TokenStream, is_integer, is_number, parse_number
from vizmo.model.environment import (
    BaseMotion,
    BaseType,
    Body,
    Boundary,
    BoundaryShape,
    DHParams,
    Environment,
    EnvironmentVariant,
    Joint,
    JointKind,
    MultiBody,
    MultiBodyKind,
    Range,
    Recenter,
    Transform,
)

COLOR = "#VIZMO_COLOR"
MOVING = "#VIZMO_MOVING"
DIRECTIVES = (COLOR, MOVING)
RESOLUTION_TAGS = ("PositionRes", "PositionResFactor", "Orientation", "TimeRes", "RDRes")

_RESOLUTIONS = {tag.lower(): tag for tag in RESOLUTION_TAGS}
_MULTIBODY_WORDS = ("active", "passive", "internal", "surface", "nonholonomic")
_KINDS = {
    "active": MultiBodyKind.ACTIVE,
    "nonholonomic": MultiBodyKind.ACTIVE,
    "passive": MultiBodyKind.PASSIVE,
    "internal": MultiBodyKind.INTERNAL,
    "surface": MultiBodyKind.SURFACE,
}
_KIND_WORDS = {
    MultiBodyKind.ACTIVE: "Active",
    MultiBodyKind.PASSIVE: "Passive",
    MultiBodyKind.INTERNAL: "Internal",
    MultiBodyKind.SURFACE: "Surface",
}
_RECENTER_WORDS = {Recenter.COM: "COM", Recenter.SURFACE: "Surface", Recenter.NONE: "None"}
_RECENTERS = {word.lower(): value for value, word in _RECENTER_WORDS.items()}
_BASE_WORDS = {BaseType.PLANAR: "Planar", BaseType.VOLUMETRIC: "Volumetric"}
_MOTION_WORDS = {BaseMotion.TRANSLATIONAL: "Translational", BaseMotion.ROTATIONAL: "Rotational"}
_PIECES = re.compile(r"[\[\];:]|[^\[\];:]+")
_OPTION = re.compile(r"-([A-Za-z])\(")
_FULL_TURN: Range = (-PI, PI)
_CONNECTION_TOKENS = 19  # i j kind, 6 + 4 + 6 numbers: the fewest tokens of one connection
_T_WHAT = "x y z rx ry rz (degrees)"


# ----------------------------------------------------------------------------- reading


class _Reader:
    """One pass over the tokens of an environment file of any era."""

    def __init__(self, text: str, file: str | None) -> None:
        self.stream = TokenStream.from_text(text, file, directives=DIRECTIVES)
        self.variant = EnvironmentVariant.CURRENT
        self.sources: dict[str, int] = {}
        """Mesh name -> line of the first body naming it."""
        self.color: tuple[float, float, float, float] | None = None
        """The ``#VIZMO_COLOR`` in force in the multibody being read."""

    # --- small pieces

    def split(self) -> None:
        """Split the next token at brackets, semicolons and colons, which may touch numbers."""
        stream = self.stream
        token = stream.peek()
        if token is None:
            return
        pieces = [
            Token(m.group(), token.line, token.column + m.start())
            for m in _PIECES.finditer(token.text)
        ]
        if len(pieces) > 1:
            stream.tokens[stream.position : stream.position + 1] = pieces

    def mark(self, mark: str) -> None:
        self.split()
        token = self.stream.next(repr(mark))
        if token.text != mark:
            raise self.stream.error("unexpected token", repr(mark), token)

    def piece_number(self, what: str) -> float:
        self.split()
        return self.stream.number(what)

    def at_range(self) -> bool:
        text = self.stream.peek_text()
        return ":" in text or (is_number(text) and self.stream.peek_text(1).startswith(":"))

    def range(self, what: str, factor: float = 1.0) -> Range:
        """``lo:hi`` (times ``factor``), with the colon touching its numbers or not."""
        self.split()
        token = self.stream.peek()
        low = self.scaled(self.piece_number(what), factor, token, what)
        self.mark(":")
        high = self.scaled(self.piece_number(what), factor, token, what)
        if low > high:
            raise self.stream.error("range minimum greater than its maximum", what, token)
        return (low, high)

    def scaled(self, value: float, factor: float, token: Token | None, what: str) -> float:
        result = value * factor
        if not np.isfinite(result):
            raise self.stream.error("number out of range", what, token)
        return result

    def transform(self, what: str = _T_WHAT) -> Transform:
        v = self.stream.numbers(6, what)
        return Transform(
            position=(v[0], v[1], v[2]), rotation=(v[3] * DEGREE, v[4] * DEGREE, v[5] * DEGREE)
        )

    def here(self, what: str) -> Token:
        """The next token, not consumed; the end of the file is an error."""
        token = self.stream.peek()
        if token is None:
            raise self.stream.error("unexpected end of file", what)
        return token

    def word(self, what: str) -> Token:
        token = self.stream.next(what)
        if token.text in DIRECTIVES:
            raise self.stream.error("directive out of place", what, token)
        return token

    def color_directive(self) -> None:
        r, g, b = self.stream.numbers(3, f"the red, green and blue of {COLOR}")
        self.color = (r, g, b, 1.0)

    def moving_directive(self) -> tuple[BaseType, BaseMotion] | None:
        stream = self.stream
        if not stream.peek_keyword("planar", "volumetric"):
            return None
        base = BaseType(stream.next().text.lower())
        return base, BaseMotion(stream.keyword("translational", "rotational"))

    def directives(self, moving_allowed: bool) -> tuple[bool, tuple[BaseType, BaseMotion] | None]:
        """``#VIZMO_COLOR`` (and, before a multibody, ``#VIZMO_MOVING``) directives."""
        moving, base = False, None
        while self.stream.peek_text() in DIRECTIVES:
            token = self.stream.next()
            if token.text == COLOR:
                self.color_directive()
            elif moving_allowed:
                moving, base = True, self.moving_directive()
            else:
                raise self.stream.error(
                    "directive out of place", f"{MOVING} only before a multibody", token
                )
        return moving, base

    # --- boundary and header

    def boundary(self) -> Boundary:
        stream = self.stream
        stream.keyword("boundary")
        self.split()
        shape_token = stream.peek()
        shape = stream.keyword("box", "box2d", "sphere", "sphere2d")
        dimension = 2 if shape.endswith("2d") else 3
        self.split()
        bracketed = stream.peek_text() == "["
        if not bracketed:
            self.variant = EnvironmentVariant.VIZMO_2013
        if shape.startswith("box"):
            ranges = self.box_ranges(bracketed, dimension == 2)
            if bracketed and len(ranges) != dimension:
                name = "Box" if dimension == 3 else "Box2D"
                hint = "3 ranges (a 2D box is Box2D)" if dimension == 3 else "2 ranges"
                raise stream.error(f"{name} with {len(ranges)} ranges", hint, shape_token)
            return Boundary(shape=BoundaryShape.BOX, ranges=ranges)
        if bracketed:
            self.mark("[")
        center = [self.piece_number("the sphere's centre") for _ in range(dimension)]
        if bracketed:
            self.mark(";")
        radius_token = stream.peek()
        radius = self.piece_number("the sphere's radius")
        if radius < 0:
            raise stream.error("negative radius", "the sphere's radius", radius_token)
        if bracketed:
            self.mark("]")
        return Boundary(shape=BoundaryShape.SPHERE, center=center, radius=radius)

    def box_ranges(self, bracketed: bool, planar: bool) -> list[Range]:
        what = "a range min:max"
        if not bracketed:
            ranges = [self.range(what), self.range(what)]
            if not planar and self.at_range():
                ranges.append(self.range(what))
            return ranges
        self.mark("[")
        ranges = [self.range(what)]
        while True:
            self.split()
            token = self.stream.next("';' or ']'")
            if token.text == "]":
                return ranges
            if token.text != ";":
                raise self.stream.error("unexpected token", "';' or ']'", token)
            ranges.append(self.range(what))

    def environment(self) -> Environment:
        stream = self.stream
        if stream.at_end:
            raise stream.error("empty environment file", "'Boundary' or a multibody count")
        boundary = None
        resolutions: dict[str, float] = {}
        if is_integer(stream.peek_text()):
            self.variant = EnvironmentVariant.PLUM
            multibodies = self.plum_environment()
        else:
            if stream.peek_keyword("boundary"):
                boundary = self.boundary()
            while True:
                token = stream.next("a resolution tag or 'Multibodies'")
                word = token.text.lower()
                if word in ("multibodies", "obstacles"):
                    break
                tag = _RESOLUTIONS.get(word)
                if tag is None:
                    expected = ", ".join(RESOLUTION_TAGS) + " or 'Multibodies'"
                    raise stream.error("unknown resolution tag", expected, token)
                resolutions[tag] = stream.number(f"the {tag} value")
            if word == "obstacles":
                self.variant = EnvironmentVariant.OPENPPL
            count = stream.count("the number of multibodies", 3)
            multibodies = [self.multibody() for _ in range(count)]
        if not stream.at_end:
            raise stream.error(
                "unexpected token after the last multibody",
                "end of file (is the multibody count too small?)",
            )
        return Environment(
            boundary=boundary,
            resolutions=resolutions,
            multibodies=multibodies,
            variant=self.variant,
        )

    # --- multibodies (current, 2013 and open-ppl)

    def multibody(self) -> MultiBody:
        stream = self.stream
        self.color = None
        moving, base = self.directives(moving_allowed=True)
        if self.variant is EnvironmentVariant.OPENPPL and not stream.peek_keyword(
            *_MULTIBODY_WORDS
        ):
            word = "passive"
        else:
            word = stream.keyword(*_MULTIBODY_WORDS)
        if word in ("active", "nonholonomic"):
            robot = self.active(nonholonomic=word == "nonholonomic")
            robot.moving = moving
            return robot
        label = self.word("the surface's label").text if word == "surface" else None
        body = self.obstacle_body()
        if base is not None:
            body.base_type, body.base_motion = base
        return MultiBody(kind=_KINDS[word], bodies=[body], label=label, moving=moving)

    def body_start(
        self,
    ) -> tuple[Token, tuple[float, float, float, float] | None, str | None, Recenter]:
        """The file name and options that start every body of these eras."""
        self.directives(moving_allowed=False)
        token = self.word("a geometry file name")
        self.sources.setdefault(token.text, token.line)
        color, texture, recenter = self.options()
        return token, color, texture, recenter

    def options(self) -> tuple[tuple[float, float, float, float] | None, str | None, Recenter]:
        stream = self.stream
        color, texture, recenter = self.color, None, Recenter.COM
        while (match := _OPTION.match(stream.peek_text())) is not None:
            first = stream.next()
            option = first.text[: match.end()]
            parts = [first.text[match.end() :]]
            while ")" not in parts[-1]:
                parts.append(stream.next(f"the ')' that closes {option}").text)
            inside, _, after = " ".join(parts).partition(")")
            if after:
                raise stream.error("unexpected text after ')'", "whitespace", first)
            letter = match.group(1).lower()
            if letter == "c":
                values = inside.replace(",", " ").split()
                if len(values) not in (3, 4):
                    raise stream.error("bad colour", "-c(r g b a)", first)
                rgba = [parse_number(v, stream, first, "a colour component") for v in values]
                color = (rgba[0], rgba[1], rgba[2], rgba[3] if len(rgba) == 4 else 1.0)
            elif letter == "t":
                texture = inside.strip()
                if not texture or " " in texture:
                    raise stream.error("bad texture", "-t(file)", first)
            elif letter == "a":
                choice = _RECENTERS.get(inside.strip().lower())
                if choice is None:
                    raise stream.error("bad recentring", "-a(COM), -a(Surface) or -a(None)", first)
                recenter = choice
            # Other options (e.g. a planner's -w(weight)) do not concern geometry: skipped.
        return color, texture, recenter

    def obstacle_body(self) -> Body:
        token, color, texture, recenter = self.body_start()
        return Body(
            mesh=token.text,
            color=color,
            texture=texture,
            recenter=recenter,
            transform=self.transform(),
        )

    def robot_body(self) -> tuple[Body, Token]:
        stream = self.stream
        token, color, texture, recenter = self.body_start()
        mass = stream.number("the body's mass") if is_number(stream.peek_text()) else None
        kind = stream.keyword("planar", "volumetric", "fixed", "joint")
        body = Body(
            mesh=token.text,
            color=color,
            texture=texture,
            recenter=recenter,
            mass=mass,
            base_type=BaseType(kind),
        )
        if kind in ("planar", "volumetric"):
            body.base_motion = BaseMotion(stream.keyword("translational", "rotational"))
        elif kind == "fixed":
            body.transform = self.transform()
        return body, token

    def active(self, nonholonomic: bool) -> MultiBody:
        stream = self.stream
        count_token = stream.peek()
        count = stream.count("the number of bodies", 2)
        if count == 0:
            raise stream.error("a robot needs at least one body", "1 or more", count_token)
        bodies, body_tokens = zip(*(self.robot_body() for _ in range(count)), strict=True)
        adjacencies = self.adjacencies(count) if stream.peek_keyword("adjacencies") else []
        joints: list[Joint] = []
        joint_tokens: list[Token] = []
        if self.connections_keyword():
            for _ in range(stream.count("the number of connections", _CONNECTION_TOKENS)):
                joint_tokens.append(self.here("a connection"))
                joints.append(self.connection(count))
        if not adjacencies and stream.peek_keyword("adjacencies"):
            adjacencies = self.adjacencies(count)
        if nonholonomic:
            self.skip_controls()
        robot = MultiBody(
            kind=MultiBodyKind.ACTIVE, bodies=list(bodies), joints=joints, adjacencies=adjacencies
        )
        self.check_tree(robot, list(body_tokens), joint_tokens)
        return robot

    def connections_keyword(self) -> bool:
        """Whether a connections section follows (a robot without one has no joints)."""
        stream = self.stream
        if stream.at_end or stream.peek_text() in DIRECTIVES:
            return False
        if stream.peek_keyword(*_MULTIBODY_WORDS):
            return False
        if self.variant is EnvironmentVariant.VIZMO_2013:
            token = self.word("the connections keyword")
            if is_number(token.text):
                raise stream.error("unexpected token", "'Connections'", token)
        else:
            stream.keyword("connections", "connection")
        return True

    def adjacencies(self, count: int) -> list[tuple[int, int]]:
        stream = self.stream
        stream.keyword("adjacencies")
        pairs = []
        for _ in range(stream.count("the number of adjacencies", 2)):
            first = stream.integer("a body index", 0, count - 1)
            pairs.append((first, stream.integer("a body index", 0, count - 1)))
        return pairs

    def connection(self, count: int) -> Joint:
        stream = self.stream
        parent = stream.integer("the parent body index", 0, count - 1)
        child = stream.integer("the child body index", 0, count - 1)
        word = stream.keyword("revolute", "spherical", "prismatic", "nonactuated", "unknown")
        if word == "unknown":  # PMPL's writer says "Unknown Joint Type" for NonActuated
            stream.keyword("joint")
            stream.keyword("type")
            word = "nonactuated"
        kind = JointKind(word)
        what = "the joint range min:max (units of pi)"
        if kind is JointKind.PRISMATIC:
            limits = [self.range("the joint range min:max")] if self.at_range() else []
        else:
            limits = [
                self.range(what, PI) if self.at_range() else _FULL_TURN
                for _ in range(kind.dof_count)
            ]
        to_dh = self.transform(f"the transform to the DH frame: {_T_WHAT}")
        alpha, a, d, theta = stream.numbers(4, "the DH parameters alpha a d theta (radians)")
        to_child = self.transform(f"the transform to the child: {_T_WHAT}")
        return Joint(
            parent=parent,
            child=child,
            kind=kind,
            limits=limits,
            to_dh=to_dh,
            dh=DHParams(alpha=alpha, a=a, d=d, theta=theta),
            to_child=to_child,
        )

    def skip_controls(self) -> None:
        """A NonHolonomic robot's velocity bounds and control lines: read, not modelled."""
        stream = self.stream
        stream.keyword("velocitybounds")
        for _ in range(2):
            if self.at_range():
                self.range("a velocity bound")
            else:
                stream.number("a velocity bound")
        stream.keyword("controls")
        lines = stream.count("the number of controls")
        seen: set[int] = set()
        while (token := stream.peek()) is not None and (token.line in seen or len(seen) < lines):
            seen.add(token.line)
            stream.next()

    def check_tree(
        self, robot: MultiBody, body_tokens: list[Token], joint_tokens: list[Token]
    ) -> None:
        """Connections must hang every 'Joint' body from a base. The first connection to a
        body is its tree parent; a later connection to it, or one to a base, closes a chain
        (closed chains are kept as given: forward kinematics follows the tree)."""
        stream = self.stream
        parent_of: dict[int, tuple[int, int]] = {}
        """child -> (parent, joint index)"""
        for number, (joint, token) in enumerate(zip(robot.joints, joint_tokens, strict=True)):
            if joint.parent == joint.child:
                raise stream.error("a connection joins a body to itself", "two bodies", token)
            if robot.bodies[joint.child].base_type is BaseType.JOINT:
                parent_of.setdefault(joint.child, (joint.parent, number))
        for index, (body, token) in enumerate(zip(robot.bodies, body_tokens, strict=True)):
            if body.base_type is BaseType.JOINT and index not in parent_of:
                raise stream.error(
                    f"body {index} is a 'Joint' body that no connection moves",
                    "a connection to it",
                    token,
                )
        grounded: set[int] = set()
        for start in parent_of:
            chain: dict[int, None] = {}  # ordered, with set lookups
            node = start
            while node in parent_of and node not in grounded:
                if node in chain:
                    token = joint_tokens[parent_of[node][1]]
                    raise stream.error("connections form a loop", "a tree of bodies", token)
                chain[node] = None
                node = parent_of[node][0]
            grounded.update(chain)

    # --- Plum (2000-2012)

    def plum_environment(self) -> list[MultiBody]:
        count = self.stream.count("the number of multibodies", 6)
        return [m for _ in range(count) for m in self.plum_multibody()]

    def plum_multibody(self) -> list[MultiBody]:
        """One ``MultiBody`` block; a passive block becomes one obstacle per body."""
        stream = self.stream
        self.color = None
        moving, base = self.directives(moving_allowed=True)
        stream.keyword("multibody")
        active = stream.keyword("active", "passive", "pasive") == "active"
        count_token = stream.peek()
        count = stream.count("the number of bodies", 3)
        if count == 0:
            raise stream.error("a multibody needs at least one body", "1 or more", count_token)
        bodies: list[Body] = []
        tokens: list[Token] = []
        fixed: list[bool] = []
        index_of: dict[int, int] = {}
        for position in range(count):
            self.directives(moving_allowed=False)
            is_fixed = stream.keyword("freebody", "fixedbody") == "fixedbody"
            index_token = stream.peek()
            index = stream.integer("the body index", 0)
            if index in index_of:
                raise stream.error("duplicate body index", "a new index", index_token)
            index_of[index] = position
            token, color, texture, recenter = self.body_start()
            transform = Transform()
            if is_fixed or is_number(stream.peek_text()):
                transform = self.transform()
            keep = is_fixed or not active  # a FreeBody's placement is its configuration's
            bodies.append(
                Body(
                    mesh=token.text,
                    color=color,
                    texture=texture,
                    recenter=recenter,
                    transform=transform if keep else Transform(),
                )
            )
            tokens.append(token)
            fixed.append(is_fixed)
        joints: list[Joint] = []
        joint_tokens: list[Token] = []
        if stream.accept("connection", "connections"):
            for _ in range(stream.count("the number of connections", _CONNECTION_TOKENS + 1)):
                joint_tokens.append(self.here("a connection"))
                joints.append(self.plum_connection(index_of))
        if not active:
            if joints:
                raise stream.error(
                    "a passive multibody with connections", "'Connection 0'", joint_tokens[0]
                )
            for body in bodies:
                if base is not None:
                    body.base_type, body.base_motion = base
            return [
                MultiBody(kind=MultiBodyKind.PASSIVE, bodies=[b], moving=moving) for b in bodies
            ]
        children = {j.child for j in joints}
        free = [p for p in range(len(bodies)) if not fixed[p]]
        if free and not any(fixed) and all(p in children for p in free):
            children.discard(free[0])  # a closed chain through every body: the first is the base
        for position, body in enumerate(bodies):
            if position in children:
                if fixed[position]:
                    raise stream.error(
                        "a FixedBody cannot hang on a connection", "a FreeBody", tokens[position]
                    )
                body.base_type = BaseType.JOINT
            elif fixed[position]:
                body.base_type = BaseType.FIXED
            else:
                body.base_type, body.base_motion = BaseType.VOLUMETRIC, BaseMotion.ROTATIONAL
        robot = MultiBody(kind=MultiBodyKind.ACTIVE, bodies=bodies, joints=joints, moving=moving)
        self.check_tree(robot, tokens, joint_tokens)
        return [robot]

    def plum_index(self, index_of: dict[int, int], what: str) -> int:
        token = self.stream.peek()
        index = self.stream.integer(what, 0)
        if index not in index_of:
            raise self.stream.error("no body has this index", what, token)
        return index_of[index]

    def plum_connection(self, index_of: dict[int, int]) -> Joint:
        stream = self.stream
        parent = self.plum_index(index_of, "the parent body index")
        child = self.plum_index(index_of, "the child body index")
        actuated = stream.keyword("actuated", "nonactuated") == "actuated"
        to_dh = self.transform(f"the transform to the DH frame: {_T_WHAT}")
        alpha, a, d, theta = stream.numbers(4, "the DH parameters alpha a d theta (degrees)")
        prismatic = stream.keyword("revolute", "prismatic") == "prismatic"
        to_child = self.transform(f"the transform to the child: {_T_WHAT}")
        limits: list[Range] = []
        if not actuated:
            kind = JointKind.NONACTUATED
        elif prismatic:
            kind = JointKind.PRISMATIC
        else:
            kind, limits = JointKind.REVOLUTE, [_FULL_TURN]
        return Joint(
            parent=parent,
            child=child,
            kind=kind,
            limits=limits,
            to_dh=to_dh,
            dh=DHParams(alpha=alpha * DEGREE, a=a, d=d, theta=theta * DEGREE),
            to_child=to_child,
        )


def loads(
    text: str, file: str | None = None, folder: str | None = None, load_geometry: bool = False
) -> Environment:
    """An environment from the text of a ``.env`` of any era (``env.variant`` says which).

    ``folder`` is where mesh names resolve; with ``load_geometry`` the meshes are read."""
    reader = _Reader(text, file)
    environment = reader.environment()
    environment.folder = folder
    environment._mesh_sources = {name: (file, line) for name, line in reader.sources.items()}
    if load_geometry:
        _load_meshes(environment)
    return environment


def loads_robot(text: str, file: str | None = None, folder: str | None = None) -> Environment:
    """An environment holding the one robot of open-ppl's ``.robot`` text: an ``Active``
    block without the word ``Active`` (body count, bodies, connections)."""
    reader = _Reader(text, file)
    robot = reader.active(nonholonomic=False)
    if not reader.stream.at_end:
        raise reader.stream.error("unexpected token after the robot", "end of file")
    environment = Environment(multibodies=[robot], folder=folder)
    environment._mesh_sources = {name: (file, line) for name, line in reader.sources.items()}
    return environment


def read(path: str | os.PathLike[str], load_geometry: bool = True) -> Environment:
    name = os.fspath(path)
    folder = os.path.dirname(os.path.abspath(name))
    return loads(read_text(name), file=name, folder=folder, load_geometry=load_geometry)


def load_geometry(environment: Environment) -> None:
    """Read every mesh the bodies name (resolved against ``environment.folder``) that
    ``environment.meshes`` does not hold yet. A bad or missing mesh is a FormatError at the
    environment file's line where a body names it first."""
    _load_meshes(environment)


def _load_meshes(environment: Environment) -> None:
    folder = environment.folder or "."
    for name in mesh_names(environment):
        if name in environment.meshes:
            continue
        try:
            environment.meshes[name] = load_mesh(os.path.join(folder, name))
        except FormatError as error:
            source = environment._mesh_sources.get(name)
            if source is None:
                raise
            raise FormatError(
                f"cannot load the geometry {name!r} ({error})", file=source[0], line=source[1]
            ) from error


# ----------------------------------------------------------------------------- writing


def _numbers(values: Iterable[float], factor: float = 1.0) -> str:
    """File text of model values divided by ``factor``, each reading back exactly."""
    array = np.asarray(list(values), dtype=np.float64)
    written = unscale(array, factor)
    if not np.isfinite(written).all():
        raise ValueError(f"cannot write {array.tolist()}: not finite in the file's units")
    return " ".join(fmt(v) for v in written.tolist())


def _range(limits: Range, factor: float = 1.0) -> str:
    return _numbers(limits, factor).replace(" ", ":")


def _transform(transform: Transform) -> str:
    return f"{_numbers(transform.position)} {_numbers(transform.rotation, DEGREE)}"


def _word(text: str, what: str) -> str:
    """``text`` as one token that reads back as itself."""
    if not text or any(c.isspace() for c in text) or text.startswith("#") or _OPTION.match(text):
        raise ValueError(f"cannot write {what} {text!r} as one word of an environment file")
    return text


def _boundary(boundary: Boundary, bracketed: bool) -> str:
    if boundary.shape is BoundaryShape.BOX:
        if len(boundary.ranges) not in (2, 3):
            raise ValueError("a box boundary has 2 or 3 ranges")
        ranges = [_range(r) for r in boundary.ranges]
        if not bracketed:
            return "Boundary Box " + " ".join(ranges)
        name = "Box" if len(ranges) == 3 else "Box2D"
        return f"Boundary {name} [{' ; '.join(ranges)}]"
    if len(boundary.center) not in (2, 3):
        raise ValueError("a sphere boundary has a centre of 2 or 3 coordinates")
    name = "Sphere" if len(boundary.center) == 3 else "Sphere2D"
    center, radius = _numbers(boundary.center), _numbers([boundary.radius])
    return (
        f"Boundary {name} [{center} ; {radius}]"
        if bracketed
        else f"Boundary {name} {center} {radius}"
    )


def _options(body: Body) -> str:
    parts = []
    if body.color is not None:
        parts.append(f"-c({_numbers(body.color)})")
    if body.texture is not None:
        if ")" in body.texture:
            raise ValueError(f"cannot write the texture {body.texture!r} inside -t(...)")
        parts.append(f"-t({_word(body.texture, 'texture')})")
    if body.recenter is not Recenter.COM:
        parts.append(f"-a({_RECENTER_WORDS[body.recenter]})")
    return "".join(" " + p for p in parts)


def _base(body: Body, index: int) -> str:
    """``Planar|Volumetric Translational|Rotational`` of a free base."""
    if body.base_motion is None:
        raise ValueError(f"body {index}: a {body.base_type} base needs a base motion")
    assert body.base_type is not None
    return f"{_BASE_WORDS[body.base_type]} {_MOTION_WORDS[body.base_motion]}"


def _robot_body(body: Body, index: int, options: bool) -> str:
    head = _word(body.mesh, "the mesh name") + (_options(body) if options else "")
    if options and body.mass is not None:
        head += " " + _numbers([body.mass])
    if body.base_type is BaseType.JOINT:
        return head + " Joint"
    if body.base_type is BaseType.FIXED:
        return f"{head} Fixed {_transform(body.transform)}"
    if body.base_type is None:
        raise ValueError(f"robot body {index} ({body.mesh}) has no base type")
    return f"{head} {_base(body, index)}"


def _joint(joint: Joint, limits: bool) -> list[str]:
    """A connection of the current or 2013 era (the 2013 era has no ranges)."""
    word = {
        JointKind.REVOLUTE: "Revolute",
        JointKind.SPHERICAL: "Spherical",
        JointKind.PRISMATIC: "Prismatic",
        JointKind.NONACTUATED: "NonActuated",
    }[joint.kind]
    head = f"{joint.parent} {joint.child} {word}"
    if limits and joint.kind is JointKind.PRISMATIC and joint.limits:
        head += " " + _range(joint.limits[0])
    elif limits and joint.kind is not JointKind.PRISMATIC:
        for k in range(joint.kind.dof_count):
            head += " " + _range(joint.limits[k] if k < len(joint.limits) else _FULL_TURN, PI)
    dh = joint.dh
    return [
        head,
        f"{_transform(joint.to_dh)}   {_numbers([dh.alpha, dh.a, dh.d, dh.theta])}   "
        f"{_transform(joint.to_child)}",
    ]


def _moving(multibody: MultiBody) -> list[str]:
    if not multibody.moving:
        return []
    line = MOVING
    body = multibody.bodies[0] if multibody.bodies else None
    if not multibody.is_robot and body is not None and body.base_type in _BASE_WORDS:
        line += " " + _base(body, 0)
    return [line]


def _color_line(
    body: Body, in_force: tuple[float, float, float, float] | None
) -> tuple[list[str], tuple[float, float, float, float] | None]:
    """The ``#VIZMO_COLOR`` line a legacy body needs (if its colour is not in force yet)."""
    if body.color is None or (in_force is not None and body.color[:3] == in_force[:3]):
        return [], in_force
    return [f"{COLOR} {_numbers(body.color[:3])}"], body.color


def _obstacle(multibody: MultiBody, index: int, current: bool) -> list[str]:
    if len(multibody.bodies) != 1 or multibody.joints:
        raise ValueError(
            f"multibody {index}: an obstacle of this format is one body without joints"
        )
    body = multibody.bodies[0]
    lines = [*_moving(multibody), _KIND_WORDS[multibody.kind]]
    if multibody.kind is MultiBodyKind.SURFACE:
        lines.append(_word(multibody.label or "", "the surface label"))
    if not current:
        lines += _color_line(body, None)[0]
    options = _options(body) if current else ""
    lines.append(f"{_word(body.mesh, 'the mesh name')}{options} {_transform(body.transform)}")
    return lines


def _robot(multibody: MultiBody, current: bool) -> list[str]:
    return [*_moving(multibody), "Active", *_active_block(multibody, current)]


def _active_block(multibody: MultiBody, current: bool) -> list[str]:
    """A robot's lines after its ``Active`` keyword."""
    lines = [str(len(multibody.bodies))]
    in_force = None
    for index, body in enumerate(multibody.bodies):
        if not current:
            color, in_force = _color_line(body, in_force)
            lines += color
        lines.append(_robot_body(body, index, options=current))
    if multibody.adjacencies:
        lines += ["Adjacencies", str(len(multibody.adjacencies))]
        lines += [f"{i} {j}" for i, j in multibody.adjacencies]
    lines += ["Connections", str(len(multibody.joints))]
    for joint in multibody.joints:
        lines += _joint(joint, limits=current)
    return lines


def _header(environment: Environment, bracketed: bool) -> list[str]:
    lines = [] if environment.boundary is None else [_boundary(environment.boundary, bracketed)]
    for tag, value in environment.resolutions.items():
        if tag not in RESOLUTION_TAGS:
            raise ValueError(f"unknown resolution tag {tag!r}")
        lines.append(f"{tag} {_numbers([value])}")
    if lines:
        lines.append("")
    return lines


def _boundary_era(environment: Environment, variant: EnvironmentVariant) -> str:
    """Current, 2013 and open-ppl files: a boundary, resolutions, then multibody blocks."""
    current = variant is not EnvironmentVariant.VIZMO_2013
    lines = _header(environment, bracketed=current)
    multibodies = list(enumerate(environment.multibodies))
    if variant is EnvironmentVariant.OPENPPL:
        multibodies = [(i, m) for i, m in multibodies if not m.is_robot]
    lines += [
        "Obstacles" if variant is EnvironmentVariant.OPENPPL else "Multibodies",
        str(len(multibodies)),
    ]
    for index, multibody in multibodies:
        lines.append("")
        lines += (
            _robot(multibody, current)
            if multibody.is_robot
            else _obstacle(multibody, index, current)
        )
    return "\n".join(lines) + "\n"


def _plum_body(body: Body, position: int, robot: bool) -> str:
    name = _word(body.mesh, "the mesh name")
    if robot and body.base_type is not BaseType.FIXED:
        return f"FreeBody {position} {name}"
    return f"FixedBody {position} {name} {_transform(body.transform)}"


def _plum_joint(joint: Joint) -> list[str]:
    if joint.kind is JointKind.SPHERICAL:
        raise ValueError("Plum environments have no spherical joints")
    actuated = "NonActuated" if joint.kind is JointKind.NONACTUATED else "Actuated"
    motion = "Prismatic" if joint.kind is JointKind.PRISMATIC else "Revolute"
    dh = joint.dh
    return [
        f"{joint.parent} {joint.child} {actuated}",
        f"{_transform(joint.to_dh)}   {_numbers([dh.alpha], DEGREE)} {_numbers([dh.a, dh.d])} "
        f"{_numbers([dh.theta], DEGREE)}   {motion}   {_transform(joint.to_child)}",
    ]


def _plum(environment: Environment) -> str:
    lines = [str(len(environment.multibodies))]
    for index, multibody in enumerate(environment.multibodies):
        if multibody.joints and not multibody.is_robot:
            raise ValueError(f"multibody {index}: Plum obstacles have no connections")
        kind = "Active" if multibody.is_robot else "Passive"
        lines += ["", *_moving(multibody), f"MultiBody {kind}", str(len(multibody.bodies))]
        in_force = None
        for position, body in enumerate(multibody.bodies):
            color, in_force = _color_line(body, in_force)
            lines += [*color, _plum_body(body, position, multibody.is_robot)]
        lines += ["Connection", str(len(multibody.joints))]
        for joint in multibody.joints:
            lines += _plum_joint(joint)
    return "\n".join(lines) + "\n"


def dumps(
    environment: Environment, variant: EnvironmentVariant = EnvironmentVariant.CURRENT
) -> str:
    """The text of ``environment`` in ``variant``'s syntax.

    The current era holds the whole model. The others drop what they cannot say:

    - 2013: body options (a colour becomes ``#VIZMO_COLOR r g b``, which stays in force for
      the multibody's next bodies), masses and joint ranges;
    - open-ppl: the robots;
    - Plum: the boundary, resolutions, ranges, options but the colour, masses, labels;
      every free base is volumetric and rotational, Internal and Surface become Passive.
      A spherical joint raises :class:`ValueError`.
    """
    if variant is EnvironmentVariant.PLUM:
        return _plum(environment)
    return _boundary_era(environment, variant)


def dumps_robot(robot: MultiBody) -> str:
    """The ``.robot`` text of a robot (the current era's Active block without ``Active``)."""
    if not robot.is_robot or robot.moving:
        raise ValueError("a .robot file holds one active multibody that is not marked moving")
    return "\n".join(_active_block(robot, current=True)) + "\n"


def write(
    environment: Environment,
    path: str | os.PathLike[str],
    variant: EnvironmentVariant = EnvironmentVariant.CURRENT,
) -> None:
    write_text_atomic(path, dumps(environment, variant))


def mesh_names(environment: Environment) -> Sequence[str]:
    """Each distinct mesh name the bodies use, in file order."""
    return list(dict.fromkeys(b.mesh for m in environment.multibodies for b in m.bodies))
