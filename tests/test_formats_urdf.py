"""URDF robots mapped onto our multibody model, checked against forward kinematics by hand."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from tests.samples_env import LINK_OBJ, TWO_LINK_URDF
from vizmo.errors import FormatError
from vizmo.formats import urdf
from vizmo.kinematics import body_transforms
from vizmo.kinematics.rotations import rigid_matrix
from vizmo.model import BaseType, JointKind, MultiBody, Recenter, Transform, dof_layout


def rot_x(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])


def rot_y(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, 0, s, 0], [0, 1, 0, 0], [-s, 0, c, 0], [0, 0, 0, 1.0]])


def rot_z(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])


def shift(x: float, y: float, z: float) -> np.ndarray:
    m = np.eye(4)
    m[:3, 3] = (x, y, z)
    return m


def urdf_origin(xyz: tuple[float, float, float], rpy: tuple[float, float, float]) -> np.ndarray:
    """URDF's origin: translate, then R = Rz(yaw) Ry(pitch) Rx(roll)."""
    product: np.ndarray = shift(*xyz) @ rot_z(rpy[2]) @ rot_y(rpy[1]) @ rot_x(rpy[0])
    return product


def matrix(transform: Transform) -> np.ndarray:
    return rigid_matrix(np.array(transform.position), np.array(transform.rotation))


def model_frames(robot: MultiBody, values: list[float]) -> list[np.ndarray]:
    """Body frames of the robot by the project's forward kinematics."""
    return list(body_transforms(robot, np.array([values], dtype=np.float64))[0])


@pytest.fixture
def two_link(tmp_path: Path) -> Path:
    (tmp_path / "two_link.urdf").write_text(TWO_LINK_URDF)
    (tmp_path / "link.obj").write_text(LINK_OBJ)
    return tmp_path / "two_link.urdf"


def test_two_link_robot_model(two_link: Path) -> None:
    environment = urdf.read(two_link)
    (robot,) = environment.multibodies
    assert robot.is_robot and environment.folder == str(two_link.parent)
    base, upper, _ = robot.bodies
    assert [b.mesh for b in robot.bodies] == [
        "two_link.urdf#base",
        "link.obj",
        "two_link.urdf#lower",
    ]
    assert [b.base_type for b in robot.bodies] == [BaseType.FIXED, BaseType.JOINT, BaseType.JOINT]
    assert [b.color for b in robot.bodies] == [(0, 0, 1, 1), (1, 0, 0, 1), None]
    assert all(b.recenter is Recenter.NONE for b in robot.bodies)
    assert (base.transform, upper.mass) == (Transform(), 2.0)
    shoulder, elbow = robot.joints
    assert (shoulder.kind, shoulder.limits) == (JointKind.REVOLUTE, [(-1.0, 1.5)])
    assert (elbow.kind, elbow.limits) == (JointKind.PRISMATIC, [(0.0, 0.3)])
    layout = dof_layout(robot)
    assert (layout.names, layout.lower, layout.upper) == (["j0", "j1"], [-1, 0], [1.5, 0.3])
    assert layout.angular == [True, False]
    assert sorted(environment.meshes) == sorted(b.mesh for b in robot.bodies)
    box = environment.meshes["two_link.urdf#base"]
    assert np.allclose(box.bounds, [[-0.1, -0.1, 0], [0.1, 0.1, 0.1]])
    assert np.allclose(environment.meshes["two_link.urdf#lower"].bounds[:, 2], [-0.2, 0.2])


@pytest.mark.parametrize("values", [(0.0, 0.0), (0.7, 0.1), (-1.0, 0.3), (1.5, 0.05)])
def test_forward_kinematics_match_the_urdf(two_link: Path, values: tuple[float, float]) -> None:
    (robot,) = urdf.read(two_link).multibodies
    q1, q2 = values
    upper_link = urdf_origin((0, 0, 0.1), (0, 0, 0.3)) @ rot_y(q1)
    axis = np.array([0.6, 0.0, 0.8])
    lower_link = upper_link @ urdf_origin((0, 0, 0.5), (0.1, 0.2, 0)) @ shift(*(axis * q2))
    upper_visual = upper_link @ urdf_origin((0, 0, 0.25), (0, 0.5, 0))
    base, upper, lower = model_frames(robot, [q1, q2])
    assert np.allclose(base, np.eye(4), atol=1e-12)
    assert np.allclose(upper, upper_visual, atol=1e-12)
    assert np.allclose(lower, lower_link, atol=1e-12)


def test_forward_kinematics_match_yourdfpy(two_link: Path) -> None:
    import yourdfpy

    reference = yourdfpy.URDF.load(str(two_link), load_meshes=False)
    reference.update_cfg(np.array([0.4, 0.2]))
    (robot,) = urdf.read(two_link).multibodies
    frames = model_frames(robot, [0.4, 0.2])
    visual = urdf_origin((0, 0, 0.25), (0, 0.5, 0))
    assert np.allclose(frames[1] @ np.linalg.inv(visual), reference.get_transform("upper"))
    assert np.allclose(frames[2], reference.get_transform("lower"))


