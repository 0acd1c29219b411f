"""Configuration lines: units, robot-index detection, PMPL's layout, precise errors."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from tests.samples_cfg import arm_environment, planar_environment, volumetric_environment
from vizmo.errors import FormatError
from vizmo.formats.cfg import (
    CfgLineReader,
    CfgUnits,
    angle_factor,
    detect_indexed,
    format_cfgs,
    group_by_robot,
    interleave,
    token_lines,
)
from vizmo.model import robot_layouts

FINITE = st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False)


def test_angle_factors() -> None:
    assert angle_factor(indexed=True) == math.pi
    assert angle_factor(indexed=False) == 2 * math.pi


def test_units_convert_only_angles() -> None:
    units = CfgUnits(planar_environment())
    model = units.to_model([[1.0, 2.0, 0.5]], robot=0, indexed=True)
    assert model.tolist() == [[1.0, 2.0, math.pi / 2]]
    legacy = units.to_model([[1.0, 2.0, 0.25]], robot=0, indexed=False)
    assert legacy.tolist() == [[1.0, 2.0, math.pi / 2]]
    assert units.to_file(model, robot=0, indexed=True).tolist() == [[1.0, 2.0, 0.5]]


def test_arm_units_revolute_is_angle_prismatic_is_length() -> None:
    units = CfgUnits(arm_environment())
    assert units.dofs(0) == 2
    model = units.to_model([[0.5, 0.5]], robot=0, indexed=True)
    assert model.tolist() == [[math.pi / 2, 0.5]]


def test_without_layouts_values_pass_unconverted() -> None:
    units = CfgUnits()
    assert not units.known
    assert units.dofs(0) is None
    assert units.to_model([[0.5, 0.25]], 3, indexed=True).tolist() == [[0.5, 0.25]]
    assert units.to_file([[0.5, 0.25]], 3, indexed=False).tolist() == [[0.5, 0.25]]


def test_layout_sources() -> None:
    layout = robot_layouts(planar_environment())[0]
    shared = CfgUnits(layout)
    assert shared.dofs(7) == 3
    assert shared.robot_count is None
    per_robot = CfgUnits([layout, robot_layouts(volumetric_environment())[0]])
    assert (per_robot.dofs(0), per_robot.dofs(1), per_robot.dofs(2)) == (3, 6, None)
    assert CfgUnits(planar_environment(robots=2)).robot_count == 2


def test_width_mismatch_when_writing_is_a_value_error() -> None:
    with pytest.raises(ValueError, match="3 DOFs"):
        CfgUnits(planar_environment()).to_file([[1.0, 2.0]], robot=0, indexed=True)
    with pytest.raises(ValueError, match="no such robot"):
        CfgUnits(planar_environment()).to_file([[1.0, 2.0, 3.0]], robot=1, indexed=True)


def test_format_is_pmpl_layout() -> None:
    assert format_cfgs([[1.0, -0.5]], robot=0) == [
        "   0 1.00000000000000000e+00 -5.00000000000000000e-01"
    ]
    assert format_cfgs([[0.25]], robot=None) == ["2.50000000000000000e-01"]
    assert format_cfgs([[0.0], [1.0]], robot=12) == [
        "  12 0.00000000000000000e+00",
        "  12 1.00000000000000000e+00",
    ]


def _read_back(model: np.ndarray, units: CfgUnits, indexed: bool) -> np.ndarray:
    lines = format_cfgs(units.to_file(model, 0, indexed), 0 if indexed else None)
    reader = CfgLineReader(units, indexed)
    return group_by_robot([reader.parse(t) for t in token_lines("\n".join(lines))], units, indexed)[
        0
    ]


@given(arrays(np.float64, st.tuples(st.integers(1, 5), st.just(3)), elements=FINITE))
def test_values_read_from_a_file_write_back_exactly(file_values: np.ndarray) -> None:
    units = CfgUnits(planar_environment())
    for indexed in (True, False):
        model = units.to_model(file_values, 0, indexed)
        assert np.array_equal(_read_back(model, units, indexed), model)


@given(arrays(np.float64, st.tuples(st.integers(1, 5), st.just(3)), elements=FINITE))
def test_any_model_values_settle_after_one_write(model: np.ndarray) -> None:
    units = CfgUnits(planar_environment())
    for indexed in (True, False):
        once = _read_back(model, units, indexed)
        assert np.allclose(once, model, rtol=1e-15, atol=1e-300)
        assert np.array_equal(_read_back(once, units, indexed), once)


def test_detect_index_by_integer_literals() -> None:
    assert detect_indexed(token_lines("0 1.5 2\n0 -1 3.5\n"), CfgUnits())
    assert not detect_indexed(token_lines("0 1.5 2\n0.5 -1 3.5\n"), CfgUnits())
    assert not detect_indexed(token_lines("1\n"), CfgUnits())


def test_detect_index_by_known_width() -> None:
    units = CfgUnits(planar_environment())
    assert detect_indexed(token_lines("0 1 2 3\n"), units)
    assert not detect_indexed(token_lines("0 1 2\n"), units)
    assert not detect_indexed(token_lines("4 5 6\n4 5 6\n"), units)


def test_reader_errors_point_at_the_token() -> None:
    units = CfgUnits(planar_environment())
    reader = CfgLineReader(units, indexed=True, file="q")
    with pytest.raises(FormatError) as error:
        reader.parse(token_lines("  x 1 2 3")[0])
    assert (error.value.line, error.value.column, error.value.found) == (1, 3, "x")
    with pytest.raises(FormatError, match="no such robot") as error:
        reader.parse(token_lines("1 1 2 3")[0])
    assert error.value.expected == "a robot index below 1"
    with pytest.raises(FormatError, match="bad number") as error:
        reader.parse(token_lines("0 1 nan 3")[0])
    assert error.value.column == 5
    with pytest.raises(FormatError, match="out of range"):
        reader.parse(token_lines("0 1 1e999 3")[0])
    with pytest.raises(FormatError, match="wrong number") as error:
        reader.parse(token_lines("0 1 2 3 4")[0])
    assert (error.value.column, error.value.found) == (9, "4 values")


def test_reader_keeps_each_robot_to_its_first_width() -> None:
    reader = CfgLineReader(CfgUnits(), indexed=True)
    reader.parse(token_lines("0 1 2")[0])
    reader.parse(token_lines("1 1 2 3 4")[0])
    with pytest.raises(FormatError, match="2 values for robot 0"):
        reader.parse(token_lines("0 1 2 3")[0])
    with pytest.raises(FormatError, match="1 values for robot 2"):
        reader.parse(token_lines("2")[0])


def test_interleave_frames_by_robot() -> None:
    lines = interleave(
        {1: np.array([[1.0], [2.0]]), 0: np.array([[0.0], [0.5], [9.0]])}, CfgUnits(), True
    )
    assert [line.split()[0] for line in lines] == ["0", "1", "0", "1", "0"]
