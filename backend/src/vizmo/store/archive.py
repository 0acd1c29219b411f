"""Zip archives in and out: a whole workspace exported, or a folder of files (an
environment with its meshes) uploaded in one piece. Reading is defensive: names are checked
like any upload, symlinks and special files are refused, and the entry count and unpacked
size are bounded before anything is decompressed (zip bombs)."""

from __future__ import annotations

import io
import stat
import zipfile
import zlib

from vizmo.store.errors import InvalidInputError
from vizmo.store.names import workspace_path

MAX_ENTRIES = 10_000
ENCRYPTED = 0x1
"""The general-purpose flag bit of an encrypted entry."""
COMPRESSIONS = frozenset(
    {zipfile.ZIP_STORED, zipfile.ZIP_DEFLATED, zipfile.ZIP_BZIP2, zipfile.ZIP_LZMA}
)


def read_zip(data: bytes, *, max_total: int, name: str = "archive") -> list[tuple[str, bytes]]:
    """The files of a zip as (workspace path, content); directories are skipped."""
    try:
        archive = zipfile.ZipFile(io.BytesIO(data))
    except zipfile.BadZipFile as error:
        raise InvalidInputError(f"{name}: not a zip archive ({error})", file=name) from error
    with archive:
        entries = [entry for entry in archive.infolist() if not entry.is_dir()]
        if len(entries) > MAX_ENTRIES:
            raise InvalidInputError(f"{name}: more than {MAX_ENTRIES} files", file=name)
        total = sum(entry.file_size for entry in entries)
        if total > max_total:
            raise InvalidInputError(
                f"{name}: unpacks to {total} bytes, over the limit of {max_total}", file=name
            )
        files: dict[str, bytes] = {}
        for entry in entries:
            mode = entry.external_attr >> 16
            # Only the file-type bits count: zipfile.writestr (write_zip too) leaves them unset.
            if stat.S_IFMT(mode) and not stat.S_ISREG(mode):
                kind = "a symlink" if stat.S_ISLNK(mode) else "not a regular file"
                raise InvalidInputError(f"{name}: {entry.filename!r} is {kind}", file=name)
            if entry.flag_bits & ENCRYPTED:
                raise InvalidInputError(f"{name}: {entry.filename!r} is encrypted", file=name)
            if entry.compress_type not in COMPRESSIONS:
                raise InvalidInputError(
                    f"{name}: {entry.filename!r} uses an unsupported compression "
                    f"({entry.compress_type})",
                    file=name,
                )
            path = workspace_path(entry.filename)
            if path in files:
                raise InvalidInputError(f"{name}: {path!r} appears twice", file=name)
            try:
                content = _bounded_read(archive, entry)
            except (zipfile.BadZipFile, zlib.error, OSError, EOFError) as error:
                raise InvalidInputError(
                    f"{name}: cannot unpack {path!r}: {error}", file=name
                ) from error
            files[path] = content
    return list(files.items())


def _bounded_read(archive: zipfile.ZipFile, entry: zipfile.ZipInfo) -> bytes:
    """The entry's bytes, refusing more than its header declared (a lying header would
    otherwise get past the size check)."""
    with archive.open(entry) as stream:
        content = stream.read(entry.file_size + 1)
    if len(content) > entry.file_size:
        raise InvalidInputError(f"{entry.filename!r} unpacks to more than its declared size")
    return content


def write_zip(files: list[tuple[str, bytes]]) -> bytes:
    out = io.BytesIO()
    with zipfile.ZipFile(out, "w", compression=zipfile.ZIP_DEFLATED) as archive:
        for path, content in files:
            archive.writestr(path, content)
    return out.getvalue()