def test_free_base(two_link: Path) -> None:
    (robot,) = urdf.read(two_link, load_geometry=False, base_type=BaseType.VOLUMETRIC).multibodies
    assert dof_layout(robot).size == 6 + 2


ROBOT = """<robot name="r">
  <link name="a"/>
  <link name="b"><visual><geometry><mesh filename="{mesh}" {scale}/></geometry></visual></link>
  <joint name="j" type="{kind}">
    <parent link="a"/><child link="{child}"/>{extra}
  </joint>
</robot>
"""


def write_robot(folder: Path, **fields: str) -> Path:
    values = {"mesh": "link.obj", "scale": "", "kind": "continuous", "child": "b", "extra": ""}
    values.update(fields)
    (folder / "link.obj").write_text(LINK_OBJ)
    path = folder / "r.urdf"
    path.write_text(ROBOT.format(**values))
    return path


def test_continuous_fixed_and_scaled(tmp_path: Path) -> None:
    (robot,) = urdf.read(write_robot(tmp_path)).multibodies
    assert robot.joints[0].limits == [(-math.pi, math.pi)]
    (robot,) = urdf.read(write_robot(tmp_path, kind="fixed")).multibodies
    assert robot.joints[0].kind is JointKind.NONACTUATED and robot.joints[0].limits == []
    environment = urdf.read(write_robot(tmp_path, scale='scale="2 2 2"'))
    assert environment.multibodies[0].bodies[1].mesh == "r.urdf#b"
    assert np.allclose(environment.meshes["r.urdf#b"].bounds[1], [2, 0.2, 0.2])


def test_joint_axes_are_normalized(tmp_path: Path) -> None:
    long = urdf.read(write_robot(tmp_path, kind="prismatic", extra='<axis xyz="0 0 2"/>'))
    unit = urdf.read(write_robot(tmp_path, kind="prismatic", extra='<axis xyz="0 0 1"/>'))
    frames = [model_frames(e.multibodies[0], [0.5])[1] for e in (long, unit)]
    assert np.allclose(frames[0], frames[1]) and np.allclose(frames[0][:3, 3], [0, 0, 0.5])


def test_package_urls_resolve_above_the_urdf(tmp_path: Path) -> None:
    (tmp_path / "pkg" / "urdf").mkdir(parents=True)
    (tmp_path / "pkg" / "meshes").mkdir()
    write_robot(tmp_path / "pkg" / "meshes", mesh="package://pkg/meshes/link.obj")
    path = tmp_path / "pkg" / "urdf" / "r.urdf"
    (tmp_path / "pkg" / "meshes" / "r.urdf").rename(path)
    environment = urdf.read(path)
    assert environment.multibodies[0].bodies[1].mesh == "../meshes/link.obj"
    assert len(environment.meshes["../meshes/link.obj"].faces) == 12


@pytest.mark.parametrize(
    ("fields", "message", "line"),
    [
        ({"kind": "floating"}, "'floating' joints are not supported", 4),
        ({"child": "c"}, "names no link 'c'", 4),
        ({"child": "a"}, "loop", 2),
        ({"extra": '</joint><joint name="k" type="fixed"><parent link="b"/><child link="a"/>'},
         "one root link", None),
        ({"extra": '<axis xyz="0 0 0"/>'}, "no axis direction", 4),
        ({"extra": '<origin xyz="0 nan 0"/>'}, "origin", 4),
        ({"kind": "revolute", "extra": '<limit lower="1" upper="0" effort="1" velocity="1"/>'},
         "bad limit", 4),
        ({"mesh": "missing.obj"}, "no such file", 3),
    ],
)  # fmt: skip
def test_urdf_errors(
    tmp_path: Path, fields: dict[str, str], message: str, line: int | None
) -> None:
    path = write_robot(tmp_path, **fields)
    with pytest.raises(FormatError) as caught:
        urdf.read(path)
    assert message in str(caught.value)
    assert (caught.value.file, caught.value.line) == (str(path), line)


@pytest.mark.parametrize(
    "text",
    [
        "",
        "<robot",
        "<world/>",
        '<?xml version="1.0"?><!DOCTYPE r [<!ENTITY e "x">]><robot name="&e;"/>',
        '<robot name="r"><link/></robot>',
        '<robot name="r"><link name="a"><visual><geometry/></visual></link></robot>',
    ],
)
def test_bad_files_are_format_errors(tmp_path: Path, text: str) -> None:
    path = tmp_path / "bad.urdf"
    path.write_text(text)
    with pytest.raises(FormatError) as caught:
        urdf.read(path)
    assert caught.value.file == str(path)
