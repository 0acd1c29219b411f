"""Files over HTTP: uploads (folders, zips), downloads at a revision, saves with If-Match,
history, restore, delete, export and import, hostile names and archives, size limits and
content dedup; on SQLite and PostgreSQL."""

from __future__ import annotations

import hashlib
import io
import stat
import struct
import zipfile
from pathlib import Path
from typing import Any
from urllib.parse import quote

import pytest

from tests import api_support
from tests.api_support import (
    API,
    Api,
    download,
    error_of,
    files_of,
    make_app,
    upload,
    zip_of,
)

database_url = api_support.database_url
fast_passwords = api_support.fast_passwords
api = api_support.api


def sha(content: bytes) -> str:
    return hashlib.sha256(content).hexdigest()


def blob_files(data: Path) -> list[Path]:
    return sorted(path for path in (data / "blobs").rglob("*") if path.is_file())


def history(client, workspace: str, path: str) -> list[dict[str, Any]]:
    response = client.get(f"{API}/workspaces/{workspace}/history/{path}")
    assert response.status_code == 200, response.text
    found: list[dict[str, Any]] = response.json()
    return found


def save(client, workspace: str, path: str, content: bytes, **headers: str):
    names = {"if_match": "If-Match", "if_none_match": "If-None-Match"}
    return client.put(
        f"{API}/workspaces/{workspace}/files/{path}",
        content=content,
        headers={names[key]: value for key, value in headers.items()},
    )


@pytest.fixture
def owner(api: Api):
    return api.token_client("olga")


@pytest.fixture
def workspace(api: Api, owner) -> str:
    return api.create_workspace(owner, "files")


def test_upload_keeps_folder_paths(owner, workspace: str) -> None:
    contents = {
        "env/robot.env": b"robot",
        "maps/deep/a.map": b"map",
        "top.txt": b"top",
    }
    response = upload(owner, workspace, contents, message="first upload")
    assert response.status_code == 201, response.text
    saved = response.json()
    assert [item["path"] for item in saved] == list(contents)
    for item in saved:
        assert item["revision"] == 1 and item["author"] == "olga"
        assert item["message"] == "first upload" and not item["deleted"]
        assert item["sha256"] == sha(contents[item["path"]])
    listed = files_of(owner, workspace)
    assert sorted(listed) == sorted(contents)
    for path, content in contents.items():
        got = download(owner, workspace, path)
        assert got.status_code == 200 and got.content == content
        assert got.headers["etag"] == '"1"'


def test_folder_field_puts_files_in_a_folder(owner, workspace: str) -> None:
    response = upload(owner, workspace, {"a.txt": b"a", "sub/b.txt": b"b"}, folder="pkg/./v1/")
    assert response.status_code == 201, response.text
    assert sorted(files_of(owner, workspace)) == ["pkg/v1/a.txt", "pkg/v1/sub/b.txt"]
    assert download(owner, workspace, "pkg/v1/sub/b.txt").content == b"b"


def test_zip_upload_unpacks_into_files(owner, workspace: str) -> None:
    archive = zip_of({"mesh/part.obj": b"v 0 0 0", "readme.txt": b"hi", "empty/": b""})
    response = upload(owner, workspace, {"bundle.zip": archive}, unpack="true", folder="robot")
    assert response.status_code == 201, response.text
    assert sorted(files_of(owner, workspace)) == ["robot/mesh/part.obj", "robot/readme.txt"]
    assert download(owner, workspace, "robot/mesh/part.obj").content == b"v 0 0 0"
    kept = upload(owner, workspace, {"bundle.zip": archive})
    assert kept.status_code == 201, kept.text
    assert download(owner, workspace, "bundle.zip").content == archive, (
        "without unpack a zip is a file"
    )


def test_download_at_a_revision(owner, workspace: str) -> None:
    assert upload(owner, workspace, {"doc.txt": b"one"}).status_code == 201
    assert save(owner, workspace, "doc.txt", b"two", if_match='"1"').status_code == 200
    head = download(owner, workspace, "doc.txt")
    assert (head.content, head.headers["etag"], head.headers["x-vizmo-revision"]) == (
        b"two",
        '"2"',
        "2",
    )
    old = download(owner, workspace, "doc.txt", revision=1)
    assert (old.status_code, old.content, old.headers["etag"]) == (200, b"one", '"1"')
    assert "immutable" in old.headers["cache-control"]
    error_of(download(owner, workspace, "doc.txt", revision=3), 404)
    error_of(download(owner, workspace, "nothing.txt"), 404)


