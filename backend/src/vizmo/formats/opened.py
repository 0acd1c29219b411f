"""Which files a read opened. A reader that follows names to other files (an environment to
its meshes, a URDF to its meshes, an XML problem to its robot and environment files) notes
each file it opens, so that whoever keeps what was read knows which files it depends on."""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager
from contextvars import ContextVar

_opened: ContextVar[list[str] | None] = ContextVar("opened", default=None)


def note(path: str | os.PathLike[str]) -> None:
    """Note that ``path`` is being read (if anyone is recording)."""
    opened = _opened.get()
    if opened is not None:
        opened.append(os.path.abspath(os.fspath(path)))


@contextmanager
def recording() -> Iterator[list[str]]:
    """The absolute paths of the files read inside (in this thread), in the order read."""
    opened: list[str] = []
    token = _opened.set(opened)
    try:
        yield opened
    finally:
        _opened.reset(token)
