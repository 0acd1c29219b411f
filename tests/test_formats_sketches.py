"""``.pathmap`` and ``.userpath`` sketch files: types, validity, points, round trips."""

from __future__ import annotations

import pathlib

import numpy as np
import pytest
from hypothesis import given

from tests.samples_vizmo import PATHMAP, USERPATH
from tests.strategies_vizmo import point_arrays, sketch_sets
from vizmo.errors import FormatError
from vizmo.formats import sketches
from vizmo.model import Sketch, SketchFormat, SketchInput, SketchSet


def test_pathmap_paths() -> None:
    found = sketches.loads(PATHMAP)
    mouse, camera = found.paths
    assert (mouse.input, mouse.valid, camera.input, camera.valid) == (
        SketchInput.MOUSE,
        True,
        SketchInput.CAMERA_PATH,
        False,
    )
    assert mouse.points.tolist() == [[-4.5, -4.5, 0], [0, 0, 0], [4.5, 4.5, 0]]
    assert camera.points.shape == (2, 3)
    assert found.point_count == 5
    assert sketches.dumps(found) == PATHMAP


def test_userpath_is_one_valid_mouse_path() -> None:
    found = sketches.loads(USERPATH)
    assert found.format is SketchFormat.USERPATH
    (only,) = found.paths
    assert (only.input, only.valid, only.points[1].tolist()) == (
        SketchInput.MOUSE,
        True,
        [0, 0.5, 0],
    )
    assert sketches.dumps(found) == USERPATH
    as_pathmap = sketches.dumps(found, SketchFormat.PATHMAP)
    assert sketches.loads(as_pathmap) == found


def test_userpath_holds_one_path() -> None:
    with pytest.raises(ValueError, match="one path"):
        sketches.dumps(sketches.loads(PATHMAP), SketchFormat.USERPATH)


def test_keywords_are_case_insensitive() -> None:
    text = "#####pathsfile#####\nnumpaths 1\ntype haptic\nvalidity 0\nnumpoints 1\n1 2 3\n"
    (only,) = sketches.loads(text).paths
    assert (only.input, only.valid, only.points.tolist()) == (
        SketchInput.HAPTIC,
        False,
        [[1, 2, 3]],
    )


@pytest.mark.parametrize(
    ("text", "line", "column", "message"),
    [
        ("NumPaths 1\n", 1, 1, "not a sketch file"),
        ("", 1, None, "not a sketch file"),
        (PATHMAP.replace("NumPaths 2", "NumPaths 2000000"), 2, 10, "ends before its 2000000 paths"),
        (PATHMAP.replace("NumPoints 3", "NumPoints 99"), 5, 11, "ends before its 99 points"),
        (PATHMAP.replace("Type Mouse", "Type Pen"), 3, 6, "unexpected token"),
        (PATHMAP.replace("Validity 1", "Validity 2"), 4, 10, "out of range"),
        (PATHMAP.replace("0 1 9.5", "0 1 NaN"), 13, 5, "bad number"),
        (PATHMAP + "junk\n", 14, 1, "after the last path"),
        (USERPATH.replace("1\n3", "2\n3"), 2, 1, "out of range"),
        (USERPATH.replace("4.5 4.5 0", "4.5 4.5"), 3, 1, "ends before its 3 points"),
    ],
)
def test_errors_say_where(text: str, line: int, column: int | None, message: str) -> None:
    with pytest.raises(FormatError, match=message) as error:
        sketches.loads(text, file="x.pathmap")
    assert (error.value.file, error.value.line, error.value.column) == ("x.pathmap", line, column)


def test_model_refuses_bad_points() -> None:
    with pytest.raises(ValueError, match=r"\(n, 3\)"):
        Sketch(points=np.zeros((2, 2)))
    with pytest.raises(ValueError, match="finite"):
        Sketch(points=np.array([[0, 0, np.inf]]))


def test_write_picks_the_kind_by_extension(tmp_path: pathlib.Path) -> None:
    found = sketches.loads(PATHMAP)
    single = SketchSet(paths=found.paths[:1])
    sketches.write(single, tmp_path / "one.userpath")
    assert (tmp_path / "one.userpath").read_text().startswith("Workspace Path\n1\n3\n")
    sketches.write(sketches.read(tmp_path / "one.userpath"), tmp_path / "out" / "one.pathmap")
    assert sketches.read(tmp_path / "out" / "one.pathmap") == single
    sketches.write(found, tmp_path / "any.txt")
    assert (tmp_path / "any.txt").read_text() == PATHMAP
    with pytest.raises(FormatError, match="no such file"):
        sketches.read(tmp_path / "missing.pathmap")


@given(sketch_sets())
def test_pathmap_round_trip(model: SketchSet) -> None:
    text = sketches.dumps(model)
    once = sketches.loads(text)
    assert once == model
    assert sketches.dumps(once) == text


@given(point_arrays(8))
def test_userpath_round_trip(points: np.ndarray) -> None:
    model = SketchSet(paths=[Sketch(points=points)], format=SketchFormat.USERPATH)
    text = sketches.dumps(model)
    once = sketches.loads(text)
    assert once == model and once.format is SketchFormat.USERPATH
    assert sketches.dumps(once) == text
