"""Moving obstacles with paths of their own: the ``#VIZMO_OBSTACLE`` sections of ``.path``
files, the frames buffer and the path check that follow them, the document, the edit that
puts them, and ``vizmo check`` / ``vizmo info``. The crossing demo (a door sliding across a
corridor) is the scene."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path as FilePath

import numpy as np
import pytest

from vizmo.collision import CollisionWorld
from vizmo.demo.scenes import crossing, write_demo
from vizmo.editing import EditError, apply_edit
from vizmo.editing.edits import PutMotion, RemoveFrames
from vizmo.errors import FormatError
from vizmo.formats import ompl_path
from vizmo.formats import path as path_format
from vizmo.model import BaseMotion, Environment, Path
from vizmo.scene import path_poses, path_validity, scene_document

DOOR = 2
"""The door's obstacle index (after the two walls)."""
DOOR_ROW = 3
"""The door's row among the multibodies (after the robot and the walls)."""


def _rotating_door(environment: Environment) -> Environment:
    """The crossing scene with a door that also turns about z (x, y, rz)."""
    multibodies = list(environment.multibodies)
    door = multibodies[DOOR_ROW]
    body = door.bodies[0].model_copy(update={"base_motion": BaseMotion.ROTATIONAL})
    multibodies[DOOR_ROW] = door.model_copy(update={"bodies": [body]})
    return environment.model_copy(update={"multibodies": multibodies})


def test_obstacle_sections_follow_the_frames_and_read_back() -> None:
    demo = crossing()
    assert demo.path is not None
    text = path_format.dumps(demo.path, demo.environment)
    lines = text.splitlines()
    count = int(lines[2])
    # PMPL reads the header and the robot's N lines; the door's section comes after them.
    assert lines[3 + count] == f"#VIZMO_OBSTACLE {DOOR} {len(demo.path.obstacles[DOOR])}"
    back = path_format.loads(text, environment=demo.environment)
    assert back == demo.path
    assert path_format.dumps(back, demo.environment) == text
    robots_only = path_format.loads("\n".join(lines[: 3 + count]), environment=demo.environment)
    assert robots_only.obstacles == {} and robots_only.configs.keys() == {0}


def test_obstacle_angles_are_units_of_pi_in_the_file() -> None:
    environment = _rotating_door(crossing().environment)
    door = np.array([[0.0, 2.0, math.pi / 2], [0.0, 1.0, -math.pi]])
    motion = Path(configs={0: np.zeros((1, 2))}, obstacles={DOOR: door})
    text = path_format.dumps(motion, environment)
    section = text.splitlines()[4:7]
    assert section[0] == f"#VIZMO_OBSTACLE {DOOR} 2"
    assert [float(v) for v in section[1].split()] == [0.0, 2.0, 0.5]
    assert [float(v) for v in section[2].split()] == [0.0, 1.0, -1.0]
    assert np.allclose(path_format.loads(text, environment=environment).obstacles[DOOR], door)


@pytest.mark.parametrize(
    ("section", "line", "message"),
    [
        ("#VIZMO_OBSTACLE 0 1\n0 0", 5, "obstacle 0 is not a moving obstacle"),
        ("#VIZMO_OBSTACLE 2 3\n0 0", 5, "obstacle frame count out of range"),
        ("#VIZMO_OBSTACLE 2 1\n0 0 0", 6, "wrong number of obstacle 2 DOF values"),
        ("#VIZMO_OBSTACLE 2\n0 0", 5, "bad obstacle path header"),
        ("#VIZMO_OBSTACLE 2 -1\n0 0", 5, "bad obstacle path header"),
        ("#VIZMO_OBSTACLE 2 1\n0 x", 6, "bad number"),
        ("#VIZMO_OBSTACLE 2 1\n0 0\n#VIZMO_OBSTACLE 2 1\n0 0", 7, "a second path"),
    ],
)
def test_bad_obstacle_sections_name_their_line(section: str, line: int, message: str) -> None:
    text = "VIZMO_PATH_FILE   Path Version 2012\n1\n1\n0 0 0\n" + section + "\n"
    with pytest.raises(FormatError) as caught:
        path_format.loads(text, "door.path", crossing().environment)
    assert caught.value.file == "door.path" and caught.value.line == line
    assert message in str(caught.value)


def test_an_obstacle_moving_without_dofs_has_no_path() -> None:
    environment = crossing().environment
    multibodies = list(environment.multibodies)
    door = multibodies[DOOR_ROW]
    body = door.bodies[0].model_copy(update={"base_type": None, "base_motion": None})
    multibodies[DOOR_ROW] = door.model_copy(update={"bodies": [body]})
    still = environment.model_copy(update={"multibodies": multibodies})
    text = "VIZMO_PATH_FILE   Path Version 2012\n1\n1\n0 0 0\n#VIZMO_OBSTACLE 2 1\n0 0\n"
    with pytest.raises(FormatError, match="the obstacle has no DOFs"):
        path_format.loads(text, "door.path", still)
    with pytest.raises(ValueError, match="which has no DOFs to move"):
        path_poses(still, Path(obstacles={DOOR: np.zeros((1, 0))}))
    with pytest.raises(EditError, match="needs its DOF values"):
        apply_edit(Path(), PutMotion(obstacle=DOOR, configs=[[]]))


