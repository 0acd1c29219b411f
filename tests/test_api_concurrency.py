"""Saves and edits racing each other, from separate clients released together.

In-process (both databases): of saves from the same base exactly one lands; uploads (which
name no base) all land, one revision each. Against ``vizmo serve`` over real HTTP and
WebSockets (SQLite and PostgreSQL): rounds of 30 clients saving one file at one base (one
new revision a round, the rest 409 with the revision that beat them); events written at once
reaching every socket in the log's order; WebSocket clients sending edits at once (each
announced once, in one order for all, conflicting ones refused to their sender alone); saves
of a draft racing each other and new edits (one save lands, no edit is lost); and draft
saves racing plain saves of the same file (one lands)."""

from __future__ import annotations

import asyncio
import hashlib
import json
import threading
import uuid
from collections.abc import AsyncIterator, Callable, Iterator
from contextlib import AsyncExitStack, asynccontextmanager
from typing import Any

import httpx2
import pytest
from websockets.asyncio.client import ClientConnection, connect

from tests import api_support
from tests.api_support import API, DATABASES, Api, download, error_of, scene_files, upload
from tests.servers import PostgresServer, Served, vizmo_serve
from vizmo.client import VizmoClient
from vizmo.client.load import socket_url
from vizmo.formats import roadmap as roadmap_format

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


# ---------------------------------------------------------------- against vizmo serve

PASSWORD = "races-admin-password"
CLIENTS = 30
"""HTTP clients saving one file at one base in each round."""
ROUNDS = 3
SOCKETS = 8
"""WebSocket clients editing one draft at once."""
EDITS = 4
"""Edits each socket sends in one go."""
SAVERS = 10
"""Clients saving the draft at once."""
SELECTIONS = 20
"""Selections each socket sends in one go."""
HANG = 60.0
"""Seconds a request or a wait for a message may take before the test fails rather than
hangs (a guard, not a speed limit)."""
ORIGINAL = b"revision 1"
FREE = [0.0, 3.0, 0.0, 0.0, 0.0, 0.0]
"""A configuration of the narrow scene's robot clear of the plates."""
PUT_NODE = {"op": "put_nodes", "configs": [FREE]}
MAP = "narrow.map"


@pytest.fixture(scope="module", params=DATABASES)
def served(
    request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory
) -> Iterator[Served]:
    """``vizmo serve`` on SQLite in its data folder, or on a new PostgreSQL database."""
    postgres: PostgresServer | None = None
    settings: dict[str, str] = {}
    name = f"races_{uuid.uuid4().hex[:8]}"
    if request.param == "postgresql":
        postgres = request.getfixturevalue("postgres_server")
        settings["VIZMO_DATABASE_URL"] = postgres.database_url(postgres.create_database(name))
    try:
        with vizmo_serve(tmp_path_factory.mktemp("races"), PASSWORD, settings) as started:
            yield started
    finally:
        if postgres is not None:
            postgres.drop_database(name)


@pytest.fixture(scope="module")
def token(served: Served) -> str:
    with VizmoClient(served.url, None) as client:
        return client.login("admin", PASSWORD).token


@pytest.fixture
def workspace(served: Served, token: str) -> str:
    """A new workspace of the admin's with the narrow scene (``scene_files``)."""
    with VizmoClient(served.url, token) as client:
        made = client.create_workspace(f"races {uuid.uuid4().hex[:8]}")
        client.upload(made.id, scene_files())
        return made.id


def bearer(token: str) -> dict[str, str]:
    return {"Authorization": f"Bearer {token}"}


def http(served: Served, token: str) -> httpx2.Client:
    return httpx2.Client(base_url=served.url + API, headers=bearer(token), timeout=HANG)


def event_log(served: Served, token: str, workspace: str, kind: str) -> list[dict[str, Any]]:
    """The workspace's events of one kind, as ``GET .../events`` lists them."""
    with http(served, token) as client:
        response = client.get(f"/workspaces/{workspace}/events", params={"limit": 1000})
    assert response.status_code == 200, response.text
    return [event for event in response.json() if event["type"] == kind]


