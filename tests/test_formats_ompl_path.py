"""OMPL.app path files: SE(2) and SE(3) states to configurations and back."""

from __future__ import annotations

import math
import pathlib

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from tests.samples_cfg import OMPL_SE2_PATH, OMPL_SE3_PATH
from vizmo.errors import FormatError
from vizmo.formats import ompl_path
from vizmo.kinematics.rotations import euler_to_matrix
from vizmo.model import Path


def test_se2_states_are_planar_configurations() -> None:
    result = ompl_path.loads(OMPL_SE2_PATH)
    assert result.configs[0].tolist() == [[0, 0, 0], [1, 0.5, 0.785], [2, 1, 1.57]]
    assert ompl_path.dumps(result) == OMPL_SE2_PATH


def test_se3_quaternions_become_euler_angles() -> None:
    configs = ompl_path.loads(OMPL_SE3_PATH).configs[0]
    assert configs.shape == (3, 6)
    assert np.allclose(configs[1], [1, 2, 3, 0, 0, math.pi / 2])
    assert np.allclose(euler_to_matrix(configs[2, 3:]), [[0, 0, 1], [1, 0, 0], [0, 1, 0]])


def test_se3_written_as_x_y_z_qx_qy_qz_qw() -> None:
    text = ompl_path.dumps(Path(configs={0: np.array([[1.0, 2, 3, 0, 0, math.pi / 2]])}))
    values = [float(v) for v in text.split()]
    assert np.allclose(values, [1, 2, 3, 0, 0, math.sqrt(0.5), math.sqrt(0.5)])


def test_unnormalized_quaternions_are_normalized() -> None:
    configs = ompl_path.loads("0 0 0 0 0 2 2\n").configs[0]
    assert np.allclose(configs, [[0, 0, 0, 0, 0, math.pi / 2]])


QUATERNIONS = arrays(np.float64, (4, 4), elements=st.floats(-1, 1)).filter(
    lambda q: bool((np.linalg.norm(q, axis=1) > 0.1).all())
)


@given(QUATERNIONS)
def test_se3_round_trip_keeps_the_rotations(quaternions: np.ndarray) -> None:
    """To 1e-7: at gimbal lock (ry = +-pi/2) the Euler angles lose half the digits."""
    states = np.column_stack([np.arange(12.0).reshape(4, 3), quaternions])
    text = "".join(" ".join(repr(v) for v in row) + "\n" for row in states.tolist())
    once = ompl_path.loads(text)
    again = ompl_path.loads(ompl_path.dumps(once))
    assert np.allclose(
        euler_to_matrix(again.configs[0][:, 3:]), euler_to_matrix(once.configs[0][:, 3:]), atol=1e-7
    )
    assert np.array_equal(again.configs[0][:, :3], once.configs[0][:, :3])


@pytest.mark.parametrize(
    ("text", "line", "message"),
    [
        ("", 1, "no states"),
        ("1 2 3 4\n", 1, "not an SE"),
        ("1 2 3\n1 2\n", 2, "wrong number of state values"),
        ("1 2 3\n1 x 3\n", 2, "bad number"),
        ("0 0 0 0 0 0 1\n0 0 0 0 0 0 0\n", 2, "zero quaternion"),
    ],
)
def test_errors_say_where(text: str, line: int, message: str) -> None:
    with pytest.raises(FormatError, match=message) as error:
        ompl_path.loads(text, file="p.txt")
    assert (error.value.file, error.value.line) == ("p.txt", line)


def test_paths_ompl_cannot_hold() -> None:
    with pytest.raises(ValueError, match="SE"):
        ompl_path.dumps(Path(configs={0: np.zeros((2, 4))}))
    with pytest.raises(ValueError, match="one robot"):
        ompl_path.dumps(Path(configs={0: np.zeros((2, 3)), 1: np.zeros((2, 3))}))


def test_read_and_write_files(tmp_path: pathlib.Path) -> None:
    (tmp_path / "se2.txt").write_text(OMPL_SE2_PATH)
    result = ompl_path.read(tmp_path / "se2.txt")
    ompl_path.write(result, tmp_path / "copy.txt")
    assert (tmp_path / "copy.txt").read_text() == OMPL_SE2_PATH
    with pytest.raises(FormatError) as error:
        ompl_path.read(tmp_path / "missing.txt")
    assert error.value.file == str(tmp_path / "missing.txt")
