"""Hand-written sample files of the configuration formats (queries, paths, roadmaps, GraphML,
OMPL.app problems and paths), one per variant, and the environments they are meant for.

:func:`write_samples` puts them in a folder for the shared fuzz test; the format tests read
the texts from :data:`SAMPLES` directly.
"""

from __future__ import annotations

import pathlib

from tests.sample_files import write_texts
from vizmo.model import (
    BaseMotion,
    BaseType,
    Body,
    Boundary,
    BoundaryShape,
    Environment,
    Joint,
    JointKind,
    MultiBody,
    MultiBodyKind,
)

NARROW_QUERY = """\
   0  0 0 8   0 0 0
   0  0 0 -8  0.5 0 -0.25
"""
"""The 'narrow' problem: a rigid body through the gap between two plates (6 DOFs)."""

JUNK_QUERY = """\
0 -5.5 2 0
0 5.5 -2 0.5
// three extra fields for the old query reader
1 2 3
"""

MULTI_QUERY = """\
   0 -4.5 -4.5 0
   0 4.5 4.5 0.5
#VIZMO_QUERY second
   0 4.5 4.5 0.5
   0 0 0 1
   0 -4.5 4.5 -0.5
"""

LEGACY_QUERY = """\
-5.5 2 0.25
5.5 -2 0.75
"""

PATH_2012 = """\
VIZMO_PATH_FILE   Path Version 2012
1
3
   0 -4.5 -4.5 0
   0 0 0 0.25
   0 4.5 4.5 0.5
"""

PATH_20001125 = """\
VIZMO_PATH_FILE   Path Version 20001125
1
3
-4.5 -4.5 0
0 0 0.125
4.5 4.5 0.25
"""

PATH_20001022 = """\
VIZMO_PATH_FILE   Path Version 20001022
2
2
0 0 0 0 0 0   1 0 0 0 0 0.25
0 1 0 0 0 0.125   1 1 0 0 0 0.5
"""

MAZE_MAP = """\
#####ENVFILESTART#####
maze.env
#####ENVFILESTOP#####
#####GRAPHSTART#####
4 9 4
0    0 -4.5 -4.5 0  2  1 0 9  2 1    0 -4.5 0 0.25 9.5
1    0 4.5 -4.5 0.5  2  0 0 9  3 2    0 4.5 -1.5 0.5    0 4.5 1.5 0.75 9.25
2    0 -4.5 4.5 -0.5  2  0 1    0 -4.5 0 0.25 9.5  3 0 9
3    0 4.5 4.5 1  3  1 2    0 4.5 1.5 0.75    0 4.5 -1.5 0.5 9.25  2 0 9  0 0 12.75
#####GRAPHSTOP#####
"""
"""A 2D maze PRM of a planar rotational robot (x y theta), with intermediates; 3 -> 0 is a
one-way edge."""

TREE_CFGMAP = """\
# an RRT tree, one-way edges
#####ENVFILESTART#####
Envs/tree.env
#####ENVFILESTOP#####
#####GRAPHSTART#####
3 2 3
# root first
10    0 0.0 0.0 1 11 0 1.5
11    0 1.0 1.0 1 12 0 1.25   # a comment after the edges
12    0 2.0 0.5 0
#####GRAPHSTOP#####
"""

LEGACY_041805_MAP = """\
Roadmap Version Number 041805
#####PREAMBLESTART#####
../obprm -f maze -nodes BasicPRM 3 -lp straightline -cd cstk -dm euclidean
#####PREAMBLESTOP#####
#####ENVFILESTART#####
maze.env
#####ENVFILESTOP#####
#####LPSTART#####
2
straightline
rotate_at_s 0.5
#####LPSTOP#####
#####CDSTART#####
1
cstk
#####CDSTOP#####
#####DMSTART#####
1
euclidean 1 1
#####DMSTOP#####
#####RNGSEEDSTART#####
1234567
#####RNGSEEDSTOP#####
#####GRAPHSTART#####
3 4 3
0 -4.5 -4.5 0 -1 -1 -1 1 1 0 9
1 4.5 -4.5 0.25 -1 0 -1 2 0 0 9 2 1 9.5
2 4.5 4.5 0.5 -1 -1 -1 1 1 1 9.5
#####GRAPHSTOP#####
"""

LEGACY_061300_MAP = """\
Roadmap Version Number 061300
#####PREAMBLESTART#####
obprm -f plates
#####PREAMBLESTOP#####
#####ENVFILESTART#####
plates.env
#####ENVFILESTOP#####
#####LPSTART#####
1
straightline
#####LPSTOP#####
#####CDSTART#####
0
#####CDSTOP#####
#####DMSTART#####
0
#####DMSTOP#####
#####GRAPHSTART#####
2 2 2
5 0 0 8 0 0 0 -1 -1 -1 1 7 0 16
7 0 0 -8 0.5 0 0.75 -1 -1 -1 1 5 0 16
#####GRAPHSTOP#####
"""