def changed(events: list[dict[str, Any]], path: str) -> list[int]:
    """The revisions of ``path`` that ``files_changed`` events announce, in order."""
    return [f["revision"] for e in events for f in e["payload"]["files"] if f["path"] == path]


@asynccontextmanager
async def opened_clients(
    served: Served, token: str, count: int
) -> AsyncIterator[list[httpx2.AsyncClient]]:
    """HTTP clients, each with a connection of its own already open, so that requests sent
    together reach the server together."""
    async with AsyncExitStack() as stack:
        clients = [
            await stack.enter_async_context(
                httpx2.AsyncClient(base_url=served.url + API, headers=bearer(token), timeout=HANG)
            )
            for _ in range(count)
        ]
        await asyncio.gather(*(client.get("/health") for client in clients))
        yield clients


def test_rounds_of_many_saves_at_one_base_add_one_revision_each(
    served: Served, token: str, workspace: str
) -> None:
    """Each round every client saves doc.txt at the round's base (a new content, or a
    restore of revision 1): one wins, the others are told the revision that beat them."""
    url = f"/workspaces/{workspace}/files/doc.txt"

    def content(base: int, index: int) -> bytes:
        """What client ``index`` saves at ``base``: every fifth restores revision 1."""
        return ORIGINAL if index % 5 == 0 else f"base {base}, writer {index}".encode()

    def attempt(client: httpx2.AsyncClient, index: int, base: int) -> Any:
        match = {"If-Match": f'"{base}"'}
        if index % 5 == 0:
            restore = f"/workspaces/{workspace}/restore/doc.txt"
            return client.post(restore, json={"revision": 1}, headers=match)
        return client.put(url, content=content(base, index), headers=match)

    async def race_round(base: int) -> list[httpx2.Response]:
        async with opened_clients(served, token, CLIENTS) as clients:
            return list(await asyncio.gather(*(attempt(c, i, base) for i, c in enumerate(clients))))

    winners = [ORIGINAL]
    with http(served, token) as client:
        created = client.put(url, content=ORIGINAL, headers={"If-None-Match": "*"})
        assert created.status_code == 201, created.text
        for base in range(1, ROUNDS + 1):
            responses = asyncio.run(race_round(base))
            won = [i for i, r in enumerate(responses) if r.status_code == 200]
            assert len(won) == 1, sorted(r.status_code for r in responses)
            winner = responses[won[0]]
            assert winner.json()["revision"] == base + 1, winner.text
            for response in responses:
                if response is not winner:
                    refused = error_of(response, 409)
                    assert refused["error"] == "conflict", refused
                    assert refused["detail"]["current_revision"] == base + 1, refused
            winners.append(content(base, won[0]))
            found = client.get(f"/workspaces/{workspace}/history/doc.txt").json()
            assert [item["revision"] for item in found] == list(range(base + 1, 0, -1))
            assert client.get(url).content == winners[-1]
        assert [item["sha256"] for item in found] == [sha(c) for c in reversed(winners)]
    changes = event_log(served, token, workspace, "files_changed")
    assert changed(changes, "doc.txt") == list(range(1, ROUNDS + 2)), "none for a refusal"


