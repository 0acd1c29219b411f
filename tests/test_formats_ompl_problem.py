"""OMPL.app ``.cfg`` problems: every key, round trips, conversion to and from environments."""

from __future__ import annotations

import math
import pathlib

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from tests.samples_cfg import CUBICLES_CFG, MAZE_PLANAR_CFG, planar_environment
from vizmo.errors import FormatError
from vizmo.formats import ompl_problem
from vizmo.formats.ompl_problem import ConversionError
from vizmo.model import (
    BaseMotion,
    BaseType,
    BoundaryShape,
    MultiBodyKind,
    Pose,
    Problem,
    Query,
    QuerySet,
    Recenter,
    Transform,
)


def test_planar_problem() -> None:
    problem = ompl_problem.loads(MAZE_PLANAR_CFG, file="/data/maze/Maze_planar.cfg")
    assert problem.name == "Maze_planar"
    assert (problem.robot, problem.world) == ("car2_planar_robot.dae", "Maze_planar_env.dae")
    assert not problem.is_3d
    assert problem.start == Pose(position=(-35, -35, 0), angle=0)
    assert problem.goal == Pose(position=(35, 35, 0), angle=1.57)
    assert (problem.volume_min, problem.volume_max) == ([-55, -55], [55, 55])
    assert (problem.objective, problem.objective_threshold) == ("length", 150)
    assert problem.benchmark == {"time_limit": "10.0", "mem_limit": "1000.0", "run_count": "10"}
    assert problem.planners == {"kpiece": "", "rrtconnect": "", "rrtconnect.range": "5"}
    assert problem.folder == "/data/maze"
    assert problem.extra == {}


def test_3d_problem_with_comments_and_extra_keys() -> None:
    problem = ompl_problem.loads(CUBICLES_CFG)
    assert problem.is_3d
    assert problem.goal == Pose(position=(200, -40.62, 70.57), axis=(0, 1, 0), angle=math.pi / 2)
    assert problem.volume_min == [-508.88, -230.13, -123.75]
    assert problem.extra == {"longest_valid_segment_fraction": "0.01"}
    assert problem.benchmark["save_paths"] == "shortest"
    assert list(problem.planners) == ["rrtconnect", "prm", "prm.max_nearest_neighbors"]
    assert problem.threshold is None
    assert problem.folder is None


def test_every_problem_key() -> None:
    text = MAZE_PLANAR_CFG.replace(
        "objective=length",
        "objective=max_min_clearance\nthreshold=0.001\nsampler=obstacle_based\n"
        "control=kinematic_car\nstatespace=dubins\nturningradius=2\nsolution_length=0",
    )
    problem = ompl_problem.loads(text)
    assert (problem.objective, problem.threshold, problem.sampler) == (
        "max_min_clearance",
        0.001,
        "obstacle_based",
    )
    assert problem.extra == {
        "control": "kinematic_car",
        "statespace": "dubins",
        "turningradius": "2",
        "solution_length": "0",
    }


def test_duplicate_keys_and_sections_keep_the_last_value() -> None:
    text = MAZE_PLANAR_CFG + "\n[problem]\nstart.x=-30\ngoal.x=1\ngoal.x=2\n"
    problem = ompl_problem.loads(text)
    assert (problem.start.position[0], problem.goal.position[0]) == (-30, 2)


def test_round_trip_is_exact() -> None:
    for source in (MAZE_PLANAR_CFG, CUBICLES_CFG):
        problem = ompl_problem.loads(source)
        text = ompl_problem.dumps(problem)
        again = ompl_problem.loads(text)
        assert again == problem
        assert ompl_problem.dumps(again) == text
    assert ompl_problem.dumps(ompl_problem.loads(MAZE_PLANAR_CFG)).startswith(
        "[problem]\nname=Maze_planar\nrobot=car2_planar_robot.dae\nworld=Maze_planar_env.dae\n"
        "start.x=-35\nstart.y=-35\nstart.theta=0\n"
    )


WORDS = st.text(alphabet="abcdefghijklmnopqrstuvwxyz_.0123456789", min_size=1, max_size=12)
NUMBER = st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False)


