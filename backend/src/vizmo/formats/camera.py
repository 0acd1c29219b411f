"""Camera views (``.camera``, formats.md 1.8): a ``Camera Configuration: Eye, At, Up`` line,
then the three vectors ``x y z`` (eye position, look-at point, up direction).

The header's words are matched case-insensitively, its colon and commas optional. A view
needs a non-zero up vector and an eye away from the point it looks at.
"""

from __future__ import annotations

import os

from vizmo.errors import FormatError
from vizmo.formats.numbers import fmt_all
from vizmo.formats.textio import read_text, write_text_atomic
from vizmo.formats.tokens import TokenStream
from vizmo.model import CameraView
from vizmo.model.camera import Vec3, camera_problem

HEADER = "Camera Configuration: Eye, At, Up"
_WORDS = ["camera", "configuration", "eye", "at", "up"]


def _vector(stream: TokenStream, what: str) -> Vec3:
    x, y, z = stream.numbers(3, f"the {what} vector's coordinate")
    return x, y, z


def loads(text: str, file: str | None = None) -> CameraView:
    stream = TokenStream.from_text(text, file)
    for word in _WORDS:
        token = stream.next(repr(HEADER))
        if token.text.lower().rstrip(":,") != word:
            raise stream.error("not a camera file", repr(HEADER), token)
    first = stream.peek()
    eye, at, up = _vector(stream, "eye"), _vector(stream, "at"), _vector(stream, "up")
    if not stream.at_end:
        raise stream.error("unexpected token after the up vector", "end of file")
    problem = camera_problem(eye, at, up)
    if problem is not None:
        raise stream.error(problem, "eye != at and a non-zero up vector", first)
    return CameraView(eye=eye, at=at, up=up)


def read(path: str | os.PathLike[str]) -> CameraView:
    name = os.fspath(path)
    try:
        return loads(read_text(name), file=name)
    except FormatError as error:
        raise error.located(name) from None


def dumps(camera: CameraView) -> str:
    vectors = [fmt_all(list(v)) for v in (camera.eye, camera.at, camera.up)]
    return "".join(line + "\n" for line in [HEADER, *vectors])


def write(camera: CameraView, path: str | os.PathLike[str]) -> None:
    write_text_atomic(path, dumps(camera))