class Listener:
    """One WebSocket of the workspace: what it sent, and what it has heard (events and
    refusals, in order)."""

    def __init__(self, socket: ClientConnection, connection: str) -> None:
        self.socket, self.connection = socket, connection
        self.sent: list[str] = []
        """The ids of the edits it sent."""
        self.selections = 0
        """How many selections it sent."""
        self.events: list[dict[str, Any]] = []
        self.refusals: list[dict[str, Any]] = []

    async def edit(self, edit_id: str, edit: dict[str, Any]) -> None:
        self.sent.append(edit_id)
        request = {"id": edit_id, "env": "narrow.env", "file": MAP, "edit": edit}
        await self.socket.send(json.dumps({"type": "scene_edit", "edit": request}))

    async def select(self, selection: dict[str, Any]) -> None:
        self.selections += 1
        await self.socket.send(json.dumps({"type": "select", "selection": selection}))

    def of_kind(self, kind: str) -> list[dict[str, Any]]:
        return [event for event in self.events if event["kind"] == kind]

    def own(self, kind: str) -> list[dict[str, Any]]:
        """The payloads of the events of a kind that this socket caused, in order."""
        found = (event["payload"] for event in self.of_kind(kind))
        return [payload for payload in found if payload["connection"] == self.connection]

    def answered(self) -> bool:
        """Whether it has heard back about all it sent: each edit announced or refused,
        each selection announced."""
        edits = {p["id"] for p in self.own("scene_edit")}
        edits |= {refusal["edit_id"] for refusal in self.refusals}
        return set(self.sent) <= edits and len(self.own("selection")) >= self.selections

    def heard_save(self) -> bool:
        """Whether it has heard of revision 2 of the map."""
        return 2 in changed(self.of_kind("files_changed"), MAP)

    async def hear_until(self, done: Callable[[], bool], what: str) -> None:
        while not done():
            try:
                message = json.loads(await asyncio.wait_for(self.socket.recv(), HANG))
            except TimeoutError:
                pytest.fail(
                    f"socket {self.connection} heard no {what} in {HANG:g} s: "
                    f"{len(self.events)} events, {len(self.refusals)} refusals"
                )
            if message["type"] == "error":
                self.refusals.append(message)
            elif message["type"] == "event":
                self.events.append(message)


@asynccontextmanager
async def listeners(served: Served, token: str, workspace: str) -> AsyncIterator[list[Listener]]:
    """``SOCKETS`` WebSockets of the workspace, each past its hello."""
    async with AsyncExitStack() as stack:
        found = []
        for _ in range(SOCKETS):
            socket = await stack.enter_async_context(
                connect(
                    socket_url(served.url, workspace),
                    additional_headers=bearer(token),
                    open_timeout=HANG,
                )
            )
            hello = json.loads(await asyncio.wait_for(socket.recv(), HANG))
            assert hello["type"] == "hello", hello
            found.append(Listener(socket, hello["connection"]))
        yield found


async def heard_everything(
    served: Served, token: str, workspace: str, sockets: list[Listener], kind: str
) -> list[dict[str, Any]]:
    """Once every socket has heard back about all it sent: the event log's events of a
    kind, after every socket has heard as many, the same ones in the same order."""
    await asyncio.gather(*(s.hear_until(s.answered, "answer to all it sent") for s in sockets))
    log = await asyncio.to_thread(event_log, served, token, workspace, kind)

    async def hear_all(socket: Listener) -> None:
        await socket.hear_until(lambda: len(socket.of_kind(kind)) >= len(log), f"{kind} events")

    await asyncio.gather(*(hear_all(socket) for socket in sockets))
    for socket in sockets:
        heard = [(e["id"], e["actor"], e["payload"]) for e in socket.of_kind(kind)]
        assert heard == [(e["id"], e["actor"], e["payload"]) for e in log], "one order for all"
    return log


def test_events_written_at_once_reach_every_socket_in_the_logs_order(
    served: Served, token: str, workspace: str
) -> None:
    """Every socket sends selections at once, each written to the event log by a request of
    its own: every socket hears every one, in the order of the log (PostgreSQL shows a row
    at its commit, not in id order, so the appends of a workspace must take turns)."""

    async def scenario() -> tuple[list[Listener], list[dict[str, Any]]]:
        async with listeners(served, token, workspace) as sockets:

            async def send(index: int, socket: Listener) -> None:
                for number in range(SELECTIONS):
                    await socket.select({"socket": index, "number": number})

            await asyncio.gather(*(send(i, socket) for i, socket in enumerate(sockets)))
            return sockets, await heard_everything(served, token, workspace, sockets, "selection")

    sockets, log = asyncio.run(scenario())
    assert len(log) == SOCKETS * SELECTIONS
    for index, socket in enumerate(sockets):
        own = [p["selection"] for p in socket.own("selection")]
        assert own == [{"socket": index, "number": n} for n in range(SELECTIONS)]