@st.composite
def problems(draw: st.DrawFn) -> Problem:
    is_3d = draw(st.booleans())
    dims = 3 if is_3d else 2

    def pose() -> Pose:
        position = [draw(NUMBER) for _ in range(dims)] + [0.0] * (3 - dims)
        axis = (draw(NUMBER), draw(NUMBER), draw(NUMBER)) if is_3d else (0.0, 0.0, 1.0)
        return Pose(position=(position[0], position[1], position[2]), axis=axis, angle=draw(NUMBER))

    reserved = {"name", "robot", "world", "objective", "threshold", "sampler"}
    extra = draw(
        st.dictionaries(
            WORDS.filter(lambda k: k not in reserved and "." not in k), WORDS, max_size=3
        )
    )
    return Problem(
        name=draw(st.sampled_from(["", "cubicles"])),
        robot=draw(WORDS),
        world=draw(st.none() | WORDS),
        is_3d=is_3d,
        start=pose(),
        goal=pose(),
        volume_min=[draw(NUMBER) for _ in range(dims)],
        volume_max=[draw(NUMBER) for _ in range(dims)],
        threshold=draw(st.none() | NUMBER),
        extra=extra,
        planners=draw(st.dictionaries(WORDS, st.just("") | WORDS, max_size=3)),
        benchmark=draw(st.dictionaries(WORDS, WORDS, max_size=2)),
    )


@given(problems())
def test_generated_problems_round_trip(problem: Problem) -> None:
    text = ompl_problem.dumps(problem)
    assert ompl_problem.loads(text) == problem
    assert ompl_problem.dumps(ompl_problem.loads(text)) == text


def test_unwritable_values_are_refused() -> None:
    problem = ompl_problem.loads(MAZE_PLANAR_CFG)
    for bad in ("a # b", "two\nlines", " padded"):
        problem.extra = {"note": bad}
        with pytest.raises(ValueError, match="cannot write"):
            ompl_problem.dumps(problem)


@pytest.mark.parametrize(
    ("text", "line", "message"),
    [
        (MAZE_PLANAR_CFG.replace("goal.y=35", "goal.y=abc"), 9, "bad number for goal.y"),
        (MAZE_PLANAR_CFG.replace("goal.y=35", "goal.y=nan"), 9, "bad number for goal.y"),
        (MAZE_PLANAR_CFG.replace("goal.y=35\n", ""), 1, "missing key goal.y"),
        (MAZE_PLANAR_CFG.replace("robot=car2_planar_robot.dae\n", ""), 1, "missing key robot"),
        (CUBICLES_CFG.replace("goal.axis.y=1\n", ""), 2, "missing key goal.axis.y"),
        ("start.x=1\n", 1, "bad INI line"),
        ("[problem]\nrobot=r\n  = 3\n", 3, "bad INI line"),
        ("[benchmark]\nrun_count=1\n", 1, "no .problem. section"),
    ],
)
def test_errors_say_where(text: str, line: int, message: str) -> None:
    with pytest.raises(FormatError, match=message) as error:
        ompl_problem.loads(text, file="p.cfg")
    assert (error.value.file, error.value.line) == ("p.cfg", line)


def test_read_and_write_files(tmp_path: pathlib.Path) -> None:
    (tmp_path / "maze.cfg").write_text(MAZE_PLANAR_CFG)
    problem = ompl_problem.read(tmp_path / "maze.cfg")
    assert problem.folder == str(tmp_path)
    ompl_problem.write(problem, tmp_path / "copy.cfg")
    assert ompl_problem.read(tmp_path / "copy.cfg") == problem
    (tmp_path / "bad.cfg").write_text("[problem]\nrobot=r\n")
    with pytest.raises(FormatError) as error:
        ompl_problem.read(tmp_path / "bad.cfg")
    assert error.value.file == str(tmp_path / "bad.cfg")


def test_3d_problem_to_environment() -> None:
    problem = ompl_problem.loads(CUBICLES_CFG, file="/data/cubicles.cfg")
    environment, queries = ompl_problem.problem_to_environment(problem)
    assert environment.folder == "/data"
    robot, world = environment.multibodies
    assert robot.kind is MultiBodyKind.ACTIVE
    (body,) = robot.bodies
    assert (body.mesh, body.recenter) == ("cubicles_robot.dae", Recenter.COM)
    assert (body.base_type, body.base_motion) == (BaseType.VOLUMETRIC, BaseMotion.ROTATIONAL)
    assert world.kind is MultiBodyKind.PASSIVE
    assert (world.bodies[0].mesh, world.bodies[0].recenter) == ("cubicles_env.dae", Recenter.NONE)
    assert environment.boundary is not None
    assert environment.boundary.shape is BoundaryShape.BOX
    assert environment.boundary.ranges[2] == (-123.75, 101.0)
    start, goal = queries.queries[0].waypoints[0]
    assert np.allclose(start, [-4.96, -40.62, 70.57, 0, 0, 0])
    assert np.allclose(goal, [200, -40.62, 70.57, 0, math.pi / 2, 0])


