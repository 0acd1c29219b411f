"""``.camera`` files: eye, at and up, validation, round trips."""

from __future__ import annotations

import pathlib

import pytest
from hypothesis import given

from tests.samples_vizmo import CAMERA
from tests.strategies_vizmo import cameras
from vizmo.errors import FormatError
from vizmo.formats import camera
from vizmo.model import CameraView


def test_sample_vectors() -> None:
    view = camera.loads(CAMERA)
    assert (view.eye, view.at, view.up) == ((0, -20, 15), (0, 0, 0), (0, 0, 1))
    assert camera.dumps(view) == CAMERA


def test_header_punctuation_and_case_are_loose() -> None:
    view = camera.loads("camera configuration eye at up 1 2 3 4 5 6 0 1 0")
    assert view == CameraView(eye=(1, 2, 3), at=(4, 5, 6), up=(0, 1, 0))


@pytest.mark.parametrize(
    ("text", "line", "column", "message"),
    [
        ("Camera View: Eye, At, Up\n0 0 1\n0 0 0\n0 1 0\n", 1, 8, "not a camera file"),
        ("", 1, None, "unexpected end of file"),
        (CAMERA.replace("0 0 1\n", "0 0 0\n"), 2, 1, "up vector is zero"),
        (CAMERA.replace("0 -20 15", "0 0 0"), 2, 1, "eye is at the point"),
        (CAMERA.replace("15", "nan"), 2, 7, "bad number"),
        (CAMERA.replace("15", "1e999"), 2, 7, "out of range"),
        (CAMERA + "1\n", 5, 1, "unexpected token"),
        (CAMERA.replace("0 0 1\n", "0 0\n"), 4, None, "unexpected end of file"),
    ],
)
def test_errors_say_where(text: str, line: int, column: int | None, message: str) -> None:
    with pytest.raises(FormatError, match=message) as error:
        camera.loads(text, file="x.camera")
    assert (error.value.file, error.value.line, error.value.column) == ("x.camera", line, column)


def test_model_refuses_bad_views() -> None:
    with pytest.raises(ValueError, match="up vector"):
        CameraView(eye=(0, 0, 1), at=(0, 0, 0), up=(0, 0, 0))


def test_read_and_write_files(tmp_path: pathlib.Path) -> None:
    source = tmp_path / "a.camera"
    source.write_text(CAMERA)
    target = tmp_path / "out" / "b.camera"
    camera.write(camera.read(source), target)
    assert target.read_text() == CAMERA
    with pytest.raises(FormatError, match="is a directory"):
        camera.read(tmp_path)


@given(cameras())
def test_round_trip(view: CameraView) -> None:
    text = camera.dumps(view)
    once = camera.loads(text)
    assert once == view
    assert camera.dumps(once) == text
