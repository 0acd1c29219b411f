"""The store below the API: the migration makes exactly the tables' schema (SQLite and
PostgreSQL), file names are normalized or refused, blobs are stored once and atomically, and
zips are read defensively."""

from __future__ import annotations

import io
import stat
import struct
import threading
import unicodedata
import zipfile
from pathlib import Path

import pytest
from alembic.autogenerate import compare_metadata
from alembic.migration import MigrationContext
from alembic.script import ScriptDirectory
from hypothesis import given
from hypothesis import strategies as st
from sqlalchemy import inspect, select

from tests import api_support
from tests.api_support import zip_of
from vizmo.store import accounts, archive
from vizmo.store.blobs import BlobStore
from vizmo.store.database import Database, alembic_config, sqlite_url
from vizmo.store.errors import InvalidInputError
from vizmo.store.names import MAX_PART, MAX_PATH, workspace_path
from vizmo.store.tables import Base, User

database_url = api_support.database_url


@pytest.fixture
def database(tmp_path: Path, database_url: str | None):
    db = Database(database_url or sqlite_url(tmp_path))
    yield db
    db.dispose()


def differences(db: Database) -> list[object]:
    with db.engine.connect() as connection:
        context = MigrationContext.configure(
            connection, opts={"compare_type": True, "compare_server_default": True}
        )
        found: list[object] = compare_metadata(context, Base.metadata)
        return found


def current_revision(db: Database) -> str | None:
    with db.engine.connect() as connection:
        return MigrationContext.configure(connection).get_current_revision()


def test_migration_creates_exactly_the_tables(database: Database) -> None:
    assert inspect(database.engine).get_table_names() == []
    database.migrate()
    assert differences(database) == []
    tables = set(inspect(database.engine).get_table_names())
    assert tables == set(Base.metadata.tables) | {"alembic_version"}
    head = ScriptDirectory.from_config(alembic_config(database.url)).get_current_head()
    assert current_revision(database) == head


def test_migrating_twice_changes_nothing(database: Database) -> None:
    database.migrate()
    with database.write() as session:
        accounts.create_user(session, "kept", "a long password")
    schema = {
        table: inspect(database.engine).get_columns(table)
        for table in inspect(database.engine).get_table_names()
    }
    database.migrate()
    after = {
        table: inspect(database.engine).get_columns(table)
        for table in inspect(database.engine).get_table_names()
    }
    assert repr(after) == repr(schema)
    assert differences(database) == []
    with database.read() as session:
        assert session.scalars(select(User.username)).all() == ["kept"]


@pytest.mark.parametrize(
    ("raw", "normal"),
    [
        ("a.txt", "a.txt"),
        ("dir/sub/file.env", "dir/sub/file.env"),
        ("a//b///c", "a/b/c"),
        ("./a/./b/.", "a/b"),
        ("a\\b\\c.txt", "a/b/c.txt"),
        ("dir/", "dir"),
        ("e\u0301.txt", "\u00e9.txt"),
        ("with space/x y.txt", "with space/x y.txt"),
        ("...", "..."),
        ("a..b/..c", "a..b/..c"),
        ("ab:c", "ab:c"),
    ],
)
def test_names_are_normalized(raw: str, normal: str) -> None:
    assert workspace_path(raw) == normal