def test_save_with_if_match(owner, workspace: str) -> None:
    assert upload(owner, workspace, {"doc.txt": b"one"}).status_code == 201
    saved = save(owner, workspace, "doc.txt", b"two", if_match='"1"')
    assert saved.status_code == 200, saved.text
    assert saved.headers["etag"] == '"2"' and saved.json()["revision"] == 2
    stale = save(owner, workspace, "doc.txt", b"lost", if_match='"1"')
    body = error_of(stale, 409)
    assert body["error"] == "conflict" and body["detail"]["current_revision"] == 2
    assert download(owner, workspace, "doc.txt").content == b"two"
    missing = save(owner, workspace, "doc.txt", b"blind")
    assert error_of(missing, 428)["error"] == "precondition_required"
    error_of(save(owner, workspace, "doc.txt", b"x", if_match="yesterday"), 400)
    assert [item["revision"] for item in history(owner, workspace, "doc.txt")] == [2, 1]


def test_if_none_match_creates_only_new_files(owner, workspace: str) -> None:
    created = save(owner, workspace, "new/file.txt", b"fresh", if_none_match="*")
    assert created.status_code == 201, created.text
    assert created.headers["etag"] == '"1"' and created.json()["revision"] == 1
    again = save(owner, workspace, "new/file.txt", b"again", if_none_match="*")
    assert error_of(again, 409)["detail"]["current_revision"] == 1
    assert download(owner, workspace, "new/file.txt").content == b"fresh"


def test_history_is_newest_first(api: Api, owner, workspace: str) -> None:
    editor = api.token_client("eddie")
    api.add_member(owner, workspace, "eddie", "editor")
    contents = [b"first", b"second!", b"third..."]
    assert upload(owner, workspace, {"doc.txt": contents[0]}, message="m1").status_code == 201
    response = editor.put(
        f"{API}/workspaces/{workspace}/files/doc.txt",
        content=contents[1],
        params={"message": "m2"},
        headers={"If-Match": '"1"'},
    )
    assert response.status_code == 200, response.text
    assert save(owner, workspace, "doc.txt", contents[2], if_match='"2"').status_code == 200
    found = history(owner, workspace, "doc.txt")
    assert [item["revision"] for item in found] == [3, 2, 1]
    assert [item["author"] for item in found] == ["olga", "eddie", "olga"]
    assert [item["message"] for item in found] == ["", "m2", "m1"]
    assert [item["size"] for item in found] == [len(c) for c in reversed(contents)]
    assert [item["sha256"] for item in found] == [sha(c) for c in reversed(contents)]
    assert found[0]["created_at"] >= found[1]["created_at"] >= found[2]["created_at"]
    error_of(owner.get(f"{API}/workspaces/{workspace}/history/none.txt"), 404)


def test_restore_makes_an_old_revision_the_newest(owner, workspace: str) -> None:
    assert upload(owner, workspace, {"doc.txt": b"one"}).status_code == 201
    assert save(owner, workspace, "doc.txt", b"two", if_match='"1"').status_code == 200
    restored = owner.post(f"{API}/workspaces/{workspace}/restore/doc.txt", json={"revision": 1})
    assert restored.status_code == 200, restored.text
    assert restored.json()["revision"] == 3 and restored.json()["sha256"] == sha(b"one")
    assert download(owner, workspace, "doc.txt").content == b"one"
    found = history(owner, workspace, "doc.txt")
    assert [item["sha256"] for item in found] == [sha(b"one"), sha(b"two"), sha(b"one")]
    assert found[0]["message"] == "restore revision 1"
    stale = owner.post(
        f"{API}/workspaces/{workspace}/restore/doc.txt",
        json={"revision": 2},
        headers={"If-Match": '"2"'},
    )
    assert error_of(stale, 409)["detail"]["current_revision"] == 3
    error_of(owner.post(f"{API}/workspaces/{workspace}/restore/doc.txt", json={"revision": 9}), 404)