def test_2d_problem_to_environment_and_back() -> None:
    problem = ompl_problem.loads(MAZE_PLANAR_CFG)
    environment, queries = ompl_problem.problem_to_environment(problem)
    assert environment.multibodies[0].bodies[0].base_type is BaseType.PLANAR
    assert environment.boundary is not None
    assert environment.boundary.ranges == [(-55, 55), (-55, 55)]
    assert queries.queries[0].waypoints[0].tolist() == [[-35, -35, 0], [35, 35, 1.57]]
    back = ompl_problem.environment_to_problem(environment, queries, name="Maze_planar")
    assert back == Problem(
        name="Maze_planar",
        robot=problem.robot,
        world=problem.world,
        is_3d=False,
        start=problem.start,
        goal=problem.goal,
        volume_min=problem.volume_min,
        volume_max=problem.volume_max,
    )


def test_3d_round_trip_through_an_environment_keeps_the_rotations() -> None:
    problem = ompl_problem.loads(CUBICLES_CFG)
    back = ompl_problem.environment_to_problem(*ompl_problem.problem_to_environment(problem))
    assert back.is_3d
    assert np.allclose(back.goal.axis, (0, 1, 0))
    assert math.isclose(back.goal.angle, math.pi / 2)
    assert back.start.angle == 0
    assert back.volume_max == problem.volume_max


def test_environments_ompl_cannot_hold() -> None:
    environment, queries = ompl_problem.problem_to_environment(ompl_problem.loads(MAZE_PLANAR_CFG))
    with pytest.raises(ConversionError, match="give a query"):
        ompl_problem.environment_to_problem(environment, None)
    with pytest.raises(ConversionError, match="used as is"):
        ompl_problem.environment_to_problem(planar_environment(), queries)
    two = environment.model_copy(deep=True)
    two.multibodies.append(two.multibodies[1])
    with pytest.raises(ConversionError, match="at most one world mesh"):
        ompl_problem.environment_to_problem(two, queries)
    moved = environment.model_copy(deep=True)
    moved.multibodies[1].bodies[0].transform = Transform(position=(1, 0, 0))
    with pytest.raises(ConversionError, match="used as is"):
        ompl_problem.environment_to_problem(moved, queries)
    fixed = environment.model_copy(deep=True)
    fixed.multibodies[0].bodies[0].base_motion = BaseMotion.TRANSLATIONAL
    with pytest.raises(ConversionError, match="rotates"):
        ompl_problem.environment_to_problem(fixed, queries)
    many = QuerySet(queries=[Query(waypoints={0: np.zeros((3, 3))})])
    with pytest.raises(ConversionError, match="one start and one goal"):
        ompl_problem.environment_to_problem(environment, many)
    assert issubclass(ConversionError, FormatError)


def test_missing_volume_is_inferred_from_the_world_and_the_query(tmp_path: pathlib.Path) -> None:
    import trimesh

    trimesh.creation.box(extents=(4, 6, 8)).export(tmp_path / "world.obj")
    (tmp_path / "robot.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    (tmp_path / "p.cfg").write_text(
        "[problem]\nrobot=robot.obj\nworld=world.obj\n"
        "start.x=0\nstart.y=0\nstart.z=10\nstart.axis.x=0\nstart.axis.y=0\nstart.axis.z=1\n"
        "start.theta=0\ngoal.x=-1\ngoal.y=1\ngoal.z=0\ngoal.axis.x=0\ngoal.axis.y=0\n"
        "goal.axis.z=1\ngoal.theta=1\n"
    )
    problem = ompl_problem.read(tmp_path / "p.cfg")
    assert problem.volume_min == [] and problem.volume_max == []
    environment, _ = ompl_problem.problem_to_environment(problem)
    assert environment.boundary is not None
    assert environment.boundary.ranges == [(-2, 2), (-3, 3), (-4, 10)]
    assert "volume" not in ompl_problem.dumps(problem)
    assert ompl_problem.loads(ompl_problem.dumps(problem)) == problem


def test_partial_volume_is_an_error() -> None:
    text = CUBICLES_CFG.replace("volume.max.z", "volume.max.w")
    with pytest.raises(FormatError, match=r"volume\.max\.z"):
        ompl_problem.loads(text, file="p.cfg")