ROADMAP_GRAPHML = """\
<?xml version="1.0" encoding="UTF-8"?>
<graphml xmlns="http://graphml.graphdrawing.org/xmlns">
  <key id="key0" for="edge" attr.name="weight" attr.type="double"/>
  <key id="key1" for="node" attr.name="coords" attr.type="string"/>
  <graph id="G" edgedefault="undirected">
    <node id="n0"><data key="key1">0,0,0</data></node>
    <node id="n1"><data key="key1">1,0.5,0.785</data></node>
    <node id="n2"><data key="key1">2,1,1.57</data></node>
    <edge source="n0" target="n1"><data key="key0">1.118</data></edge>
    <edge source="n1" target="n2"><data key="key0">1.118</data></edge>
  </graph>
</graphml>
"""
"""An OMPL-style (``printGraphML``) SE(2) roadmap: undirected, comma-separated coords."""

MAZE_PLANAR_CFG = """\
[problem]
name=Maze_planar
robot=car2_planar_robot.dae
world=Maze_planar_env.dae
start.x=-35
start.y=-35
start.theta=0
goal.x=35
goal.y=35
goal.theta=1.57
volume.min.x=-55
volume.min.y=-55
volume.max.x=55
volume.max.y=55
objective=length
objective.threshold=150

[benchmark]
time_limit=10.0
mem_limit=1000.0
run_count=10

[planner]
kpiece=
rrtconnect=
rrtconnect.range=5
"""

CUBICLES_CFG = """\
# a cubicles-like 3D problem
[problem]
name=cubicles
robot=cubicles_robot.dae
world=cubicles_env.dae
start.x=-4.96
start.y=-40.62
start.z=70.57
start.theta=0
start.axis.x=0
start.axis.y=0
start.axis.z=1
goal.x = 200.0   # spaces and a trailing comment
goal.y=-40.62
goal.z=70.57
goal.theta=1.5707963267948966
goal.axis.x=0
goal.axis.y=1
goal.axis.z=0
volume.min.x=-508.88
volume.min.y=-230.13
volume.min.z=-123.75
volume.max.x=319.62
volume.max.y=531.87
volume.max.z=101.0
longest_valid_segment_fraction=0.01

[benchmark]
time_limit=10.0
run_count=50
save_paths=shortest

[planner]
rrtconnect=
prm=
prm.max_nearest_neighbors=8
"""

OMPL_SE2_PATH = """\
0 0 0
1 0.5 0.785
2 1 1.57
"""

OMPL_SE3_PATH = """\
0 0 0 0 0 0 1
1 2 3 0 0 0.7071067811865476 0.7071067811865476
2 4 6 0.5 0.5 0.5 0.5
"""

SAMPLES: dict[str, str] = {
    "narrow.query": NARROW_QUERY,
    "junk.query": JUNK_QUERY,
    "multi.query": MULTI_QUERY,
    "legacy.query": LEGACY_QUERY,
    "robot.path": PATH_2012,
    "robot-20001125.path": PATH_20001125,
    "links-20001022.path": PATH_20001022,
    "maze.map": MAZE_MAP,
    "tree.cfgmap": TREE_CFGMAP,
    "legacy-041805.map": LEGACY_041805_MAP,
    "legacy-061300.map": LEGACY_061300_MAP,
    "roadmap.graphml": ROADMAP_GRAPHML,
    "maze_planar.cfg": MAZE_PLANAR_CFG,
    "cubicles.cfg": CUBICLES_CFG,
    "ompl-se2.path": OMPL_SE2_PATH,
    "ompl-se3.path": OMPL_SE3_PATH,
}


def write_samples(folder: pathlib.Path) -> list[pathlib.Path]:
    """One valid file of each format and variant, written into ``folder``."""
    return write_texts(folder, SAMPLES)


def rigid_robot(base: BaseType) -> MultiBody:
    """One rotating free body."""
    body = Body(mesh="robot.g", base_type=base, base_motion=BaseMotion.ROTATIONAL)
    return MultiBody(kind=MultiBodyKind.ACTIVE, bodies=[body])


def planar_environment(robots: int = 1) -> Environment:
    """A 2D box with planar rotational robots (x y theta) and one obstacle."""
    obstacle = MultiBody(kind=MultiBodyKind.PASSIVE, bodies=[Body(mesh="wall.g")])
    return Environment(
        boundary=Boundary(shape=BoundaryShape.BOX, ranges=[(-5.0, 5.0), (-5.0, 5.0)]),
        multibodies=[*(rigid_robot(BaseType.PLANAR) for _ in range(robots)), obstacle],
    )


def volumetric_environment() -> Environment:
    """The narrow problem's space: a volumetric rotational body (x y z rx ry rz)."""
    return Environment(
        boundary=Boundary(shape=BoundaryShape.BOX, ranges=[(-10.0, 10.0)] * 3),
        multibodies=[rigid_robot(BaseType.VOLUMETRIC)],
    )


def arm_environment() -> Environment:
    """A fixed-base arm of a revolute and a prismatic joint: one angle, one length."""
    bodies = [
        Body(mesh="base.g", base_type=BaseType.FIXED),
        Body(mesh="link.g", base_type=BaseType.JOINT),
        Body(mesh="link.g", base_type=BaseType.JOINT),
    ]
    joints = [
        Joint(parent=0, child=1, kind=JointKind.REVOLUTE, limits=[(-3.0, 3.0)]),
        Joint(parent=1, child=2, kind=JointKind.PRISMATIC, limits=[(0.0, 1.0)]),
    ]
    return Environment(
        multibodies=[MultiBody(kind=MultiBodyKind.ACTIVE, bodies=bodies, joints=joints)]
    )