@pytest.mark.parametrize(
    "raw",
    [
        "",
        "   ",
        ".",
        "./",
        "//",
        "..",
        "../x",
        "a/../b",
        "a/../../b",
        "a/b/..",
        "/etc/passwd",
        "//server/share",
        "\\\\server\\share",
        "\\x",
        "C:\\x",
        "c:x",
        "C:/x",
        "a\\..\\..\\b",
        "x\x00y",
        "x\ny",
        "x\ty",
        "x\x1b[31m",
        "x\x7f",
        "x\x85y",
        " lead",
        "trail ",
        "dir /x",
        "a/" + "b" * (MAX_PART + 1),
        "a/" + "\u00e9" * (MAX_PART // 2 + 1),
        "/".join(["abcdefghi"] * (MAX_PATH // 10 + 1)),
    ],
)
def test_hostile_names_are_refused(raw: str) -> None:
    with pytest.raises(InvalidInputError):
        workspace_path(raw)


PATHS = st.lists(
    st.one_of(
        st.sampled_from(["", ".", "..", "a", "b.txt", " ", "C:", "c", "\u00e9", "e\u0301"]),
        st.text(max_size=8),
    ),
    max_size=6,
).flatmap(lambda parts: st.sampled_from(["/", "\\", "//"]).map(lambda sep: sep.join(parts)))


@given(st.one_of(PATHS, st.text(max_size=40)))
def test_accepted_names_are_safe_and_normal(raw: str) -> None:
    try:
        path = workspace_path(raw)
    except InvalidInputError:
        return
    parts = path.split("/")
    assert ".." not in parts and "." not in parts and "" not in parts
    assert not path.startswith("/") and "\\" not in path
    assert not (len(path) >= 2 and path[1] == ":" and path[0].isalpha())
    assert not any(unicodedata.category(c) == "Cc" for c in path)
    assert len(path.encode()) <= MAX_PATH
    assert all(len(part.encode()) <= MAX_PART for part in parts)
    assert unicodedata.is_normalized("NFC", path)
    assert workspace_path(path) == path


def stored(root: Path) -> list[Path]:
    return sorted(path for path in root.rglob("*") if path.is_file())


def test_blobs_are_stored_once(tmp_path: Path) -> None:
    store = BlobStore(tmp_path / "blobs")
    first = store.put(b"some bytes")
    assert store.put(b"some bytes") == first
    other = store.put(b"other bytes")
    assert other != first and len(first) == 64
    assert store.get(first) == b"some bytes" and store.get(other) == b"other bytes"
    assert stored(tmp_path / "blobs") == sorted([store.path(first), store.path(other)])
    assert store.path(first) == tmp_path / "blobs" / first[:2] / first[2:]
    assert store.put(b"") != first and store.get(store.put(b"")) == b""


def test_concurrent_puts_of_one_blob_leave_one_file(tmp_path: Path) -> None:
    store = BlobStore(tmp_path / "blobs")
    data = b"x" * 200_000
    barrier = threading.Barrier(8)
    digests: list[str] = []

    def put() -> None:
        barrier.wait(timeout=10)
        digests.append(store.put(data))

    threads = [threading.Thread(target=put) for _ in range(8)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(30)
    assert len(set(digests)) == 1 and len(digests) == 8
    assert stored(tmp_path / "blobs") == [store.path(digests[0])]
    assert store.get(digests[0]) == data


def test_a_failed_write_leaves_nothing(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    store = BlobStore(tmp_path / "blobs")

    def broken(_source: object, _target: object) -> None:
        raise OSError("disk full")

    monkeypatch.setattr("vizmo.formats.textio.os.replace", broken)
    with pytest.raises(OSError, match="disk full"):
        store.put(b"never stored")
    assert stored(tmp_path / "blobs") == [], "no temporary file and no half blob"
    monkeypatch.undo()
    digest = store.put(b"never stored")
    assert stored(tmp_path / "blobs") == [store.path(digest)]


def test_zips_are_read_with_normalized_names() -> None:
    data = zip_of({"dir/a.txt": b"a", "./b.txt": b"b", "folder/": b"", "x\\y.txt": b"xy"})
    assert archive.read_zip(data, max_total=100) == [
        ("dir/a.txt", b"a"),
        ("b.txt", b"b"),
        ("x/y.txt", b"xy"),
    ]
    files = [("a.txt", b"a" * 50), ("deep/b.bin", bytes(range(256)))]
    assert archive.read_zip(archive.write_zip(files), max_total=1000) == files


def symlink_entry() -> bytes:
    out = io.BytesIO()
    with zipfile.ZipFile(out, "w") as zipped:
        entry = zipfile.ZipInfo("link")
        entry.external_attr = (stat.S_IFLNK | 0o777) << 16
        zipped.writestr(entry, "/etc/passwd")
    return out.getvalue()


def fifo_entry() -> bytes:
    out = io.BytesIO()
    with zipfile.ZipFile(out, "w") as zipped:
        entry = zipfile.ZipInfo("pipe")
        entry.external_attr = (stat.S_IFIFO | 0o644) << 16
        zipped.writestr(entry, b"")
    return out.getvalue()


def with_size(data: bytes, declared: int) -> bytes:
    """The zip with its (one) entry's size in the central directory changed."""
    patched = bytearray(data)
    struct.pack_into("<I", patched, patched.index(b"PK\x01\x02") + 24, declared)
    return bytes(patched)


def flagged_entry(*, flags: int = 0, compression: int = zipfile.ZIP_STORED) -> bytes:
    """A stored entry whose headers claim encryption or an unknown compression method
    (zipfile writes neither, so the header fields are patched)."""
    data = bytearray(zip_of({"secret.txt": b"hidden"}))
    local, central = data.index(b"PK\x03\x04"), data.index(b"PK\x01\x02")
    for header, offset in ((local, 6), (central, 8)):  # flags, then the method after them
        struct.pack_into("<HH", data, header + offset, flags, compression)
    return bytes(data)


@pytest.mark.parametrize(
    ("data", "message"),
    [
        (b"not a zip", "not a zip"),
        (flagged_entry(flags=0x1), "encrypted"),
        (flagged_entry(compression=99), "unsupported compression"),
        (zip_of({"../evil": b"x"}), "'..'"),
        (zip_of({"a/../../evil": b"x"}), "'..'"),
        (zip_of({"/etc/passwd": b"x"}), "absolute"),
        (zip_of({"C:/windows/x": b"x"}), "drive"),
        (zip_of({"ok\x01": b"x"}), "control"),
        (symlink_entry(), "symlink"),
        (fifo_entry(), "not a regular file"),
        (zip_of({"a/b": b"1", "a//b": b"2"}), "twice"),
        (zip_of({"zeros": bytes(10_000)}), "over the limit"),
        (zip_of({"a": bytes(600), "b": bytes(600)}), "over the limit"),
        (with_size(zip_of({"big": b"small"}), 4_000_000_000), "over the limit"),
        (with_size(zip_of({"liar": bytes(500)}), 10), "cannot unpack|declared size"),
    ],
)
def test_hostile_zips_are_refused(data: bytes, message: str) -> None:
    with pytest.raises(InvalidInputError, match=message):
        archive.read_zip(data, max_total=1000, name="upload.zip")


def test_zips_with_too_many_entries_are_refused(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(archive, "MAX_ENTRIES", 3)
    assert len(archive.read_zip(zip_of({f"f{i}": b"" for i in range(3)}), max_total=10)) == 3
    with pytest.raises(InvalidInputError, match="more than 3 files"):
        archive.read_zip(zip_of({f"f{i}": b"" for i in range(4)}), max_total=10)
