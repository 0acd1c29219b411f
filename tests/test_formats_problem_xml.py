"""XML problem files (open-ppl and Vizmo layouts), ``.robot`` files, round trips, errors."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings

from tests.mutations import mutated
from tests.samples_env import LINK_OBJ, THESIS_CUBE, TWO_LINK_URDF
from tests.samples_xml import OBSTACLES_ENV, write_samples
from vizmo.errors import FormatError
from vizmo.formats import problem_xml
from vizmo.model import (
    BaseMotion,
    BaseType,
    JointKind,
    MultiBodyKind,
    Recenter,
    Solver,
    XmlStyle,
    dof_layout,
)

PI = math.pi


@pytest.fixture
def samples(tmp_path: Path) -> Path:
    write_samples(tmp_path)
    return tmp_path


def problem_file(folder: Path, inputs: str, name: str = "p.xml") -> Path:
    """An open-ppl problem over the sample obstacles with ``inputs`` in its <Problem>."""
    (folder / "obstacles.env").write_text(OBSTACLES_ENV)
    path = folder / name
    path.write_text(
        "<MotionPlanning>\n<Problem>\n"
        '<Environment filename="obstacles.env"/>\n' + inputs + "</Problem>\n</MotionPlanning>\n"
    )
    return path


def test_openppl_problem(samples: Path) -> None:
    problem = problem_xml.read(samples / "openppl.xml")
    assert problem.style is XmlStyle.OPENPPL
    environment = problem.environment
    assert [m.label for m in environment.robots] == ["arm", "box", "snake"]
    assert [m.kind for m in environment.multibodies[3:]] == [MultiBodyKind.PASSIVE] * 2
    arm, box, snake = environment.robots
    assert [b.mesh for b in arm.bodies] == ["robots/cube.g", "robots/link.obj"]
    assert arm.joints[0].limits == [(-0.5 * PI, 0.5 * PI)]
    assert box.bodies[0].base_type is BaseType.VOLUMETRIC
    assert box.bodies[0].base_motion is BaseMotion.TRANSLATIONAL
    assert box.bodies[0].recenter is Recenter.COM
    base, link = snake.bodies
    assert (base.color, base.recenter, link.recenter, link.mass) == (
        (1, 0, 0, 1),
        Recenter.COM,
        Recenter.NONE,
        2.0,
    )
    joint = snake.joints[0]
    assert joint.kind is JointKind.SPHERICAL
    assert joint.limits == [(-PI, PI), (-0.5 * PI, 0.5 * PI)]
    assert joint.to_dh.rotation[2] == pytest.approx(PI / 2)
    assert dof_layout(snake).names == ["x", "y", "rz", "j0.theta", "j0.alpha"]
    assert sorted(environment.meshes) == [
        "cube.g",
        "link.obj",
        "plate.g",
        "robots/cube.g",
        "robots/link.obj",
    ]
    first, second = problem.queries.queries  # the task with a <Random/> start is skipped
    assert first.waypoints[1].tolist() == [[0, -5, 0], [0, 5, 0], [5, 5, 0]]
    np.testing.assert_array_equal(second.waypoints[0][1], [1, 1, 0.5 * PI, -0.25 * PI])
    assert problem.solvers == [
        Solver(strategy="PRM", seed=12345678, base_filename="example", extra={"vizmoDebug": "true"})
    ]


def test_vizmo_problem(samples: Path) -> None:
    problem = problem_xml.read(samples / "vizmo.xml")
    assert problem.style is XmlStyle.VIZMO
    assert len(problem.environment.robots) == 1
    assert problem.environment.robots[0].label is None
    (query,) = problem.queries.queries
    np.testing.assert_array_equal(query.waypoints[0], [[-5, -5, 0], [5, 5, 0.5 * PI]])
    assert [s.strategy for s in problem.solvers] == ["BasicPRM", "RRT"]
    assert problem.solvers[0].seed == 7


def test_read_robot(samples: Path) -> None:
    robot = problem_xml.read_robot(samples / "robots" / "arm.robot")
    assert robot.is_robot and len(robot.bodies) == 2
    assert robot.bodies[0].base_type is BaseType.PLANAR
    environment = problem_xml.read_robot_environment(samples / "robots" / "arm.robot")
    assert sorted(environment.meshes) == ["cube.g", "link.obj"]


@pytest.mark.parametrize("name", ["openppl.xml", "vizmo.xml"])
def test_round_trip(samples: Path, name: str) -> None:
    problem = problem_xml.read(samples / name)
    target = samples / f"again-{name}"
    problem_xml.write(problem, target)
    again = problem_xml.read(target)
    assert again == problem
    assert again.style is problem.style
    problem_xml.write(again, target)
    assert target.read_text() == problem_xml.dumps(problem, target.stem)


def test_openppl_writes_tasks_and_robot_files(samples: Path) -> None:
    problem = problem_xml.read(samples / "openppl.xml")
    files = problem_xml.dump_files(problem, "out")
    assert sorted(files) == ["out-0.robot", "out-1.robot", "out-2.robot", "out.env"]
    text = problem_xml.dumps(problem, "out")
    assert text.count("<Task ") == 2 and "<Query" not in text
    assert "<Library>" in text and 'label="snake" filename="out-2.robot"' in text


def test_mesh_robot_defaults_to_a_volumetric_rotational_body(tmp_path: Path) -> None:
    (tmp_path / "cube.g").write_text(THESIS_CUBE)
    path = problem_file(tmp_path, '<Robot label="r" filename="cube.g"/>\n')
    problem = problem_xml.read(path, load_geometry=False)
    (robot,) = problem.environment.robots
    assert robot.label == "r"
    assert (robot.bodies[0].base_type, robot.bodies[0].base_motion) == (
        BaseType.VOLUMETRIC,
        BaseMotion.ROTATIONAL,
    )


def test_urdf_robot(tmp_path: Path) -> None:
    (tmp_path / "two_link.urdf").write_text(TWO_LINK_URDF)
    (tmp_path / "link.obj").write_text(LINK_OBJ)
    (tmp_path / "plate.g").write_text(THESIS_CUBE)
    robot_line = '<Robot label="arm">\n<MultiBody type="active" filename="two_link.urdf"'
    path = problem_file(
        tmp_path, robot_line + ' baseType="planar" baseMovement="translational"/>\n</Robot>\n'
    )
    problem = problem_xml.read(path)
    (robot,) = problem.environment.robots
    assert robot.label == "arm" and len(robot.bodies) == 3
    assert robot.bodies[0].base_type is BaseType.PLANAR
    assert robot.bodies[0].base_motion is BaseMotion.TRANSLATIONAL
    assert "two_link.urdf#base" in problem.environment.meshes
    with pytest.raises(ValueError, match="not a mesh file"):
        problem_xml.dump_files(problem, "out")


def test_task_query_names_its_robot(tmp_path: Path) -> None:
    (tmp_path / "cube.g").write_text(THESIS_CUBE)
    task = (
        '<Task label="q"><StartConstraints><CSpaceConstraint point="0 0 0 0 0 0"/>'
        '</StartConstraints><GoalConstraints><CSpaceConstraint point="1 2 3 0.5 0 -1"/>'
        "</GoalConstraints></Task>\n"
    )
    path = problem_file(tmp_path, '<Robot label="r" filename="cube.g"/>\n' + task)
    (query,) = problem_xml.read(path, load_geometry=False).queries.queries
    np.testing.assert_array_equal(query.waypoints[0][1], [1, 2, 3, 0.5 * PI, 0, -PI])


ROBOT = '<Robot label="r" filename="cube.g"/>\n'
START = '<StartConstraints><CSpaceConstraint point="0 0 0 0 0 0"/></StartConstraints>'


@pytest.mark.parametrize(
    ("inputs", "line", "message"),
    [
        ('<Robot filename="cube.g"/>\n', 4, "without label"),
        ('<Robot label="r" filename="missing.g"/>\n', 4, "no such file"),
        (ROBOT + ROBOT, 5, "two robots with one label"),
        ('<Robot label="r"/>\n', 4, "a robot without a body"),
        ('<Robot label="r" filename="cube.g" baseType="round"/>\n', 4, "bad baseType"),
        (
            ROBOT + '<Task robot="nobody">' + START + "</Task>\n",
            5,
            "no robot has this label",
        ),
        (
            ROBOT + '<Task robot="r">' + START + "<GoalConstraints>\n"
            '<CSpaceConstraint point="1 2 x 0 0 0"/></GoalConstraints></Task>\n',
            6,
            "bad number in point",
        ),
        (
            ROBOT + '<Task robot="r">' + START + "<GoalConstraints>\n"
            '<CSpaceConstraint point="1 2"/></GoalConstraints></Task>\n',
            6,
            "wrong number of values in point",
        ),
        (
            '<Robot label="r">\n<MultiBody type="active">\n'
            '<Base type="planar" movement="rotational" filename="cube.g"/>\n'
            '<Link type="joint" filename="cube.g">\n'
            '<Connection parentIndex="0" childIndex="1" joint="revolute" range="1:-1"'
            ' transformParentToDH="0 0 0 0 0 0" initialDHParams="0 0 0 0"'
            ' transformDHToChild="0 0 0 0 0 0"/>\n</Link></MultiBody></Robot>\n',
            8,
            "bad range",
        ),
        (
            '<Robot label="r">\n<MultiBody type="active">\n'
            '<Link type="joint" filename="cube.g"/>\n</MultiBody></Robot>\n',
            5,
            "a multibody with 0 bases",
        ),
        ('<Robot label="r">\n<MultiBody type="passive"/>\n</Robot>\n', 5, "is active"),
        ("<Robot label='r' <oops/>\n", 4, "bad XML"),
    ],
)
def test_errors_name_the_line(tmp_path: Path, inputs: str, line: int, message: str) -> None:
    (tmp_path / "cube.g").write_text(THESIS_CUBE)
    path = problem_file(tmp_path, inputs)
    with pytest.raises(FormatError) as caught:
        problem_xml.read(path, load_geometry=False)
    assert caught.value.file == str(path)
    assert caught.value.line == line
    assert message in str(caught.value)


def test_errors_in_named_files_name_those_files(samples: Path) -> None:
    (samples / "robots" / "arm.robot").write_text("1\ncube.g Sideways\n")
    with pytest.raises(FormatError) as caught:
        problem_xml.read(samples / "openppl.xml")
    assert caught.value.file is not None and caught.value.file.endswith("arm.robot")
    assert caught.value.line == 2


def test_missing_environment_and_wrong_root(tmp_path: Path) -> None:
    path = tmp_path / "p.xml"
    path.write_text("<MotionPlanning>\n<Input/>\n</MotionPlanning>\n")
    with pytest.raises(FormatError, match="0 environments"):
        problem_xml.read(path)
    path.write_text("<robot/>")
    with pytest.raises(FormatError, match="not a problem file"):
        problem_xml.read(path)


def test_entities_are_refused(tmp_path: Path) -> None:
    path = tmp_path / "p.xml"
    path.write_text(
        '<?xml version="1.0"?>\n<!DOCTYPE m [<!ENTITY e "x">]>\n'
        "<MotionPlanning>&e;</MotionPlanning>"
    )
    with pytest.raises(FormatError, match="DTDs and entities") as caught:
        problem_xml.read(path)
    assert caught.value.line == 2


def test_mutated_problem_raises_only_format_error(tmp_path_factory: pytest.TempPathFactory) -> None:
    folder = tmp_path_factory.mktemp("xml-mutations")
    sources = write_samples(folder)
    originals = {path: path.read_bytes() for path in sources}

    @settings(
        max_examples=300,
        deadline=None,
        suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
        database=None,
    )
    @given(mutated(originals[sources[0]]), mutated(originals[sources[2]]))
    def check(problem: bytes, robot: bytes) -> None:
        sources[2].write_bytes(robot)
        target = folder / "mutant.xml"
        target.write_bytes(problem)
        try:
            problem_xml.read(target)
        except FormatError as error:
            assert error.file is not None
            assert str(error)

    check()
