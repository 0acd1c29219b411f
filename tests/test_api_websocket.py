"""The workspace WebSocket: hello, presence, file changes and scene edits between two
clients, replay after a reconnect, bad messages, and refusals; on SQLite and PostgreSQL.
Every receive is bounded (api_support.receive), so a missing message fails, never hangs."""

from __future__ import annotations

import asyncio
import logging
from typing import Any, cast

import pytest

from tests import api_support
from tests.api_support import (
    API,
    Api,
    close_code,
    connect,
    receive,
    receive_until,
    upload,
)
from vizmo.api import feeds
from vizmo.formats import env as env_format
from vizmo.model import Environment
from vizmo.store.database import Database

database_url = api_support.database_url
fast_passwords = api_support.fast_passwords
api = api_support.api


def is_event(kind: str, **payload: Any):
    def wanted(message: dict[str, Any]) -> bool:
        if message["type"] != "event" or message["kind"] != kind:
            return False
        return all(message["payload"].get(key) == value for key, value in payload.items())

    return wanted


def present(message: dict[str, Any]) -> list[str]:
    """The user names of a hello or a presence event."""
    users = message["users"] if message["type"] == "hello" else message["payload"]["users"]
    return [user["username"] for user in users]


@pytest.fixture
def room(api: Api) -> tuple[str, Any, Any]:
    """A workspace of ``alice`` (owner) with ``bob`` (editor), and their token clients."""
    alice, bob = api.token_client("alice"), api.token_client("bob")
    workspace = api.create_workspace(alice, "room")
    api.add_member(alice, workspace, "bob", "editor")
    return workspace, alice, bob


def test_hello_presence_files_and_scene_edits(room) -> None:
    workspace, alice, bob = room
    url = f"/ws/workspaces/{workspace}"
    with connect(alice, url) as first:
        hello = receive(first)
        assert hello["type"] == "hello" and hello["role"] == "owner"
        assert present(hello) == ["alice"] and hello["last_event"] == 0
        arrived, _ = receive_until(first, is_event("presence"))
        assert present(arrived) == ["alice"] and arrived["actor"] == "alice"

        with connect(bob, url) as second:
            hello_b = receive(second)
            assert hello_b["type"] == "hello" and hello_b["role"] == "editor"
            assert present(hello_b) == ["alice", "bob"]
            assert hello_b["last_event"] == arrived["id"]
            assert hello_b["connection"] != hello["connection"]
            both, skipped = receive_until(first, is_event("presence"))
            assert present(both) == ["alice", "bob"] and both["actor"] == "bob"
            assert skipped == []

            saved = alice.put(
                f"{API}/workspaces/{workspace}/files/env/a.env",
                content=env_format.dumps(Environment()).encode(),
                params={"message": "first save"},
                headers={"If-None-Match": "*"},
            )
            assert saved.status_code == 201, saved.text
            changed, _ = receive_until(second, is_event("files_changed"))
            assert changed["actor"] == "alice"
            assert changed["payload"] == {
                "files": [{"path": "env/a.env", "revision": 1, "deleted": False}],
                "message": "first save",
            }
            assert changed["id"] > both["id"]

            box = {"shape": "box", "ranges": [[0, 1], [0, 1], [0, 1]]}
            edit = {"op": "set_boundary", "boundary": box}
            request = {"id": "b1", "env": "env/a.env", "file": "env/a.env", "edit": edit}
            second.send_json({"type": "scene_edit", "edit": request})
            arrived_edit, skipped = receive_until(first, is_event("scene_edit"))
            payload = arrived_edit["payload"]
            assert payload["connection"] == hello_b["connection"] and payload["id"] == "b1"
            assert payload["edit"]["boundary"]["ranges"] == box["ranges"]
            assert payload["inverse"] == {"op": "set_boundary", "boundary": None}
            assert arrived_edit["actor"] == "bob"
            assert [m["kind"] for m in skipped] == ["files_changed"]
            own, _ = receive_until(second, is_event("scene_edit"))
            assert own["id"] == arrived_edit["id"], "the sender gets it too, to skip by its id"
        gone, _ = receive_until(first, is_event("presence"))
        assert present(gone) == ["alice"] and gone["actor"] == "bob"