def test_edits_sent_at_once_are_announced_once_in_one_order_to_everyone(
    served: Served, token: str, workspace: str
) -> None:
    """Every socket sends new nodes and a removal of node 0, all at once: each edit is
    applied or refused once; the removal once, the other removals refused to their senders."""

    async def scenario() -> tuple[list[Listener], list[dict[str, Any]]]:
        async with listeners(served, token, workspace) as sockets:

            async def send(index: int, socket: Listener) -> None:
                for number in range(EDITS):
                    await socket.edit(f"{index}.{number}", PUT_NODE)
                await socket.edit(f"{index}.remove", {"op": "remove_nodes", "ids": [0]})

            await asyncio.gather(*(send(i, socket) for i, socket in enumerate(sockets)))
            return sockets, await heard_everything(served, token, workspace, sockets, "scene_edit")

    sockets, log = asyncio.run(scenario())
    payloads = [event["payload"] for event in log]
    assert [p["version"] for p in payloads] == list(range(1, len(log) + 1)), "in applied order"
    assert [p["revision"] for p in payloads] == [1] * len(log)
    removals = [p for p in payloads if p["edit"]["op"] == "remove_nodes"]
    assert len(removals) == 1 and removals[0]["edit"]["ids"] == [0]
    puts = [p for p in payloads if p["edit"]["op"] == "put_nodes"]
    assert [p["edit"]["ids"] for p in puts] == [[2 + k] for k in range(SOCKETS * EDITS)]
    refused = [(s.connection, r["edit_id"]) for s in sockets for r in s.refusals]
    assert len(refused) == SOCKETS - 1, refused
    for socket in sockets:
        assert all(r["error"] == "invalid" for r in socket.refusals), socket.refusals
        assert {r["edit_id"] for r in socket.refusals} <= set(socket.sent), "only to the sender"
        own = [p["id"] for p in payloads if p["connection"] == socket.connection]
        assert own == [i for i in socket.sent if i in own], "a socket's edits in its order"
    announced = [(p["connection"], p["id"]) for p in payloads]
    sent = [(s.connection, i) for s in sockets for i in s.sent]
    assert sorted(announced + refused) == sorted(sent), "each edit answered exactly once"


