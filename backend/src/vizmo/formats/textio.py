"""Reading text files with clear errors, and writing files atomically."""

from __future__ import annotations

import os
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from vizmo.errors import FormatError
from vizmo.formats import opened

MAX_TEXT_BYTES = 2 * 1024**3


def decode(data: bytes, file: str | None = None) -> str:
    """Text of a file that must be text: UTF-8 (or Latin-1), no NUL bytes."""
    nul = data.find(b"\0")
    if nul >= 0:
        raise FormatError(
            "not a text file (NUL byte)", file=file, line=data.count(b"\n", 0, nul) + 1
        )
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        return data.decode("latin-1")


@contextmanager
def reading(name: str) -> Iterator[None]:
    """Reading file ``name``: an OSError becomes the FormatError that names the file."""
    opened.note(name)
    try:
        yield
    except IsADirectoryError:
        raise FormatError("is a directory, not a file", file=name) from None
    except FileNotFoundError:
        raise FormatError("no such file", file=name) from None
    except OSError as error:
        raise FormatError(f"cannot read: {error.strerror or error}", file=name) from None


def read_text(path: str | os.PathLike[str]) -> str:
    name = os.fspath(path)
    with reading(name):
        size = os.path.getsize(name)
        if size > MAX_TEXT_BYTES:
            raise FormatError(f"file too large ({size} bytes)", file=name)
        with open(name, "rb") as handle:
            data = handle.read()
    return decode(data, name)


def write_bytes_atomic(path: str | os.PathLike[str], data: bytes) -> None:
    """Write ``data`` to ``path`` so that readers see the old file or the new one, never half."""
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, temp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(temp, target)
    except BaseException:
        if os.path.exists(temp):
            os.unlink(temp)
        raise


def write_text_atomic(path: str | os.PathLike[str], text: str) -> None:
    write_bytes_atomic(path, text.encode("utf-8"))