def test_reconnect_replays_what_was_missed(room) -> None:
    workspace, alice, bob = room
    url = f"/ws/workspaces/{workspace}"
    with connect(alice, url) as socket:
        receive(socket)
        last_seen, _ = receive_until(socket, is_event("presence"))
    assert upload(bob, workspace, {"one.txt": b"1"}).status_code == 201
    assert upload(bob, workspace, {"two.txt": b"2"}).status_code == 201
    with connect(alice, f"{url}?after={last_seen['id']}") as socket:
        hello = receive(socket)
        assert hello["type"] == "hello" and hello["last_event"] > last_seen["id"]
        first, skipped = receive_until(socket, is_event("files_changed"))
        assert [m["kind"] for m in skipped] == ["presence"], "alice leaving"
        second, _ = receive_until(socket, is_event("files_changed"))
        assert [f["path"] for f in first["payload"]["files"]] == ["one.txt"]
        assert [f["path"] for f in second["payload"]["files"]] == ["two.txt"]
        assert first["actor"] == second["actor"] == "bob"
        assert last_seen["id"] < first["id"] < second["id"] <= hello["last_event"]
        back, _ = receive_until(socket, is_event("presence"))
        assert back["id"] > hello["last_event"], "then the new arrival, live"
    with connect(alice, url) as socket:
        hello = receive(socket)
        fresh, skipped = receive_until(socket, lambda m: m["type"] == "event")
        assert skipped == [] and fresh["kind"] == "presence", "without ?after nothing is replayed"
        assert fresh["id"] > hello["last_event"]


@pytest.mark.parametrize("bound", [("WINDOW", 2), ("WINDOW_BYTES", 1000)], ids=str)
def test_a_socket_further_behind_than_the_shared_window_misses_nothing(
    room, monkeypatch: pytest.MonkeyPatch, bound: tuple[str, int]
) -> None:
    """The workspace's connections share one feed of its latest events (vizmo.api.feeds),
    a window bounded in events and in size; one that reconnects from further back reads
    its way up from the database."""
    monkeypatch.setattr(feeds, *bound)
    workspace, alice, bob = room
    url = f"/ws/workspaces/{workspace}"
    names = [f"{n}.txt" for n in range(5)]
    with connect(alice, url) as watching:
        receive(watching)
        before, _ = receive_until(watching, is_event("presence"))
        for name in names:
            assert upload(bob, workspace, {name: b"x"}).status_code == 201
        live = [receive_until(watching, is_event("files_changed"))[0] for _ in names]
        with connect(alice, f"{url}?after={before['id']}") as behind:
            receive(behind)
            replayed = [receive_until(behind, is_event("files_changed"))[0] for _ in names]
            assert [m["id"] for m in replayed] == [m["id"] for m in live]
            assert [m["payload"]["files"][0]["path"] for m in replayed] == names
            arrival, _ = receive_until(behind, is_event("presence"))
            assert receive_until(watching, is_event("presence"))[0]["id"] == arrival["id"]
            assert upload(bob, workspace, {"late.txt": b"y"}).status_code == 201
            late = [receive_until(s, is_event("files_changed"))[0] for s in (watching, behind)]
            assert late[0] == late[1] and late[0]["id"] > arrival["id"]