def test_delete_keeps_the_history(owner, workspace: str) -> None:
    assert upload(owner, workspace, {"doc.txt": b"one", "keep.txt": b"k"}).status_code == 201
    assert save(owner, workspace, "doc.txt", b"two", if_match='"1"').status_code == 200
    deleted = owner.delete(f"{API}/workspaces/{workspace}/files/doc.txt")
    assert deleted.status_code == 200, deleted.text
    assert deleted.json()["deleted"] and deleted.json()["revision"] == 3
    assert sorted(files_of(owner, workspace)) == ["keep.txt"]
    error_of(download(owner, workspace, "doc.txt"), 404)
    assert download(owner, workspace, "doc.txt", revision=1).content == b"one"
    assert download(owner, workspace, "doc.txt", revision=2).content == b"two"
    error_of(download(owner, workspace, "doc.txt", revision=3), 404)
    found = history(owner, workspace, "doc.txt")
    assert [(item["revision"], item["deleted"], item["sha256"]) for item in found] == [
        (3, True, None),
        (2, False, sha(b"two")),
        (1, False, sha(b"one")),
    ]
    error_of(owner.delete(f"{API}/workspaces/{workspace}/files/doc.txt"), 404)
    again = save(owner, workspace, "doc.txt", b"back", if_match='"3"')
    assert again.status_code == 200 and again.json()["revision"] == 4


def test_export_and_import_give_identical_files(owner, workspace: str) -> None:
    contents = {"a.txt": b"a" * 100, "deep/er/b.bin": bytes(range(256)), "c/d.txt": b""}
    assert upload(owner, workspace, contents).status_code == 201
    assert save(owner, workspace, "a.txt", b"newer a", if_match='"1"').status_code == 200
    contents["a.txt"] = b"newer a"
    exported = owner.get(f"{API}/workspaces/{workspace}/export")
    assert exported.status_code == 200, exported.text
    assert exported.headers["content-type"] == "application/zip"
    assert 'filename="files.zip"' in exported.headers["content-disposition"]
    with zipfile.ZipFile(io.BytesIO(exported.content)) as archive:
        assert {name: archive.read(name) for name in archive.namelist()} == contents
    imported = owner.post(
        f"{API}/workspaces/import",
        files={"file": ("files.zip", exported.content, "application/zip")},
        data={"name": "copy"},
    )
    assert imported.status_code == 201, imported.text
    copy = imported.json()
    assert copy["name"] == "copy" and copy["role"] == "owner" and copy["id"] != workspace
    copied = files_of(owner, copy["id"])
    assert {path: item["sha256"] for path, item in copied.items()} == {
        path: sha(content) for path, content in contents.items()
    }
    assert all(item["revision"] == 1 for item in copied.values())
    for path, content in contents.items():
        assert download(owner, copy["id"], path).content == content


HOSTILE_UPLOAD_NAMES = [
    "../x",
    "/etc/passwd",
    "a/../../b",
    "a\\..\\..\\b",
    "..\\..\\x",
    "C:/x",
    "a/" + "b" * 256,
    "a/" * 600 + "b",
    " padded.txt",
]
"""Names as multipart file names. (A client library percent-encodes control characters in a
file name, and the multipart parser drops a Windows path's ``C:\\`` folders, so those go by
the path of a PUT and the folder field below.)"""

HOSTILE_PATHS = [
    "../x",
    "/etc/passwd",
    "a/../../b",
    "C:\\x",
    "a\\..\\..\\b",
    "x\x00y",
    "x\x01y",
    "x\ty",
    "x\x7fy",
    "b" * 256,
    "a/" * 600 + "b",
]
HOSTILE_FOLDERS = ["../up", "/abs", "C:\\x", "a\\..\\..\\b", "a\x00b", "a\nb", "x/../.."]
"""(A newline cannot be in a PUT's path: the route does not match it, a 404.)"""


def check_refused(response, owner, workspace: str, data: Path) -> None:
    body = error_of(response, 400)
    assert body["error"] == "invalid", body
    assert files_of(owner, workspace) == {}, "nothing may be stored"
    assert blob_files(data) == [], "no content may be stored"


def test_hostile_upload_names_are_refused(owner, workspace: str, tmp_path: Path) -> None:
    for name in HOSTILE_UPLOAD_NAMES:
        response = upload(owner, workspace, {"good.txt": b"good", name: b"evil"})
        check_refused(response, owner, workspace, tmp_path / "data")


def test_hostile_paths_and_folders_are_refused(owner, workspace: str, tmp_path: Path) -> None:
    for path in HOSTILE_PATHS:
        response = save(owner, workspace, quote(path, safe=""), b"evil", if_none_match="*")
        check_refused(response, owner, workspace, tmp_path / "data")
    for folder in HOSTILE_FOLDERS:
        response = upload(owner, workspace, {"f.txt": b"evil"}, folder=folder)
        check_refused(response, owner, workspace, tmp_path / "data")