def test_the_frames_buffer_moves_the_door_and_holds_its_last_frame() -> None:
    demo = crossing()
    environment = demo.environment
    door = np.array([[0.0, 2.0], [0.0, 0.0], [0.0, -2.0]])
    motion = Path(configs={0: np.zeros((5, 2))}, obstacles={DOOR: door})
    poses = path_poses(environment, motion)
    body = sum(len(m.bodies) for m in environment.multibodies[:DOOR_ROW])
    assert poses.shape[0] == 5
    assert poses[:, body, 1].tolist() == [2.0, 0.0, -2.0, -2.0, -2.0]
    walls = poses[:, 1:body, :3]
    assert (walls == walls[:1]).all()  # the static obstacles stand still
    longer = Path(configs={0: np.zeros((2, 2))}, obstacles={DOOR: door})
    assert path_poses(environment, longer)[:, 0, 0].tolist() == [0.0, 0.0, 0.0]


def test_the_path_check_follows_the_door() -> None:
    demo = crossing()
    assert demo.path is not None
    world = CollisionWorld(demo.environment)
    checked = path_validity(world, demo.path)
    invalid = [k for k, valid in enumerate(checked.valid) if not valid]
    assert invalid and invalid == list(range(invalid[0], invalid[-1] + 1))
    assert invalid[0] > 0 and invalid[-1] < checked.frames - 1
    door_body = sum(len(m.bodies) for m in demo.environment.multibodies[:DOOR_ROW])
    assert all(door_body in checked.colliding[k] for k in invalid)
    at_rest = path_validity(world, demo.path.model_copy(update={"obstacles": {}}))
    assert at_rest.invalid == 0  # the door stands open at rest


def test_a_path_that_moves_a_static_or_misfit_obstacle_is_refused() -> None:
    environment = crossing().environment
    with pytest.raises(ValueError, match="obstacle 0, which is not a moving obstacle"):
        path_poses(environment, Path(obstacles={0: np.zeros((1, 2))}))
    with pytest.raises(ValueError, match="gives obstacle 2 3 values a frame, it has 2 DOFs"):
        path_poses(environment, Path(obstacles={DOOR: np.zeros((1, 3))}))


def test_the_document_places_the_door_at_its_first_frame() -> None:
    demo = crossing()
    assert demo.path is not None
    document = scene_document(demo.environment, path=demo.path)
    door = document.multibodies[DOOR_ROW]
    assert door.moving and door.robot is None and door.obstacle == DOOR
    assert [d.name for d in door.dofs] == ["x", "y"]
    assert door.configuration == demo.path.obstacles[DOOR][0].tolist()
    assert document.path is not None and document.path.obstacles == [DOOR]
    wall = document.multibodies[1]
    assert wall.obstacle == 0 and wall.dofs == [] and wall.configuration is None
    assert document.multibodies[0].obstacle is None


def test_putting_an_obstacle_path_undoes_and_leaves_the_robots_alone() -> None:
    demo = crossing()
    assert demo.path is not None
    before = demo.path
    edit = PutMotion(obstacle=DOOR, configs=[[0.0, 1.0], [0.0, -1.0]])
    after, _, undo = apply_edit(before, edit)
    assert after.obstacles[DOOR].tolist() == [[0.0, 1.0], [0.0, -1.0]]
    assert after.configs[0] is before.configs[0]
    restored, _, _ = apply_edit(after, undo)
    assert restored == before
    cleared, _, again = apply_edit(before, PutMotion(obstacle=DOOR, configs=[]))
    assert cleared.obstacles == {}
    assert apply_edit(cleared, again)[0] == before
    # Frame edits are the robots': deleting frames leaves the door's own frames be.
    shorter, _, _ = apply_edit(before, RemoveFrames(index=0, count=10))
    assert len(shorter.configs[0]) == len(before.configs[0]) - 10
    assert (shorter.obstacles[DOOR] == before.obstacles[DOOR]).all()
    with pytest.raises(EditError, match="obstacle 2: a configuration has 2 values"):
        apply_edit(before, PutMotion(obstacle=DOOR, configs=[[0.0, 1.0], [0.0]]))


def _vizmo(*args: object) -> subprocess.CompletedProcess[str]:
    command = [sys.executable, "-m", "vizmo.cli", *map(str, args)]
    return subprocess.run(command, capture_output=True, text=True, check=False)


def test_vizmo_check_and_info_see_the_door(tmp_path: FilePath) -> None:
    demo = crossing()
    write_demo(demo, tmp_path)
    folder = tmp_path / "crossing"
    checked = _vizmo("check", folder / "crossing.env", "--path", folder / "crossing.path")
    assert checked.returncode == 0, checked.stderr
    report = json.loads(checked.stdout)
    hit = [c for c in report["configurations"] if not c["valid"]]
    assert hit and all(["robot/0", f"obstacle/{DOOR}"] in c["collisions"] for c in hit)
    info = _vizmo("info", folder / "crossing.path")
    assert info.returncode == 0, info.stderr
    assert '"moving_obstacles": 1' in info.stdout
    misfit = folder / "misfit.path"
    misfit.write_text(
        (folder / "crossing.path").read_text().replace("#VIZMO_OBSTACLE 2", "#VIZMO_OBSTACLE 0")
    )
    refused = _vizmo("check", folder / "crossing.env", "--path", misfit)
    assert refused.returncode == 2
    assert "misfit.path:" in refused.stderr and "not a moving obstacle" in refused.stderr


def test_an_ompl_app_path_cannot_hold_an_obstacles_motion() -> None:
    moving = Path(configs={0: np.zeros((2, 3))}, obstacles={DOOR: np.zeros((2, 2))})
    with pytest.raises(ValueError, match="holds no obstacle's motion"):
        ompl_path.dumps(moving)
    assert ompl_path.dumps(moving.model_copy(update={"obstacles": {}}))
