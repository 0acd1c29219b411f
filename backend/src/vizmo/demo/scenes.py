"""The demo problems: the thesis' *narrow* plates, an arm on a free base, a 2D maze and a
2D corridor with a sliding door (a moving obstacle).

Each builder returns the model objects; :func:`write_demos` writes them as the files a user
would open (``.env`` with BYU ``.g`` meshes, ``.query``, and ``.path`` for a demo that comes
with one).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh

from vizmo.formats import byu, env, query
from vizmo.formats import path as path_format
from vizmo.model import (
    BaseMotion,
    BaseType,
    Body,
    Boundary,
    BoundaryShape,
    DHParams,
    Environment,
    Joint,
    JointKind,
    Mesh,
    MultiBody,
    MultiBodyKind,
    Query,
    QuerySet,
    Transform,
)
from vizmo.model import Path as MotionPath


@dataclass
class Demo:
    name: str
    environment: Environment
    queries: QuerySet
    path: MotionPath | None = None
    """A path that comes with the problem (one not planned for it)."""


def box_mesh(x: float, y: float, z: float) -> Mesh:
    """An axis-aligned box of the given extents centred on the origin."""
    box = trimesh.creation.box(extents=(x, y, z))
    return Mesh(vertices=box.vertices, faces=box.faces)


def _obstacle(
    mesh: str, position: tuple[float, float, float], color: tuple[float, ...]
) -> MultiBody:
    return MultiBody(
        kind=MultiBodyKind.PASSIVE,
        bodies=[
            Body(
                mesh=mesh,
                color=(color[0], color[1], color[2], 1.0),
                transform=Transform(position=position),
            )
        ],
    )


def _rigid_robot(
    base: BaseType, motion: BaseMotion, color: tuple[float, float, float]
) -> MultiBody:
    body = Body(mesh="robot.g", color=(*color, 1.0), base_type=base, base_motion=motion)
    return MultiBody(kind=MultiBodyKind.ACTIVE, bodies=[body])


def narrow() -> Demo:
    """Two parallel plates with a cube robot between them (thesis Fig. 9): the start is in
    the slot, where the cube barely fits, and the goal is away from the plates."""
    robot = _rigid_robot(BaseType.VOLUMETRIC, BaseMotion.ROTATIONAL, (1.0, 0.55, 0.0))
    plates = [_obstacle("plate.g", (0.0, y, 0.0), (0.35, 0.45, 0.6)) for y in (-0.75, 0.75)]
    environment = Environment(
        boundary=Boundary(shape=BoundaryShape.BOX, ranges=[(-8, 8), (-4, 4), (-8, 8)]),
        multibodies=[robot, *plates],
        meshes={"robot.g": box_mesh(0.8, 0.8, 0.8), "plate.g": box_mesh(10.0, 0.5, 10.0)},
    )
    start = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    goal = [6.5, 2.5, 6.5, 0.0, 0.0, math.pi / 4]
    return Demo(
        "narrow", environment, QuerySet(queries=[Query(waypoints={0: np.array([start, goal])})])
    )


def arm() -> Demo:
    """A three-link revolute arm on a free volumetric base, next to a table."""
    links = [
        Body(
            mesh="base.g",
            color=(0.3, 0.3, 0.35, 1.0),
            base_type=BaseType.VOLUMETRIC,
            base_motion=BaseMotion.ROTATIONAL,
        )
    ] + [
        Body(mesh="link.g", color=(0.1, 0.6, 0.9, 1.0), base_type=BaseType.JOINT) for _ in range(3)
    ]
    joints = [
        Joint(
            parent=i,
            child=i + 1,
            kind=JointKind.REVOLUTE,
            limits=[(-math.pi * 0.75, math.pi * 0.75)],
            to_dh=Transform(position=(0.5 if i else 0.3, 0.0, 0.0)),
            dh=DHParams(alpha=math.pi / 2 if i == 0 else 0.0),
            to_child=Transform(position=(0.5, 0.0, 0.0)),
        )
        for i in range(3)
    ]
    robot = MultiBody(kind=MultiBodyKind.ACTIVE, bodies=links, joints=joints)
    table = _obstacle("table.g", (2.0, 0.0, -1.0), (0.55, 0.4, 0.25))
    environment = Environment(
        boundary=Boundary(shape=BoundaryShape.BOX, ranges=[(-5, 5), (-5, 5), (-3, 5)]),
        multibodies=[robot, table],
        meshes={
            "base.g": box_mesh(0.6, 0.6, 0.6),
            "link.g": box_mesh(1.0, 0.2, 0.2),
            "table.g": box_mesh(2.0, 3.0, 0.2),
        },
    )
    start = [-2.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    goal = [2.0, 0.0, 1.5, 0.0, 0.0, math.pi / 2, 0.5, -0.5, 0.5]
    return Demo(
        "arm", environment, QuerySet(queries=[Query(waypoints={0: np.array([start, goal])})])
    )


_MAZE = [
    "#########",
    "#   #   #",
    "# # # # #",
    "# #   # #",
    "# ##### #",
    "#     # #",
    "##### # #",
    "#       #",
    "#########",
]


def maze() -> Demo:
    """A square robot in a 2D maze of unit wall blocks (a planar translational problem)."""
    size = len(_MAZE)
    half = size / 2
    walls = [
        _obstacle("wall.g", (col - half + 0.5, half - row - 0.5, 0.0), (0.2, 0.2, 0.25))
        for row, line in enumerate(_MAZE)
        for col, cell in enumerate(line)
        if cell == "#"
    ]
    robot = _rigid_robot(BaseType.PLANAR, BaseMotion.TRANSLATIONAL, (0.9, 0.1, 0.1))
    environment = Environment(
        boundary=Boundary(shape=BoundaryShape.BOX, ranges=[(-half, half), (-half, half)]),
        multibodies=[robot, *walls],
        meshes={"robot.g": box_mesh(0.5, 0.5, 0.5), "wall.g": box_mesh(1.0, 1.0, 1.0)},
    )
    start, goal = [-half + 1.5, half - 1.5], [half - 1.5, -half + 1.5]
    return Demo(
        "maze", environment, QuerySet(queries=[Query(waypoints={0: np.array([start, goal])})])
    )


CROSSING_FRAMES = 100
DOOR_CYCLES = 1.5
"""How many times the door closes and opens again while the robot crosses: 1.5 closes it
just as the robot passes."""


def crossing() -> Demo:
    """A square robot crossing a corridor that a door slides across (a moving obstacle with
    its own path in the path file). The door stands open, inside the upper wall, when at rest
    (where planners see it); along the path it closes just as the robot passes, so a few
    frames in the middle collide."""
    walls = [_obstacle("wall.g", (0.0, y, 0.0), (0.25, 0.3, 0.35)) for y in (-1.75, 1.75)]
    door = MultiBody(
        kind=MultiBodyKind.PASSIVE,
        bodies=[
            Body(
                mesh="door.g",
                color=(0.85, 0.7, 0.1, 1.0),
                transform=Transform(position=(0.0, 2.0, 0.0)),
                base_type=BaseType.PLANAR,
                base_motion=BaseMotion.TRANSLATIONAL,
            )
        ],
        moving=True,
    )
    robot = _rigid_robot(BaseType.PLANAR, BaseMotion.TRANSLATIONAL, (0.1, 0.5, 0.9))
    environment = Environment(
        boundary=Boundary(shape=BoundaryShape.BOX, ranges=[(-5, 5), (-2.5, 2.5)]),
        multibodies=[robot, *walls, door],
        meshes={
            "robot.g": box_mesh(0.5, 0.5, 0.5),
            "wall.g": box_mesh(10.0, 1.5, 0.5),
            "door.g": box_mesh(0.5, 2.0, 0.5),
        },
    )
    start, goal = [-4.0, 0.0], [4.0, 0.0]
    t = np.linspace(0.0, 1.0, CROSSING_FRAMES)
    robot_frames = np.stack([-4.0 + 8.0 * t, np.zeros_like(t)], axis=1)
    door_frames = np.stack([np.zeros_like(t), 2.0 * np.cos(2 * math.pi * DOOR_CYCLES * t)], axis=1)
    return Demo(
        "crossing",
        environment,
        QuerySet(queries=[Query(waypoints={0: np.array([start, goal])})]),
        MotionPath(configs={0: robot_frames}, obstacles={2: door_frames}),
    )


def all_demos() -> list[Demo]:
    return [narrow(), arm(), maze(), crossing()]


def write_demo(demo: Demo, folder: Path) -> list[Path]:
    """Write one demo into ``folder/<name>/``: its meshes, ``<name>.env``, ``<name>.query``
    and the ``<name>.path`` it comes with."""
    target = folder / demo.name
    target.mkdir(parents=True, exist_ok=True)
    written = []
    for name, mesh in demo.environment.meshes.items():
        byu.write(mesh, target / name)
        written.append(target / name)
    env.write(demo.environment, target / f"{demo.name}.env")
    query.write(demo.queries, target / f"{demo.name}.query", environment=demo.environment)
    written += [target / f"{demo.name}.env", target / f"{demo.name}.query"]
    if demo.path is not None:
        path_format.write(demo.path, target / f"{demo.name}.path", demo.environment)
        written.append(target / f"{demo.name}.path")
    return written


def write_demos(folder: Path) -> list[Path]:
    return [path for demo in all_demos() for path in write_demo(demo, folder)]