def test_the_shared_window_is_bounded_in_events_and_in_size(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setattr(feeds, "WINDOW_BYTES", 100)
    feed = feeds.WorkspaceFeed(cast(Database, None), "w", 0, asyncio.Event())
    feed._add([feeds.FedEvent(n, "x" * 30) for n in range(1, 11)])
    assert [e.id for e in feed.recent] == [8, 9, 10] and (feed.size, feed.floor) == (90, 7)
    assert feed.since(6) is None, "dropped: read them from the database"
    assert [e.id for e in feed.since(8) or []] == [9, 10]
    monkeypatch.setattr(feeds, "WINDOW", 2)
    feed._add([feeds.FedEvent(11, "y")])
    assert [e.id for e in feed.recent] == [10, 11] and (feed.size, feed.floor) == (31, 9)


def test_a_socket_open_on_a_workspace_deleted_meanwhile_closes_quietly(
    room, caplog: pytest.LogCaptureFixture
) -> None:
    workspace, alice, _bob = room
    with connect(alice, f"/ws/workspaces/{workspace}") as socket:
        receive(socket)
        receive_until(socket, is_event("presence"))
        assert alice.delete(f"{API}/workspaces/{workspace}").status_code == 204
    assert [r.getMessage() for r in caplog.records if r.levelno >= logging.WARNING] == []


def test_invalid_messages_get_an_error_and_the_connection_stays(room) -> None:
    workspace, alice, _ = room
    with connect(alice, f"/ws/workspaces/{workspace}") as socket:
        receive(socket)
        for bad in ("not json", '{"type": "fly"}', '{"type": "scene_edit"}', "[]"):
            socket.send_text(bad)
            error, _ = receive_until(socket, lambda m: m["type"] == "error")
            assert error["error"] == "invalid" and error["message"], error
        socket.send_json({"type": "ping"})
        pong, _ = receive_until(socket, lambda m: m["type"] != "event")
        assert pong == {"type": "pong"}


def test_viewers_cannot_edit_the_scene(api: Api, room) -> None:
    workspace, alice, _ = room
    viewer = api.token_client("vera")
    api.add_member(alice, workspace, "vera", "viewer")
    with connect(viewer, f"/ws/workspaces/{workspace}") as socket:
        assert receive(socket)["role"] == "viewer"
        edit = {"op": "set_boundary", "boundary": None}
        request = {"id": "v1", "env": "a.env", "file": "a.env", "edit": edit}
        socket.send_json({"type": "scene_edit", "edit": request})
        error, _ = receive_until(socket, lambda m: m["type"] == "error")
        assert error["error"] == "forbidden"
        socket.send_json({"type": "ping"})
        receive_until(socket, lambda m: m["type"] == "pong")
    kinds = [e["type"] for e in alice.get(f"{API}/workspaces/{workspace}/events").json()]
    assert "scene_edit" not in kinds


def test_refusals_close_the_socket(api: Api, room) -> None:
    workspace, _, _ = room
    url = f"/ws/workspaces/{workspace}"
    assert close_code(api.anonymous(), url) == 4401
    assert close_code(api.bearer("vzt_made-up"), url) == 4401
    assert close_code(api.token_client("mallory"), url) == 4404
    assert close_code(api.token_client("mallory"), "/ws/workspaces/0123456789abcdef") == 4404


def test_cookie_sockets_must_come_from_this_site(api: Api, room) -> None:
    workspace, _, _ = room
    url = f"/ws/workspaces/{workspace}"
    session = api.login("alice")
    foreign = {"Origin": "https://evil.example"}
    assert close_code(session, url, headers=foreign) == 4401
    with connect(session, url, headers={"Origin": "http://testserver"}) as socket:
        assert receive(socket)["role"] == "owner"
    bearer = api.token_client("alice")
    with connect(bearer, url, headers=foreign) as socket:
        assert receive(socket)["type"] == "hello", "a token is no ambient credential"


def test_token_in_the_query(api: Api, room) -> None:
    workspace, _, _ = room
    token = api.token("bob")
    with connect(api.anonymous(), f"/ws/workspaces/{workspace}?token={token}") as socket:
        hello = receive(socket)
        assert hello["type"] == "hello" and hello["role"] == "editor"


def test_selections_reach_the_others(room) -> None:
    workspace, alice, bob = room
    url = f"/ws/workspaces/{workspace}"
    with connect(alice, url) as first, connect(bob, url) as second:
        receive(first)
        hello_b = receive(second)
        second.send_json({"type": "select", "selection": {"kind": "node", "id": 7}})
        seen, _ = receive_until(first, is_event("selection"))
        assert seen["actor"] == "bob"
        assert seen["payload"] == {
            "connection": hello_b["connection"],
            "selection": {"kind": "node", "id": 7},
        }
        second.send_json({"type": "select", "selection": {"big": "x" * 3000}})
        error, _ = receive_until(second, lambda m: m["type"] == "error")
        assert error["message"] == "selection: too large"
