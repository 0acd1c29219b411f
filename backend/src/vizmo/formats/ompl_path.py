"""OMPL.app paths (``printAsMatrix`` rows): one state a line, ``x y z qx qy qz qw`` for
SE(3) and ``x y theta`` for SE(2).

An SE(3) path is a volumetric rotational robot's (x y z rx ry rz, Euler angles in radians as
in :mod:`vizmo.kinematics.rotations`), an SE(2) path a planar rotational robot's (x y
theta). Quaternions are normalized on reading (any non-zero one is a rotation); an SE(3)
path written and read back gives the same rotations to rounding, not bit for bit.
"""

from __future__ import annotations

import os

import numpy as np

from vizmo.errors import FormatError
from vizmo.formats.cfg import number_rows, token_error, token_lines
from vizmo.formats.numbers import fmt_all
from vizmo.formats.textio import read_text, write_text_atomic
from vizmo.kinematics.rotations import euler_to_quaternion, quaternion_to_euler
from vizmo.model import BaseMotion, BaseType, Body, Environment, MultiBody, MultiBodyKind, Path

SE2_WIDTH = 3
SE3_WIDTH = 7


def loads(text: str, file: str | None = None) -> Path:
    lines = token_lines(text)
    if not lines:
        raise FormatError(
            "no states",
            file=file,
            line=1,
            expected="x y theta or x y z qx qy qz qw",
            found="end of file",
        )
    width = len(lines[0])
    if width not in (SE2_WIDTH, SE3_WIDTH):
        raise token_error(
            lines[0][-1],
            "not an SE(2) or SE(3) state",
            "3 values (x y theta) or 7 (x y z qx qy qz qw)",
            file,
            found=f"{width} values",
        )
    states = number_rows(lines, width, "state values, as on the first line", file)
    if width == SE2_WIDTH:
        return Path(configs={0: states})
    quaternions = states[:, [6, 3, 4, 5]]
    sizes = np.abs(quaternions).max(axis=1)
    if (sizes == 0).any():
        line = lines[int(np.argmax(sizes == 0))]
        raise token_error(line[3], "zero quaternion", "a rotation qx qy qz qw", file)
    euler = quaternion_to_euler(quaternions / sizes[:, None])
    return Path(configs={0: np.column_stack([states[:, :3], euler])})


def read(path: str | os.PathLike[str]) -> Path:
    name = os.fspath(path)
    try:
        return loads(read_text(name), file=name)
    except FormatError as error:
        raise error.located(name) from None


def dumps(path: Path) -> str:
    """Robot 0's configurations as states: 6 DOFs as SE(3), 3 as SE(2)."""
    if set(path.configs) != {0}:
        raise ValueError("an OMPL.app path holds one robot's states (robot 0)")
    if path.obstacles:
        raise ValueError("an OMPL.app path holds no obstacle's motion: the path moves obstacles")
    configs = path.configs[0]
    if configs.shape[1] == 6:
        q = euler_to_quaternion(configs[:, 3:])
        states = np.column_stack([configs[:, :3], q[:, 1:], q[:, :1]])
    elif configs.shape[1] == SE2_WIDTH:
        states = configs
    else:
        raise ValueError("an OMPL.app path is SE(3) (6 DOFs) or SE(2) (3 DOFs)")
    return "".join(fmt_all(row) + "\n" for row in states)


def write(path: Path, target: str | os.PathLike[str]) -> None:
    write_text_atomic(target, dumps(path))


def state_space_environment(path: Path) -> Environment:
    """An environment of just the rigid robot whose DOF layout is the path's state space
    (SE(2): planar, SE(3): volumetric, both rotational): it tells the cfg writers which
    values are angles when a path is converted without an environment."""
    width = max((c.shape[1] for c in path.configs.values()), default=SE2_WIDTH)
    base = BaseType.PLANAR if width == SE2_WIDTH else BaseType.VOLUMETRIC
    body = Body(mesh="robot", base_type=base, base_motion=BaseMotion.ROTATIONAL)
    return Environment(multibodies=[MultiBody(kind=MultiBodyKind.ACTIVE, bodies=[body])])
