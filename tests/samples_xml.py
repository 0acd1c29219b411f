"""Small valid XML problem files (open-ppl and Vizmo layouts) and an open-ppl ``.robot`` file.

``write_samples(folder)`` writes both problems with every file they name, and returns the
problems and the ``.robot`` file.
"""

from __future__ import annotations

import pathlib

from tests.sample_files import write_texts
from tests.samples_env import LINK_OBJ, PLATE, THESIS_CUBE

ARM_ROBOT = """\
# a two-link arm on a planar base: an Active block without the word Active
2
cube.g -c(0 0 1 1) Planar Rotational
link.obj Joint
Connections
1
0 1 Revolute -0.5:0.5
1 0 0 0 0 0   0 0 0 0   0 0 0 0 0 0
"""

OBSTACLES_ENV = """\
Boundary Box [-10:10 ; -10:10 ; -10:10]

Multibodies
2

Passive
plate.g 0 -3 0 0 0 0

Passive
plate.g 0 3 0 0 0 0
"""

OPENPPL_XML = """\
<?xml version='1.0' encoding='UTF-8'?>
<MotionPlanning warnings="true">
  <!-- open-ppl: robots and tasks in the Problem, the solver in the Library -->
  <Problem baseFilename="example">
    <Environment filename="obstacles.env" frictionCoefficient="0"/>
    <Robot label="arm" filename="robots/arm.robot"/>
    <Robot label="box" filename="cube.g" baseType="volumetric" baseMovement="translational"/>
    <Robot label="snake">
      <MultiBody type="active">
        <Base index="0" type="planar" movement="rotational" filename="cube.g"
              color="1 0 0 1" comAdjustment="com"/>
        <Link index="1" type="joint" filename="link.obj" mass="2">
          <Connection parentIndex="0" childIndex="1" joint="spherical" range="-1:1"
                      range2="-0.5:0.5" transformParentToDH="1 0 0 0 0 90"
                      initialDHParams="0 0 0 0" transformDHToChild="0 0 0 0 0 0"/>
        </Link>
      </MultiBody>
    </Robot>
    <Task label="query" robot="box">
      <StartConstraints>
        <CSpaceConstraint point="0 -5 0"/>
      </StartConstraints>
      <GoalConstraints>
        <CSpaceConstraint point="0 5 0"/>
        <CSpaceConstraint point="5 5 0"/>
      </GoalConstraints>
    </Task>
    <Task label="turn" robot="arm">
      <StartConstraints><CSpaceConstraint point="0 0 0 0"/></StartConstraints>
      <GoalConstraints><CSpaceConstraint point="1 1 0.5 -0.25"/></GoalConstraints>
    </Task>
    <Task label="explore" robot="snake">
      <StartConstraints><Random/></StartConstraints>
      <GoalConstraints><CSpaceConstraint point="0 0 0 0 0"/></GoalConstraints>
    </Task>
  </Problem>
  <Library>
    <MPStrategies><BasicPRM label="PRM"/></MPStrategies>
    <Solver mpStrategyLabel="PRM" seed="12345678" baseFilename="example" vizmoDebug="true"/>
  </Library>
</MotionPlanning>
"""

ROBOT_ENV = """\
Boundary Box2D [-10:10 ; -10:10]
Multibodies
2

Active
1
cube.g Planar Rotational
Connections
0

Passive
plate.g 0 4 0 90 0 0
"""

ROBOT_QUERY = """\
0 -5 -5 0
0 5 5 0.5
"""

VIZMO_XML = """\
<?xml version="1.0"?>
<MotionPlanning>
  <Input>
    <Environment filename="robot.env"/>
    <Query filename="robot.query"/>
  </Input>
  <MPProblem>
    <Solver mpStrategyLabel="BasicPRM" seed="7" baseFilename="robot"/>
    <Solver mpStrategyLabel="RRT"/>
  </MPProblem>
</MotionPlanning>
"""

SAMPLES = {
    "openppl.xml": OPENPPL_XML,
    "obstacles.env": OBSTACLES_ENV,
    "robots/arm.robot": ARM_ROBOT,
    "robots/cube.g": THESIS_CUBE,
    "robots/link.obj": LINK_OBJ,
    "cube.g": THESIS_CUBE,
    "link.obj": LINK_OBJ,
    "plate.g": PLATE,
    "vizmo.xml": VIZMO_XML,
    "robot.env": ROBOT_ENV,
    "robot.query": ROBOT_QUERY,
}


def write_samples(folder: pathlib.Path) -> list[pathlib.Path]:
    """Both problems (with the files they name) and the ``.robot`` file; returns the
    problems and the ``.robot``."""
    write_texts(folder, SAMPLES)
    return [folder / "openppl.xml", folder / "vizmo.xml", folder / "robots" / "arm.robot"]