def test_saves_of_a_draft_race_each_other_and_new_edits(
    served: Served, token: str, workspace: str
) -> None:
    """With a draft of the map at revision 1, clients save it at once while every socket
    sends new nodes: one save lands (revision 2, with the edits applied before it), the rest
    are 409; the edits after it make a new draft of revision 2; none is lost."""
    save = {"path": MAP, "env": "narrow.env", "revision": 1}

    async def scenario() -> tuple[list[httpx2.Response], list[Listener], list[dict[str, Any]]]:
        async with listeners(served, token, workspace) as sockets:
            await sockets[0].edit("first", PUT_NODE)
            await sockets[0].hear_until(sockets[0].answered, "answer to its edit")

            async def send(index: int, socket: Listener) -> None:
                for number in range(EDITS):
                    await socket.edit(f"{index}.{number}", PUT_NODE)

            async with opened_clients(served, token, SAVERS) as clients:
                responses, _sent = await asyncio.gather(
                    asyncio.gather(
                        *(c.post(f"/workspaces/{workspace}/edits/save", json=save) for c in clients)
                    ),
                    asyncio.gather(*(send(i, socket) for i, socket in enumerate(sockets))),
                )
            log = await heard_everything(served, token, workspace, sockets, "scene_edit")
            await asyncio.gather(*(s.hear_until(s.heard_save, "save") for s in sockets))
            return list(responses), sockets, log

    responses, sockets, log = asyncio.run(scenario())
    won = [r for r in responses if r.status_code == 200]
    assert len(won) == 1, sorted(r.status_code for r in responses)
    assert won[0].json()["revision"] == 2
    for response in responses:
        if response is not won[0]:
            assert error_of(response, 409)["error"] == "conflict"
    assert all(socket.refusals == [] for socket in sockets)
    payloads = [event["payload"] for event in log]
    assert len(payloads) == 1 + SOCKETS * EDITS, "no edit lost"
    before = [p for p in payloads if p["revision"] == 1]
    after = [p for p in payloads if p["revision"] == 2]
    assert payloads == before + after, "the save falls between two edits"
    assert [p["version"] for p in before] == list(range(1, len(before) + 1))
    assert [p["version"] for p in after] == list(range(1, len(after) + 1))
    new_ids = [p["edit"]["ids"][0] for p in payloads]
    assert new_ids == list(range(2, 2 + len(payloads))), "ids go on from the saved map"
    with http(served, token) as client:
        found = client.get(f"/workspaces/{workspace}/history/{MAP}").json()
        assert [item["revision"] for item in found] == [2, 1]
        text = client.get(f"/workspaces/{workspace}/files/{MAP}").text
        kept = sorted(roadmap_format.loads(text).ids.tolist())
        assert kept == [0, 1] + [p["edit"]["ids"][0] for p in before]
        states = client.get(f"/workspaces/{workspace}/edits", params={"path": MAP}).json()
        assert states == [{"path": MAP, "revision": 2, "edits": len(after), "stale": False}]
    assert changed(event_log(served, token, workspace, "files_changed"), MAP) == [1, 2]


def test_saves_of_a_draft_and_of_the_file_race_at_one_base(
    served: Served, token: str, workspace: str
) -> None:
    """Draft saves and plain saves of the map, all at revision 1: one lands. A draft save
    that won takes the draft with it; a plain save that won leaves the draft, stale."""
    with http(served, token) as client:
        edited = client.post(
            f"/workspaces/{workspace}/edits",
            json={"id": "e1", "env": "narrow.env", "file": MAP, "edit": PUT_NODE},
        )
        assert edited.status_code == 200, edited.text
        original = client.get(f"/workspaces/{workspace}/files/{MAP}").content
    save = {"path": MAP, "env": "narrow.env", "revision": 1}
    match = {"If-Match": '"1"'}

    def attempt(client: httpx2.AsyncClient, index: int) -> Any:
        if index % 2 == 0:
            return client.post(f"/workspaces/{workspace}/edits/save", json=save)
        content = original + f"# saved by client {index}\n".encode()
        return client.put(f"/workspaces/{workspace}/files/{MAP}", content=content, headers=match)

    async def race() -> list[httpx2.Response]:
        async with opened_clients(served, token, SAVERS) as clients:
            return list(await asyncio.gather(*(attempt(c, i) for i, c in enumerate(clients))))

    responses = asyncio.run(race())
    won = [i for i, r in enumerate(responses) if r.status_code == 200]
    assert len(won) == 1, sorted(r.status_code for r in responses)
    assert responses[won[0]].json()["revision"] == 2
    for response in responses:
        if response.status_code != 200:
            assert error_of(response, 409)["error"] == "conflict"
    with http(served, token) as client:
        found = client.get(f"/workspaces/{workspace}/history/{MAP}").json()
        assert [item["revision"] for item in found] == [2, 1]
        text = client.get(f"/workspaces/{workspace}/files/{MAP}").text
        states = client.get(f"/workspaces/{workspace}/edits", params={"path": MAP}).json()
    nodes = roadmap_format.loads(text).node_count
    if won[0] % 2 == 0:  # a draft save: the edit is the file's now
        assert nodes == 3
        assert states == [{"path": MAP, "revision": 2, "edits": 0, "stale": False}]
    else:
        assert nodes == 2
        assert states == [{"path": MAP, "revision": 1, "edits": 1, "stale": True}]