def symlink_zip() -> bytes:
    out = io.BytesIO()
    with zipfile.ZipFile(out, "w") as archive:
        archive.writestr("fine.txt", b"fine")
        entry = zipfile.ZipInfo("link")
        entry.external_attr = (stat.S_IFLNK | 0o777) << 16
        archive.writestr(entry, "/etc/passwd")
    return out.getvalue()


def declared_size_zip(declared: int) -> bytes:
    """A zip whose one entry's central directory claims ``declared`` bytes."""
    data = bytearray(zip_of({"big.bin": b"small"}))
    header = data.index(b"PK\x01\x02")
    struct.pack_into("<I", data, header + 24, declared)
    return bytes(data)


HOSTILE_ZIPS = {
    "dotdot": zip_of({"fine.txt": b"fine", "../evil": b"evil"}),
    "absolute": zip_of({"/etc/cron.d/evil": b"evil"}),
    "backslashes": zip_of({"a\\..\\..\\evil": b"evil"}),
    "control": zip_of({"a\x01b": b"evil"}),
    "symlink": symlink_zip(),
    "declared": declared_size_zip(4_000_000_000),
    "twice": zip_of({"a/b.txt": b"1", "a//b.txt": b"2"}),
    "broken": b"PK\x03\x04 not really a zip",
}


def test_hostile_zips_are_refused(owner, workspace: str, tmp_path: Path) -> None:
    for archive in HOSTILE_ZIPS.values():
        response = upload(owner, workspace, {"upload.zip": archive}, unpack="true")
        check_refused(response, owner, workspace, tmp_path / "data")
        imported = owner.post(
            f"{API}/workspaces/import",
            files={"file": ("upload.zip", archive, "application/zip")},
            data={"name": "hostile"},
        )
        check_refused(imported, owner, workspace, tmp_path / "data")
        workspaces = owner.get(f"{API}/workspaces").json()
        assert [item["name"] for item in workspaces] == ["files"], "no workspace may be created"


LIMIT = 1024


@pytest.fixture
def small(tmp_path: Path, database_url: str | None, fast_passwords: None):
    """An app that takes at most LIMIT bytes per request."""
    with Api(make_app(tmp_path / "data", database_url, max_upload=LIMIT)) as started:
        yield started


def test_upload_limits(small: Api, tmp_path: Path) -> None:
    owner = small.token_client("olga")
    workspace = small.create_workspace(owner)
    data = tmp_path / "data"

    def refused(response) -> None:
        body = error_of(response, 413)
        assert body["error"] == "too_large" and str(LIMIT) in body["message"], body
        assert files_of(owner, workspace) == {} and blob_files(data) == []

    refused(upload(owner, workspace, {"big.bin": bytes(LIMIT + 1)}))
    refused(upload(owner, workspace, {"a.bin": bytes(600), "b.bin": bytes(600)}))
    refused(save(owner, workspace, "put.bin", bytes(LIMIT + 1), if_none_match="*"))
    huge = save(owner, workspace, "huge.bin", bytes(2 * 1024 * 1024), if_none_match="*")
    assert error_of(huge, 413)["error"] == "too_large"
    bomb = upload(owner, workspace, {"bomb.zip": zip_of({"zeros": bytes(100_000)})}, unpack="true")
    assert error_of(bomb, 400)["error"] == "invalid"
    assert files_of(owner, workspace) == {} and blob_files(data) == []
    fits = upload(owner, workspace, {"a.bin": bytes(500), "b.bin": b"b" * 500})
    assert fits.status_code == 201, fits.text
    assert save(owner, workspace, "put.bin", bytes(LIMIT), if_none_match="*").status_code == 201


def test_same_content_is_stored_once(owner, workspace: str, tmp_path: Path) -> None:
    data = tmp_path / "data"
    content = b"the same bytes, twice"
    assert upload(owner, workspace, {"one.txt": content}).status_code == 201
    assert upload(owner, workspace, {"two.txt": content, "one.txt": content}).status_code == 201
    assert save(owner, workspace, "three.txt", content, if_none_match="*").status_code == 201
    listed = files_of(owner, workspace)
    assert {item["sha256"] for item in listed.values()} == {sha(content)}
    assert listed["one.txt"]["revision"] == 2
    stored = blob_files(data)
    assert len(stored) == 1, stored
    assert stored[0].read_bytes() == content
    assert stored[0].parent.name + stored[0].name == sha(content)
