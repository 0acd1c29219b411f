"""Saves racing each other, from separate clients released together: of saves from the same
base exactly one lands; uploads (which name no base) all land, one revision each. On SQLite
and PostgreSQL."""

from __future__ import annotations

import hashlib
import threading
from collections.abc import Callable
from typing import Any

import httpx2

from tests import api_support
from tests.api_support import API, Api, download, upload

database_url = api_support.database_url
fast_passwords = api_support.fast_passwords
api = api_support.api

N = 8


def race(calls: list[Callable[[], httpx2.Response]]) -> list[httpx2.Response]:
    """Run the calls in threads that start together; their responses in order."""
    barrier = threading.Barrier(len(calls))
    responses: list[httpx2.Response | BaseException | None] = [None] * len(calls)

    def run(index: int) -> None:
        try:
            barrier.wait(timeout=30)
            responses[index] = calls[index]()
        except BaseException as error:
            responses[index] = error

    threads = [threading.Thread(target=run, args=(i,)) for i in range(len(calls))]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(60)
    assert not any(thread.is_alive() for thread in threads), "a save hung"
    done = []
    for response in responses:
        if isinstance(response, BaseException):
            raise response
        assert response is not None
        done.append(response)
    return done


def sha(content: bytes) -> str:
    return hashlib.sha256(content).hexdigest()


def history(client, workspace: str, path: str) -> list[dict[str, Any]]:
    response = client.get(f"{API}/workspaces/{workspace}/history/{path}")
    assert response.status_code == 200, response.text
    found: list[dict[str, Any]] = response.json()
    return found


def test_saves_from_the_same_base_one_wins(api: Api) -> None:
    owner = api.token_client("olga")
    workspace = api.create_workspace(owner)
    assert upload(owner, workspace, {"doc.txt": b"base 1"}).status_code == 201
    saved = owner.put(
        f"{API}/workspaces/{workspace}/files/doc.txt",
        content=b"base 2",
        headers={"If-Match": '"1"'},
    )
    assert saved.status_code == 200, saved.text
    token = api.token("olga")
    contents = [f"writer {i}".encode() for i in range(N)]

    def saver(content: bytes) -> Callable[[], httpx2.Response]:
        client = api.bearer(token)
        return lambda: client.put(
            f"{API}/workspaces/{workspace}/files/doc.txt",
            content=content,
            headers={"If-Match": '"2"'},
        )

    responses = race([saver(content) for content in contents])
    statuses = sorted(response.status_code for response in responses)
    assert statuses == [200] + [409] * (N - 1), [r.text for r in responses]
    winner = next(i for i, r in enumerate(responses) if r.status_code == 200)
    assert responses[winner].json()["revision"] == 3
    for response in responses:
        if response.status_code == 409:
            assert response.json()["detail"]["current_revision"] in (2, 3), response.text
    found = history(owner, workspace, "doc.txt")
    assert [item["revision"] for item in found] == [3, 2, 1]
    assert found[0]["sha256"] == sha(contents[winner])
    assert download(owner, workspace, "doc.txt").content == contents[winner]
    losers = {sha(c) for i, c in enumerate(contents) if i != winner}
    assert not losers & {item["sha256"] for item in found}
    events = owner.get(f"{API}/workspaces/{workspace}/events").json()
    changes = [event for event in events if event["type"] == "files_changed"]
    assert len(changes) == 3, "one event per revision, none for the refused saves"


def test_uploads_of_a_new_path_all_land(api: Api) -> None:
    owner = api.token_client("olga")
    workspace = api.create_workspace(owner)
    token = api.token("olga")
    contents = [f"upload {i}".encode() for i in range(N)]

    def uploader(content: bytes) -> Callable[[], httpx2.Response]:
        client = api.bearer(token)
        return lambda: upload(client, workspace, {"shared/new.txt": content})

    responses = race([uploader(content) for content in contents])
    assert [r.status_code for r in responses] == [201] * N, [r.text for r in responses]
    numbers = sorted(r.json()[0]["revision"] for r in responses)
    assert numbers == list(range(1, N + 1))
    found = history(owner, workspace, "shared/new.txt")
    assert [item["revision"] for item in found] == list(range(N, 0, -1))
    assert sorted(item["sha256"] for item in found) == sorted(sha(c) for c in contents)
    for response, content in zip(responses, contents, strict=True):
        revision = response.json()[0]["revision"]
        got = download(owner, workspace, "shared/new.txt", revision=revision)
        assert got.content == content
    listed = owner.get(f"{API}/workspaces/{workspace}/files").json()
    assert [(item["path"], item["revision"]) for item in listed] == [("shared/new.txt", N)]
