"""The ``.env`` reader and writer: every era, round trips, and errors at the right line."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tests.samples_env import ENV_SAMPLES, write_samples
from vizmo.errors import FormatError
from vizmo.formats import env
from vizmo.formats.numbers import DEGREE
from vizmo.model import (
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
    Recenter,
    Transform,
    dof_layout,
)

PI = math.pi
CURRENT = EnvironmentVariant.CURRENT


@pytest.fixture(scope="module")
def samples(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("env-samples")
    write_samples(folder)
    return folder


def error_of(text: str) -> FormatError:
    with pytest.raises(FormatError) as caught:
        env.loads(text, file="test.env")
    assert caught.value.file == "test.env"
    return caught.value


# ----------------------------------------------------------------------------- the eras


def test_narrow_environment(samples: Path) -> None:
    environment = env.read(samples / "narrow.env")
    assert environment.variant is CURRENT
    assert environment.folder == str(samples)
    assert environment.boundary == Boundary(shape=BoundaryShape.BOX, ranges=[(-10, 10)] * 3)
    assert environment.resolutions == {"PositionRes": 0.05, "Orientation": 0.05}
    robot, top, bottom = environment.multibodies
    assert robot.bodies == [
        Body(
            mesh="cube.g",
            color=(1, 0, 0, 1),
            base_type=BaseType.VOLUMETRIC,
            base_motion=BaseMotion.ROTATIONAL,
        )
    ]
    assert dof_layout(robot, environment.boundary).names == ["x", "y", "z", "rx", "ry", "rz"]
    assert [m.kind for m in (top, bottom)] == [MultiBodyKind.PASSIVE] * 2
    assert top.bodies[0].transform == Transform(position=(0, 2, 0))
    assert bottom.bodies[0].transform == Transform(position=(0, -2, 0))
    assert bottom.bodies[0].color == (0.5, 0.5, 0.5, 1)
    assert sorted(environment.meshes) == ["cube.g", "plate.g"]
    assert environment.meshes["cube.g"].faces.shape == (12, 3)


def test_three_link_arm_on_a_free_base(samples: Path) -> None:
    environment = env.read(samples / "arm.env")
    assert environment.boundary == Boundary(shape=BoundaryShape.SPHERE, center=[0, 0, 0], radius=20)
    arm, floor, moving = environment.multibodies
    base, first, second, third = arm.bodies
    assert (base.base_type, base.base_motion) == (BaseType.VOLUMETRIC, BaseMotion.ROTATIONAL)
    assert base.recenter is Recenter.NONE and base.color == (0.2, 0.4, 1, 1)
    assert (first.texture, first.color, first.base_type) == ("wood.png", (0, 1, 0, 1), "joint")
    assert (second.recenter, second.mass, second.color) == (Recenter.SURFACE, 2.5, None)
    assert third.recenter is Recenter.COM
    assert arm.adjacencies == [(0, 2)]
    revolute, spherical, fixed = arm.joints
    assert revolute == Joint(
        parent=0,
        child=1,
        kind=JointKind.REVOLUTE,
        limits=[(-0.5 * PI, 0.5 * PI)],
        to_dh=Transform(position=(1, 0, 0)),
        to_child=Transform(position=(1, 0, 0)),
    )
    assert spherical.kind is JointKind.SPHERICAL
    assert spherical.limits == [(-PI, PI), (-0.25 * PI, 0.25 * PI)]
    assert spherical.to_dh.rotation == (0, 0, 90 * DEGREE)
    assert spherical.dh == DHParams(alpha=PI / 2)
    assert (fixed.kind, fixed.dh.theta, fixed.limits) == (JointKind.NONACTUATED, 0.5, [])
    assert dof_layout(arm).size == 6 + 1 + 2
    assert (floor.kind, floor.label) == (MultiBodyKind.SURFACE, "floor")
    assert moving.moving and moving.kind is MultiBodyKind.PASSIVE
    assert moving.bodies[0].base_type is BaseType.VOLUMETRIC
    assert moving.bodies[0].base_motion is BaseMotion.TRANSLATIONAL
    assert moving.bodies[0].transform.rotation == (0, 45 * DEGREE, 0)
    assert dof_layout(moving).names == ["x", "y", "z"]


def test_2d_maze(samples: Path) -> None:
    environment = env.read(samples / "maze.env")
    assert environment.boundary is not None and environment.boundary.dimension == 2
    robot, *walls = environment.multibodies
    assert dof_layout(robot, environment.boundary).names == ["x", "y", "rz"]
    assert dof_layout(robot, environment.boundary).lower == [-10, -10, -PI]
    assert len(walls) == 4 and all(not w.has_dofs for w in walls)
    assert walls[2].bodies[0].transform.rotation == (90 * DEGREE, 0, 90 * DEGREE)


def test_2013_era(samples: Path) -> None:
    environment = env.read(samples / "vizmo2013.env")
    assert environment.variant is EnvironmentVariant.VIZMO_2013
    assert environment.boundary == Boundary(
        shape=BoundaryShape.BOX, ranges=[(-8, 7), (-16.5, 16.5), (-9, 11)]
    )
    robot, wall = environment.multibodies
    assert [b.color for b in robot.bodies] == [(0, 1, 0.34, 1)] * 2
    assert robot.joints[0].limits == [(-PI, PI)]
    assert wall.bodies[0].color == (0.5, 0.5, 0.5, 1)
    planar = env.loads("Boundary Box -1:1 -2:2 Multibodies 0")
    assert planar.boundary is not None and planar.boundary.ranges == [(-1, 1), (-2, 2)]
    sphere = env.loads("Boundary Sphere 1 2 3 4 Multibodies 0")
    assert sphere.boundary == Boundary(shape=BoundaryShape.SPHERE, center=[1, 2, 3], radius=4)
    assert sphere.variant is EnvironmentVariant.VIZMO_2013


def test_plum_era(samples: Path) -> None:
    environment = env.read(samples / "plum.env")
    assert environment.variant is EnvironmentVariant.PLUM
    assert environment.boundary is None
    robot, *plates = environment.multibodies
    assert [b.base_type for b in robot.bodies] == [BaseType.VOLUMETRIC, BaseType.JOINT]
    assert robot.bodies[0].transform == Transform()
    assert robot.bodies[1].color == (0, 1, 0.34, 1)
    (joint,) = robot.joints
    assert joint.kind is JointKind.REVOLUTE and joint.limits == [(-PI, PI)]
    assert joint.dh == DHParams(alpha=90 * DEGREE, a=0.2, d=0, theta=30 * DEGREE)
    assert joint.to_dh == Transform(position=(0.2, 0, 0), rotation=(-90 * DEGREE, 0, 0))
    assert [p.bodies[0].transform.position for p in plates] == [(0, -3, 0), (0, 3, 0)]
    assert all(p.kind is MultiBodyKind.PASSIVE for p in plates)


def test_plum_free_bodies_without_connections_are_bases() -> None:
    text = "1 MultiBody Active 2 FreeBody 0 a.g FreeBody 1 b.g Connection 0"
    (robot,) = env.loads(text).multibodies
    assert robot.base_indices == [0, 1]
    assert dof_layout(robot).size == 12


def test_plum_prismatic_and_nonactuated() -> None:
    text = """1 MultiBody Active 3 FreeBody 0 a.g FreeBody 1 b.g FixedBody 2 c.g 1 0 0 0 0 0
    Connection 2
    2 0 Actuated 0 0 0 0 0 0  0 0 1 0 Prismatic 0 0 0 0 0 0
    0 1 NonActuated 0 0 0 0 0 0  0 0 0 45 Revolute 0 0 0 0 0 0"""
    (robot,) = env.loads(text).multibodies
    assert [b.base_type for b in robot.bodies] == ["joint", "joint", "fixed"]
    assert robot.bodies[2].transform.position == (1, 0, 0)
    assert [(j.kind, j.limits) for j in robot.joints] == [
        (JointKind.PRISMATIC, []),
        (JointKind.NONACTUATED, []),
    ]
    assert robot.joints[1].dh.theta == 45 * DEGREE


def test_openppl_obstacles(samples: Path) -> None:
    environment = env.read(samples / "openppl.env")
    assert environment.variant is EnvironmentVariant.OPENPPL
    assert not environment.robots and len(environment.obstacles) == 2
    text = env.dumps(environment, EnvironmentVariant.OPENPPL)
    assert "\nObstacles\n2\n" in text
    assert env.loads(text) == environment
    untyped = env.loads("Boundary Box [0:1 ; 0:1 ; 0:1] Obstacles 1 a.g 0 0 0 0 0 0")
    assert untyped.multibodies[0].kind is MultiBodyKind.PASSIVE


def test_nonholonomic_robot_reads_as_active() -> None:
    text = """Boundary Box2D [-1:1 ; -1:1] Multibodies 2
    NonHolonomic 1 car.g Planar Rotational Connections 0
    VelocityBounds -1:1 0.5
    Controls 2
    Force 1 0 0
    Force 0 1 0
    Passive wall.g 0 0 0 0 0 0"""
    car, wall = env.loads(text).multibodies
    assert car.is_robot and car.bodies[0].base_type is BaseType.PLANAR
    assert wall.bodies[0].mesh == "wall.g"


# ----------------------------------------------------------------------------- leniency


def test_brackets_and_colons_may_touch_or_stand_apart() -> None:
    spaced = env.loads("Boundary Box [ -1 : 1 ; -2 : 2 ; -3 : 3 ] Multibodies 0")
    touching = env.loads("Boundary Box[-1:1;-2:2;-3:3] Multibodies 0")
    assert spaced == touching
    sphere = env.loads("Boundary Sphere2D [1 2;3] Multibodies 0")
    assert sphere.boundary == Boundary(shape=BoundaryShape.SPHERE, center=[1, 2], radius=3)


def test_keywords_are_case_insensitive_and_lines_meaningless() -> None:
    text = "boundary BOX2D [0:1 ; 0:1] MULTIBODIES 1 active 1 r.g PLANAR translational connection 0"
    (robot,) = env.loads(text).multibodies
    assert robot.bodies[0].base_motion is BaseMotion.TRANSLATIONAL


def test_files_of_the_lossy_pmpl_writer_read() -> None:
    text = """Boundary Box [0:1 ; 0:1 ; 0:1] Multibodies 1
    Active 3 a.g Volumetric Rotational b.g Joint c.g Joint
    Connections 2
    0 1 Unknown Joint Type  0 0 0 0 0 0  0 0 0 0  0 0 0 0 0 0
    1 2 Spherical -0.5:0.5  0 0 0 0 0 0  0 0 0 0  0 0 0 0 0 0
    Adjacencies 1 0 2"""
    (robot,) = env.loads(text).multibodies
    assert robot.joints[0].kind is JointKind.NONACTUATED
    assert robot.joints[1].limits == [(-0.5 * PI, 0.5 * PI), (-PI, PI)]
    assert robot.adjacencies == [(0, 2)]


def test_colour_options_with_three_components_or_commas() -> None:
    text = "Multibodies 2 Passive a.g -c(1,0,0) 0 0 0 0 0 0 Passive b.g -c( 0 0 1 0.5 ) 0 0 0 0 0 0"
    first, second = env.loads(text).multibodies
    assert first.bodies[0].color == (1, 0, 0, 1)
    assert second.bodies[0].color == (0, 0, 1, 0.5)


# ----------------------------------------------------------------------------- writing


@pytest.mark.parametrize("name", sorted(ENV_SAMPLES))
def test_sample_round_trips(name: str) -> None:
    first = env.loads(ENV_SAMPLES[name])
    text = env.dumps(first)
    second = env.loads(text)
    assert second == first
    assert env.dumps(second) == text


@pytest.mark.parametrize(
    ("name", "variant"),
    [
        (name, variant)
        for name in sorted(ENV_SAMPLES)
        for variant in EnvironmentVariant
        if (name, variant) != ("arm.env", EnvironmentVariant.PLUM)  # spherical: refused below
    ],
)
def test_every_variant_writes_a_file_it_reads_back(name: str, variant: EnvironmentVariant) -> None:
    text = env.dumps(env.loads(ENV_SAMPLES[name]), variant)
    again = env.loads(text)
    assert env.dumps(again, variant) == text


def test_current_writer_is_complete(samples: Path) -> None:
    text = env.dumps(env.read(samples / "arm.env", load_geometry=False))
    assert "cube.g -c(0.2 0.4 1 1) -a(None) Volumetric Rotational" in text
    assert "link.obj -c(0 1 0 1) -t(wood.png) Joint" in text
    assert "link.obj -a(Surface) 2.5 Joint" in text
    assert "1 2 Spherical -1:1 -0.25:0.25" in text
    assert "2 3 NonActuated\n" in text
    assert "Boundary Sphere [0 0 0 ; 20]" in text
    assert "#VIZMO_MOVING Volumetric Translational\nPassive\ncube.g 5 5 5 0 45 0" in text


def test_legacy_writers() -> None:
    environment = env.loads(ENV_SAMPLES["vizmo2013.env"])
    text = env.dumps(environment, EnvironmentVariant.VIZMO_2013)
    assert text.startswith("Boundary Box -8:7 -16.5:16.5 -9:11\n")
    assert text.count("#VIZMO_COLOR 0 1 0.34\n") == 1
    plum = env.dumps(environment, EnvironmentVariant.PLUM)
    assert plum.startswith("2\n")
    assert "FreeBody 0 cube.g\n" in plum and "0 1 Actuated\n" in plum
    assert "FixedBody 0 plate.g 0 -3 0 0 0 0" in plum
    with pytest.raises(ValueError, match="spherical"):
        env.dumps(env.loads(ENV_SAMPLES["arm.env"]), EnvironmentVariant.PLUM)


def test_writer_refuses_what_no_file_can_hold() -> None:
    obstacle = MultiBody(kind=MultiBodyKind.PASSIVE, bodies=[Body(mesh="a b.g")])
    with pytest.raises(ValueError, match="one word"):
        env.dumps(Environment(multibodies=[obstacle]))
    two = MultiBody(kind=MultiBodyKind.PASSIVE, bodies=[Body(mesh="a.g"), Body(mesh="b.g")])
    with pytest.raises(ValueError, match="one body"):
        env.dumps(Environment(multibodies=[two]))
    loose = MultiBody(kind=MultiBodyKind.ACTIVE, bodies=[Body(mesh="a.g")])
    with pytest.raises(ValueError, match="no base type"):
        env.dumps(Environment(multibodies=[loose]))


def test_write_is_atomic_and_read_sets_variant_and_folder(tmp_path: Path) -> None:
    environment = env.loads(ENV_SAMPLES["plum.env"])
    env.write(environment, tmp_path / "out.env", EnvironmentVariant.PLUM)
    again = env.read(tmp_path / "out.env", load_geometry=False)
    assert again.variant is EnvironmentVariant.PLUM and again.folder == str(tmp_path)
    assert again == environment
    assert [p.name for p in tmp_path.iterdir()] == ["out.env"]


# ----------------------------------------------------------------------------- errors


def test_box_needs_exactly_three_ranges() -> None:
    error = error_of("# header\nBoundary Box [-1:1 ; -1:1]\nMultibodies 0")
    assert error.line == 2 and "Box2D" in str(error)


def test_bad_number_names_line_and_column() -> None:
    error = error_of("Multibodies 1\nPassive\nplate.g 0 x 0 0 0 0\n")
    assert (error.line, error.column, error.found) == (3, 11, "x")
    assert str(error).startswith("test.env:3:11: bad number")


@pytest.mark.parametrize("bad", ["nan", "inf", "1e999", "0x10", "1_0"])
def test_numbers_must_be_finite_decimals(bad: str) -> None:
    assert error_of(f"Multibodies 1 Passive a.g {bad} 0 0 0 0 0").found == bad


ROBOT = """Multibodies 1
Active 2 a.g Volumetric Rotational b.g Joint
{section}
"""


@pytest.mark.parametrize(
    ("section", "message"),
    [
        ("Connections 1\n0 5 Revolute -1:1 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0", "out of range"),
        ("Adjacencies 1\n0 2\nConnections 0", "out of range"),
        ("Connections 1\n1 1 Revolute -1:1 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0", "itself"),
        ("Connections 0", "no connection moves"),
        ("Connections 1\n0 1 Revolute 1:-1 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0", "minimum"),
    ],
)
def test_bad_connections(section: str, message: str) -> None:
    error = error_of(ROBOT.format(section=section))
    assert message in str(error)
    assert error.line == (2 if message == "no connection moves" else 4)


def test_connections_forming_a_loop() -> None:
    text = """Multibodies 1 Active 3 a.g Volumetric Rotational b.g Joint c.g Joint
    Connections 2
    1 2 Revolute -1:1 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0
    2 1 Revolute -1:1 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0"""
    assert "loop" in str(error_of(text))


def test_truncated_file_names_its_last_line() -> None:
    error = error_of("Multibodies 1\nPassive\nplate.g 0 0 0")
    assert (error.line, error.found) == (3, "end of file")


def test_huge_counts_are_refused_before_anything_is_allocated() -> None:
    assert "file ends before" in str(error_of("Multibodies 99999999999 Passive a.g 0 0 0 0 0 0"))
    assert "file ends before" in str(error_of("Multibodies 1 Active 2147483648 a.g Joint"))
    assert "out of range" in str(error_of("Multibodies 1 Active 99999999999999999999999 a.g"))


def test_unknown_tags_and_trailing_tokens() -> None:
    assert error_of("Boundary Box [0:1;0:1;0:1] Speed 3 Multibodies 0").found == "Speed"
    assert "too small" in str(error_of("Multibodies 0 Passive a.g 0 0 0 0 0 0"))
    assert error_of("").found == "end of file"
    assert "directive" in str(error_of("Multibodies 1 Passive #VIZMO_MOVING a.g 0 0 0 0 0 0"))


def test_missing_mesh_names_the_environment_line(tmp_path: Path) -> None:
    (tmp_path / "scene.env").write_text(
        "Multibodies 2\n\nPassive\nhere.g 0 0 0 0 0 0\nPassive\nmissing.g 0 0 0 0 0 0\n"
    )
    (tmp_path / "here.g").write_text("0 0 0 0\n")
    with pytest.raises(FormatError) as caught:
        env.read(tmp_path / "scene.env")
    assert (caught.value.file, caught.value.line) == (str(tmp_path / "scene.env"), 6)
    assert "missing.g" in str(caught.value) and "no such file" in str(caught.value)


def test_bad_mesh_names_the_environment_line_and_its_own(tmp_path: Path) -> None:
    (tmp_path / "bad.g").write_text("1 3 1 3\n1 1\n0 0 0\n1 0 zero\n0 1 0\n1 2 -3\n")
    environment = env.loads(
        "Multibodies 1\nPassive\nbad.g 0 0 0 0 0 0", file="x.env", folder=str(tmp_path)
    )
    with pytest.raises(FormatError) as caught:
        env.load_geometry(environment)
    assert (caught.value.file, caught.value.line) == ("x.env", 3)
    assert "bad.g:4: bad number" in str(caught.value)


# ----------------------------------------------------------------------------- properties

names = st.from_regex(r"[a-z][a-z0-9_]{0,6}\.(g|obj)", fullmatch=True)
coordinates = st.floats(-1e6, 1e6, allow_nan=False)
angles = st.floats(-10.0, 10.0, allow_nan=False)
units = st.floats(0.0, 1.0)
vectors = st.tuples(coordinates, coordinates, coordinates)


def ranges(values: st.SearchStrategy[float]) -> st.SearchStrategy[tuple[float, float]]:
    return st.tuples(values, values).map(lambda r: (min(r), max(r)))


transforms = st.builds(Transform, position=vectors, rotation=st.tuples(angles, angles, angles))
looks = st.fixed_dictionaries(
    {
        "color": st.none() | st.tuples(units, units, units, units),
        "texture": st.none() | names,
        "recenter": st.sampled_from(Recenter),
    }
)


@st.composite
def robots(draw: st.DrawFn, kinds: tuple[JointKind, ...] = tuple(JointKind)) -> MultiBody:
    count = draw(st.integers(1, 5))
    bodies, joints = [], []
    for index in range(count):
        base = BaseType.JOINT
        if index == 0 or draw(st.integers(0, 4)) == 0:
            base = draw(st.sampled_from([BaseType.PLANAR, BaseType.VOLUMETRIC, BaseType.FIXED]))
        bodies.append(
            Body(
                mesh=draw(names),
                mass=draw(st.none() | st.floats(0, 100)),
                base_type=base,
                base_motion=draw(st.sampled_from(BaseMotion))
                if base in (BaseType.PLANAR, BaseType.VOLUMETRIC)
                else None,
                transform=draw(transforms) if base is BaseType.FIXED else Transform(),
                **draw(looks),
            )
        )
        if base is BaseType.JOINT:
            kind = draw(st.sampled_from(kinds))
            limits = {
                JointKind.REVOLUTE: st.lists(ranges(angles), min_size=1, max_size=1),
                JointKind.SPHERICAL: st.lists(ranges(angles), min_size=2, max_size=2),
                JointKind.PRISMATIC: st.lists(ranges(coordinates), max_size=1),
                JointKind.NONACTUATED: st.just([]),
            }[kind]
            joints.append(
                Joint(
                    parent=draw(st.integers(0, index - 1)),
                    child=index,
                    kind=kind,
                    limits=draw(limits),
                    to_dh=draw(transforms),
                    dh=draw(
                        st.builds(
                            DHParams, alpha=angles, a=coordinates, d=coordinates, theta=angles
                        )
                    ),
                    to_child=draw(transforms),
                )
            )
    pairs = st.tuples(st.integers(0, count - 1), st.integers(0, count - 1))
    return MultiBody(
        kind=MultiBodyKind.ACTIVE,
        bodies=bodies,
        joints=joints,
        adjacencies=draw(st.lists(pairs, max_size=3)),
        moving=draw(st.booleans()),
    )


@st.composite
def obstacles(draw: st.DrawFn) -> MultiBody:
    kind = draw(
        st.sampled_from([MultiBodyKind.PASSIVE, MultiBodyKind.INTERNAL, MultiBodyKind.SURFACE])
    )
    moving = draw(st.booleans())
    base = draw(st.none() | st.sampled_from([BaseType.PLANAR, BaseType.VOLUMETRIC]))
    body = Body(mesh=draw(names), transform=draw(transforms), **draw(looks))
    if moving and base is not None:
        body.base_type, body.base_motion = base, draw(st.sampled_from(BaseMotion))
    label = draw(st.from_regex(r"[a-z]{1,8}", fullmatch=True)) if kind == "surface" else None
    return MultiBody(kind=kind, bodies=[body], label=label, moving=moving)


boundaries = st.one_of(
    st.none(),
    st.builds(
        Boundary,
        shape=st.just(BoundaryShape.BOX),
        ranges=st.lists(ranges(coordinates), min_size=2, max_size=3),
    ),
    st.builds(
        Boundary,
        shape=st.just(BoundaryShape.SPHERE),
        center=st.lists(coordinates, min_size=2, max_size=3),
        radius=st.floats(0, 1e6),
    ),
)


@st.composite
def environments(draw: st.DrawFn, kinds: tuple[JointKind, ...] = tuple(JointKind)) -> Environment:
    return Environment(
        boundary=draw(boundaries),
        resolutions=draw(st.dictionaries(st.sampled_from(env.RESOLUTION_TAGS), units)),
        multibodies=draw(st.lists(robots(kinds) | obstacles(), max_size=4)),
    )


def close(a: Any, b: Any) -> bool:
    """Equal structure, floats equal to within rounding of a unit conversion."""
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(close(a[k], b[k]) for k in a)
    if isinstance(a, list | tuple):
        return len(a) == len(b) and all(close(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, float):
        return math.isclose(a, b, rel_tol=1e-12, abs_tol=1e-300)
    return bool(a == b)


PROPERTY = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@PROPERTY
@given(environments())
def test_current_round_trip(environment: Environment) -> None:
    text = env.dumps(environment)
    first = env.loads(text)
    assert close(first.model_dump(), environment.model_dump())
    assert env.dumps(first) == text
    assert env.loads(env.dumps(first)) == first


LEGACY_KINDS = (JointKind.REVOLUTE, JointKind.PRISMATIC, JointKind.NONACTUATED)


@PROPERTY
@given(environments(LEGACY_KINDS), st.sampled_from(list(EnvironmentVariant)))
def test_every_variant_is_a_fixed_point_after_one_write(
    environment: Environment, variant: EnvironmentVariant
) -> None:
    text = env.dumps(environment, variant)
    assert env.dumps(env.loads(text), variant) == text


VOCABULARY = [
    "Boundary", "Box", "Box2D", "Sphere", "Sphere2D", "[", "]", ";", ":", "-1:1", "0", "1",
    "2", "-3.5", "Multibodies", "Obstacles", "Active", "Passive", "Internal", "Surface",
    "NonHolonomic", "MultiBody", "FreeBody", "FixedBody", "Connection", "Connections",
    "Adjacencies", "Revolute", "Spherical", "Prismatic", "NonActuated", "Actuated", "Planar",
    "Volumetric", "Fixed", "Joint", "Translational", "Rotational", "a.g", "-c(1", "0)", "-a(",
    "None)", "#VIZMO_COLOR", "#VIZMO_MOVING", "PositionRes", "\n", "VelocityBounds", "Controls",
    "Unknown", "Type", "99999999999999999999",
]  # fmt: skip


@settings(max_examples=600, deadline=None)
@given(st.lists(st.sampled_from(VOCABULARY), max_size=60))
def test_token_soup_raises_only_format_errors(words: list[str]) -> None:
    try:
        environment = env.loads(" ".join(words), file="soup.env")
    except FormatError as error:
        assert error.file == "soup.env"
        return
    assert env.loads(env.dumps(environment)) == environment


def test_extreme_values_survive_unit_conversions() -> None:
    robot = MultiBody(
        kind=MultiBodyKind.ACTIVE,
        bodies=[
            Body(
                mesh="a.g",
                base_type=BaseType.FIXED,
                transform=Transform(position=(1e300, 5e-324, 0), rotation=(1e5, -1e-300, 3)),
            )
        ],
    )
    environment = Environment(multibodies=[robot])
    first = env.loads(env.dumps(environment))
    assert env.dumps(first) == env.dumps(environment)
    assert first.multibodies[0].bodies[0].transform.position == (1e300, 5e-324, 0)
    rotation = np.array(first.multibodies[0].bodies[0].transform.rotation)
    assert np.allclose(rotation, [1e5, -1e-300, 3], rtol=1e-15, atol=0)


CLOSED_CHAIN = """Boundary Box [-5:5 ; -5:5 ; -5:5]
Multibodies 1
Active 3
a.g Volumetric Rotational
b.g Joint
c.g Joint
Connections 4
0 1 Revolute -1:1  0 0 0 0 0 0  0 1 0 0  0 0 0 0 0 0
1 2 Revolute -1:1  0 0 0 0 0 0  0 1 0 0  0 0 0 0 0 0
2 0 Revolute -1:1  0 0 0 0 0 0  0 1 0 0  0 0 0 0 0 0
0 2 Revolute -1:1  0 0 0 0 0 0  0 1 0 0  0 0 0 0 0 0
"""

PLUM_RING = """1
MultiBody Active
3
FreeBody 0 a.g 0 0 0 0 0 0
FreeBody 1 a.g
FreeBody 2 a.g
Connection
3
0 1 Actuated  0.1 0 0 0 0 0  0 0.2 0 0  Revolute  -0.1 0 0 0 0 0
1 2 Actuated  0.1 0 0 0 0 0  0 0.2 0 0  Revolute  -0.1 0 0 0 0 0
2 0 Actuated  0.1 0 0 0 0 0  0 0.2 0 0  Revolute  -0.1 0 0 0 0 0
"""


def test_closed_chains_read_with_the_first_connection_as_the_tree() -> None:
    from vizmo.kinematics import body_transforms

    robot = env.loads(CLOSED_CHAIN).robots[0]
    assert [(j.parent, j.child) for j in robot.joints] == [(0, 1), (1, 2), (2, 0), (0, 2)]
    layout = dof_layout(robot)
    assert layout.size == 6 + 4
    transforms = body_transforms(robot, np.zeros((1, layout.size)))
    # Tree: 0 -> 1 -> 2, each a = 1 along x; the closing connections do not move a body.
    assert transforms[0, :, 0, 3].tolist() == [0.0, 1.0, 2.0]
    assert env.loads(env.dumps(env.loads(CLOSED_CHAIN))) == env.loads(CLOSED_CHAIN)


def test_plum_ring_takes_its_first_free_body_as_the_base() -> None:
    robot = env.loads(PLUM_RING).robots[0]
    assert robot.bodies[0].base_type is BaseType.VOLUMETRIC
    assert [b.base_type for b in robot.bodies[1:]] == [BaseType.JOINT, BaseType.JOINT]
    assert len(robot.joints) == 3
