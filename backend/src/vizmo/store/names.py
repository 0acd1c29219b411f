"""File names inside a workspace: POSIX relative paths, checked before anything is stored, so
no upload, save or archive entry can point outside its workspace."""

from __future__ import annotations

import unicodedata

from vizmo.store.errors import InvalidInputError

MAX_PATH = 1024
MAX_PART = 255


def workspace_path(raw: str) -> str:
    """The normalized path for ``raw`` (backslashes become slashes, ``.`` parts and repeated
    slashes go); refuses absolute paths, drive letters, ``..``, control characters and
    over-long names."""
    if not isinstance(raw, str) or not raw.strip():
        raise InvalidInputError("a file name must not be empty", name=raw)
    text = unicodedata.normalize("NFC", raw.replace("\\", "/"))
    if text.startswith("/"):
        raise InvalidInputError(f"absolute file names are not allowed: {raw!r}", name=raw)
    parts = [part for part in text.split("/") if part not in ("", ".")]
    if not parts:
        raise InvalidInputError(f"not a file name: {raw!r}", name=raw)
    if len(parts[0]) >= 2 and parts[0][1] == ":" and parts[0][0].isalpha():
        raise InvalidInputError(f"drive letters are not allowed: {raw!r}", name=raw)
    for part in parts:
        if part == "..":
            raise InvalidInputError(f"'..' is not allowed in file names: {raw!r}", name=raw)
        if any(unicodedata.category(c) == "Cc" for c in part):
            raise InvalidInputError(f"control characters are not allowed: {raw!r}", name=raw)
        if len(part.encode()) > MAX_PART:
            raise InvalidInputError(f"a name part is longer than {MAX_PART} bytes", name=raw)
        if part != part.strip():
            raise InvalidInputError(f"names must not start or end with spaces: {raw!r}", name=raw)
    path = "/".join(parts)
    if len(path.encode()) > MAX_PATH:
        raise InvalidInputError(f"the file name is longer than {MAX_PATH} bytes", name=raw)
    return path


def folder_of(path: str) -> str:
    return path.rpartition("/")[0]
