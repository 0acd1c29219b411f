"""A bounded load run against a service: simulated users browsing, saving, running small
planner jobs and asking for snapshots (:func:`run_load`), and the fan-out of one workspace's
WebSocket to many clients (:func:`run_fanout`); :func:`run` does both (``vizmo load``).

Everything happens in a scratch copy of a demo workspace (exported and imported), with API
tokens of the given account made for the run; both go again at the end, so a deployment
keeps nothing but the run's log lines. Every request has a timeout and the HTTP pool caps
the requests in flight, so a broken server shows as errors with their reasons, not a hang.
"""

from __future__ import annotations

import asyncio
import contextlib
import json
import math
import random
import time
from collections import Counter, defaultdict
from collections.abc import AsyncIterator, Mapping, Sequence
from contextlib import asynccontextmanager
from dataclasses import dataclass, field
from typing import Any, Literal, TypeVar, get_args

import httpx2
from pydantic import TypeAdapter
from websockets.asyncio.client import ClientConnection, connect
from websockets.exceptions import ConnectionClosed

from vizmo.api.schemas import FileOut, WorkspaceOut
from vizmo.jobs.records import JobCreate
from vizmo.planning.request import PlanRequest
from vizmo.render import CAMERAS
from vizmo.store.tables import JobState

from . import routes
from .client import API, service_root
from .errors import ApiError, StaleRevision, error_of
from .routes import Route

T = TypeVar("T")
Action = Literal["browse", "save", "job", "snapshot"]
ACTIONS: tuple[Action, ...] = get_args(Action)
WEIGHTS: Mapping[Action, float] = {"browse": 0.6, "save": 0.25, "snapshot": 0.1, "job": 0.05}
"""The default mix: mostly looking, some saving, now and then a picture or a planner run."""
THINK = 2.0
"""Mean seconds a simulated user waits between two actions (drawn uniformly, 0 to twice it)."""
DEMO = "maze"
"""The demo workspace copied: the smallest problem, so a job is a fraction of a second."""
FOLDER = "load"
"""Where the users' files and their jobs' roadmaps and paths go in the copy."""
JOB_REQUEST = PlanRequest(planner="RRTConnect", time_limit=0.5)
"""The job each user runs (with a seed of its own): RRTConnect solves the maze in
milliseconds, so the time is the job machinery's."""
SNAPSHOT_SIZE = (160, 120)
REQUEST_TIMEOUT = 30.0
JOB_TIMEOUT = 60.0
"""Seconds a job may take from its start to its end, queueing included."""
POLL_INTERVAL = 0.2
IN_FLIGHT = 64
"""Requests in flight at most (more wait for the pool, within the request timeout)."""
CONNECTING = 20
"""WebSockets opening at once."""
QUIET = 0.5
"""Seconds without a message on any socket that say the arrivals' presence events are over."""
SOCKET_TIMEOUT = 30.0
"""Seconds to open a socket, for the sockets to go quiet, or for a broadcast to reach all."""
BROADCAST_GAP = 0.1
"""Seconds between the end of one broadcast and the next."""

SCENE: Route[dict[str, Any]] = Route(
    "GET", "/workspaces/{workspace_id}/scene", TypeAdapter(dict[str, Any])
)
SNAPSHOT: Route[None] = Route("GET", "/workspaces/{workspace_id}/snapshot", None, media="image/png")
EXPORT: Route[None] = Route("GET", "/workspaces/{workspace_id}/export", None)
IMPORT: Route[WorkspaceOut] = Route(
    "POST", "/workspaces/import", TypeAdapter(WorkspaceOut), status=201, body="multipart"
)
DELETE_WORKSPACE: Route[None] = Route("DELETE", "/workspaces/{workspace_id}", None, status=204)


@dataclass(frozen=True)
class LoadError:
    """Something that went wrong: the action (or ``connect``, ``socket``, ``broadcast``,
    ``run``) and why, as one line."""

    action: str
    reason: str


class RequestError(Exception):
    """A request that got no answer, or an answer of another status than expected (then
    ``error`` is what it said)."""

    def __init__(self, label: str, reason: str, error: ApiError | None = None) -> None:
        super().__init__(f"{label}: {reason}")
        self.error = error


def reason_of(error: BaseException) -> str:
    """One line on what went wrong (a failed request's names its route)."""
    return str(error) if isinstance(error, RequestError) else _causes(error)


def _causes(error: BaseException | None) -> str:
    """An error and what caused it, as ``A: text <- B: text`` (httpx's transport errors
    often say nothing themselves; the socket's error beneath does)."""
    found: list[str] = []
    while error is not None and len(found) < 4:
        found.append(f"{type(error).__name__}: {error}" if str(error) else type(error).__name__)
        error = error.__cause__ or error.__context__
    return " <- ".join(found)


def percentile(samples: Sequence[float], fraction: float) -> float:
    """The nearest-rank percentile (NaN of no samples)."""
    if not samples:
        return math.nan
    ordered = sorted(samples)
    return ordered[max(0, math.ceil(fraction * len(ordered)) - 1)]


def latency_summary(samples: Sequence[float]) -> dict[str, Any]:
    """Count, p50, p99 and max in milliseconds (None when there are no samples: JSON)."""

    def ms(value: float) -> float | None:
        return None if math.isnan(value) else round(value * 1e3, 1)

    return {
        "count": len(samples),
        "p50_ms": ms(percentile(samples, 0.5)),
        "p99_ms": ms(percentile(samples, 0.99)),
        "max_ms": ms(max(samples, default=math.nan)),
    }


def error_summary(errors: Sequence[LoadError]) -> list[dict[str, Any]]:
    """The errors, each distinct one once with how often it happened, most frequent first."""
    counted = Counter(errors)
    return [{"action": e.action, "reason": e.reason, "count": n} for e, n in counted.most_common()]


@dataclass
class LoadResult:
    """What :func:`run_load` saw: the seconds each action that succeeded took, and every
    error."""

    users: int
    seconds: float
    latencies: dict[Action, list[float]] = field(default_factory=lambda: {a: [] for a in ACTIONS})
    errors: list[LoadError] = field(default_factory=list)

    def summary(self) -> dict[str, Any]:
        return {
            "users": self.users,
            "seconds": self.seconds,
            "actions": {a: latency_summary(s) for a, s in self.latencies.items()},
            "error_count": len(self.errors),
            "errors": error_summary(self.errors),
        }


@dataclass
class FanoutResult:
    """What :func:`run_fanout` saw: each client's seconds from just before a broadcast's
    request to its arrival, the (client, broadcast) pairs that never arrived, and errors."""

    sockets: int
    connected: int = 0
    broadcasts: int = 0
    latencies: list[float] = field(default_factory=list)
    missed: int = 0
    errors: list[LoadError] = field(default_factory=list)

    def summary(self) -> dict[str, Any]:
        return {
            "sockets": self.sockets,
            "connected": self.connected,
            "broadcasts": self.broadcasts,
            "latency": latency_summary(self.latencies),
            "missed": self.missed,
            "error_count": len(self.errors),
            "errors": error_summary(self.errors),
        }


@dataclass
class Report:
    """A whole ``vizmo load`` run."""

    load: LoadResult | None
    fanout: FanoutResult | None

    @property
    def errors(self) -> list[LoadError]:
        found = [] if self.load is None else list(self.load.errors)
        if self.fanout is not None:
            found += self.fanout.errors
            if self.fanout.missed:
                found.append(LoadError("broadcast", f"{self.fanout.missed} arrivals missed"))
        return found

    def summary(self) -> dict[str, Any]:
        return {
            "load": None if self.load is None else self.load.summary(),
            "fanout": None if self.fanout is None else self.fanout.summary(),
            "ok": not self.errors,
        }


@dataclass(frozen=True)
class Target:
    """The scratch workspace a run works in, the scene it shows, and the tokens to send."""

    base: str
    workspace: str
    env: str
    query: str | None
    frames: int
    """The path frames of the scene (0: it has no path)."""
    tokens: tuple[str, ...]


class _Api:
    """Requests to the service with one set of headers, over a shared HTTP client."""

    def __init__(
        self, http: httpx2.AsyncClient, base: str, headers: Mapping[str, str] | None = None
    ) -> None:
        self.http, self.base, self.headers = http, base, dict(headers or {})

    async def send(
        self,
        route: Route[Any],
        *,
        expect: tuple[int, ...] = (),
        headers: Mapping[str, str] | None = None,
        params: Mapping[str, str | int] | None = None,
        **options: Any,
    ) -> httpx2.Response:
        """The answer to ``route`` (``options``: its path parameters, and the body as
        ``json``, ``content``, ``files`` and ``data``); :class:`RequestError` unless its status
        is ``expect`` (default: the route's)."""
        body = {k: options.pop(k) for k in ("json", "content", "files", "data") if k in options}
        return await self.fetch(
            route.method,
            API + route.url(**options),
            label=f"{route.method} {route.path}",
            expect=expect or (route.status,),
            headers=headers,
            params=params,
            **body,
        )

    async def call(self, route: Route[T], **options: Any) -> T:
        """The parsed JSON answer to ``route`` (options as :meth:`send`)."""
        response = await self.send(route, **options)
        if route.returns is None:
            raise TypeError(f"{route.method} {route.path} answers no JSON")
        return route.returns.validate_json(response.content)

    async def fetch(
        self,
        method: str,
        url: str,
        *,
        label: str,
        expect: tuple[int, ...] = (200,),
        headers: Mapping[str, str] | None = None,
        **options: Any,
    ) -> httpx2.Response:
        """The answer at ``url`` (from the service's root, e.g. a buffer URL of a scene)."""
        sent = {**self.headers, **(headers or {})}
        try:
            response = await self.http.request(method, self.base + url, headers=sent, **options)
        except httpx2.HTTPError as error:
            raise RequestError(label, _causes(error)) from error
        if response.status_code not in expect:
            refusal = error_of(response)
            raise RequestError(label, str(refusal), refusal)
        return response


def _http(timeout: float = REQUEST_TIMEOUT, in_flight: int = IN_FLIGHT) -> httpx2.AsyncClient:
    limits = httpx2.Limits(max_connections=in_flight, max_keepalive_connections=in_flight)
    return httpx2.AsyncClient(timeout=timeout, limits=limits)


def _bearer(token: str) -> dict[str, str]:
    return {"Authorization": f"Bearer {token}"}


@asynccontextmanager
async def prepared(
    url: str, username: str, password: str, *, tokens: int, demo: str = DEMO
) -> AsyncIterator[Target]:
    """Log in, make ``tokens`` API tokens and a copy of the demo workspace named ``demo``;
    after, delete the copy, revoke the tokens and log out (each even if another fails)."""
    base = service_root(url)
    async with _http() as http, contextlib.AsyncExitStack() as undo:
        admin = _Api(http, base)
        me = await admin.call(routes.LOGIN, json={"username": username, "password": password})
        admin.headers["X-CSRF-Token"] = me.csrf or ""
        undo.push_async_callback(admin.send, routes.LOGOUT)
        secrets = []
        for number in range(tokens):
            made = await admin.call(routes.CREATE_TOKEN, json={"name": f"vizmo load {number}"})
            undo.push_async_callback(admin.send, routes.REVOKE_TOKEN, token_id=made.id)
            secrets.append(made.token)
        copy = await _copy(admin, demo)
        undo.push_async_callback(admin.send, DELETE_WORKSPACE, workspace_id=copy)
        scene = await admin.call(SCENE, workspace_id=copy)
        path = scene["document"]["path"]
        yield Target(
            base=base,
            workspace=copy,
            env=scene["files"]["env"],
            query=scene["files"]["query"],
            frames=0 if path is None else int(path["frames"]),
            tokens=tuple(secrets),
        )


async def _copy(admin: _Api, demo: str) -> str:
    """The id of a new copy of the caller's workspace named ``demo``."""
    found = [w for w in await admin.call(routes.WORKSPACES) if w.name == demo]
    if not found:
        raise LookupError(f"no workspace named {demo!r} (the demos: narrow, maze, arm, crossing)")
    exported = await admin.send(EXPORT, workspace_id=found[0].id)
    stamp = time.strftime("%Y-%m-%d %H:%M:%S")
    copied = await admin.call(
        IMPORT,
        files={"file": (f"{demo}.zip", exported.content, "application/zip")},
        data={"name": f"vizmo load {demo} {stamp}"},
    )
    return copied.id


class _Mix:
    """Picks each next action of any user: the kind furthest below its share of the picks
    so far, so a run keeps to the weights, and even a short one does every kind."""

    def __init__(self, weights: Mapping[Action, float]) -> None:
        self.weights = {kind: weight for kind, weight in weights.items() if weight > 0}
        if not self.weights:
            raise ValueError("give some action a weight above 0")
        self.picked: Counter[Action] = Counter()

    def next(self) -> Action:
        kind = min(self.weights, key=lambda k: (self.picked[k] + 1) / self.weights[k])
        self.picked[kind] += 1
        return kind


class _User:
    """One simulated user: the actions, and the revision it last saw of its own file."""

    def __init__(self, api: _Api, target: Target, file: str, rng: random.Random) -> None:
        self.api, self.target, self.file, self.rng = api, target, file, rng
        self.revision = 0
        self.saves = 0

    async def act(self, action: Action) -> None:
        await {
            "browse": self.browse,
            "save": self.save,
            "job": self.job,
            "snapshot": self.snapshot,
        }[action]()

    async def browse(self) -> None:
        """What opening the workspace costs: the lists, the scene, one of its buffers."""
        workspace = self.target.workspace
        await self.api.call(routes.WORKSPACES)
        await self.api.call(routes.FILES, workspace_id=workspace)
        scene = await self.api.call(SCENE, workspace_id=workspace)
        buffers = scene["buffers"]
        urls = [*buffers["meshes"].values()]
        urls += [url for kind, url in buffers.items() if kind != "meshes" and url is not None]
        await self.api.fetch("GET", self.rng.choice(urls), label="GET a scene buffer")

    async def save(self) -> FileOut:
        """Save the next revision of the user's file on the one it last saw (no one else
        writes it, so a 409 is an error: the revision is taken up to go on)."""
        self.saves += 1
        content = f"{self.file}: save {self.saves}\n".encode() * 32
        try:
            saved = await self.api.call(
                routes.SAVE,
                content=content,
                headers={"If-Match": f'"{self.revision}"'},
                expect=(200, 201),
                workspace_id=self.target.workspace,
                path=self.file,
            )
        except RequestError as refused:
            if isinstance(refused.error, StaleRevision):
                self.revision = refused.error.current_revision
            raise
        self.revision = saved.revision
        return saved

    async def job(self) -> None:
        """A small planner job, followed to its end: it must succeed."""
        workspace, stem = self.target.workspace, self.file.rsplit(".", 1)[0]
        body = JobCreate(
            env=self.target.env,
            query=self.target.query,
            request=JOB_REQUEST.model_copy(update={"seed": self.rng.randrange(1, 2**31)}),
            out_map=f"{stem}.map",
            out_path=f"{stem}.path",
        )
        job = await self.api.call(
            routes.START_JOB, json=body.model_dump(mode="json"), workspace_id=workspace
        )
        deadline = time.monotonic() + JOB_TIMEOUT
        while not job.state.finished:
            if time.monotonic() > deadline:
                raise TimeoutError(f"job {job.id} is still {job.state} after {JOB_TIMEOUT:g} s")
            await asyncio.sleep(POLL_INTERVAL)
            job = await self.api.call(routes.JOB, workspace_id=workspace, job_id=job.id)
        if job.state is not JobState.SUCCEEDED:
            raise RuntimeError(f"job {job.id} {job.state}: {job.error}")

    async def snapshot(self) -> None:
        """A small picture of a path frame from a camera, both drawn at random so that the
        picture cache answers few of them."""
        width, height = SNAPSHOT_SIZE
        params: dict[str, str | int] = {"width": width, "height": height}
        params["frame"] = self.rng.randrange(max(1, self.target.frames))
        camera = self.rng.choice((None, *CAMERAS))
        if camera is not None:
            params["camera"] = camera
        answer = await self.api.send(SNAPSHOT, params=params, workspace_id=self.target.workspace)
        if answer.headers.get("content-type") != "image/png":
            raise ValueError(f"a snapshot came as {answer.headers.get('content-type')!r}")


async def _simulate(
    user: _User, mix: _Mix, result: LoadResult, deadline: float, think: float
) -> None:
    while time.monotonic() < deadline:
        action = mix.next()
        started = time.perf_counter()
        try:
            await user.act(action)
        except Exception as error:  # every failure is a finding of the run
            result.errors.append(LoadError(action, reason_of(error)))
        else:
            result.latencies[action].append(time.perf_counter() - started)
        pause = min(user.rng.uniform(0, 2 * think), deadline - time.monotonic())
        await asyncio.sleep(max(0.0, pause))


async def run_load(
    target: Target,
    *,
    users: int = 50,
    seconds: float = 60.0,
    weights: Mapping[Action, float] = WEIGHTS,
    think: float = THINK,
    seed: int = 1,
) -> LoadResult:
    """``users`` simulated users doing weighted actions for ``seconds`` (each waits a
    random think time between two), with the tokens of ``target`` in turn."""
    mix = _Mix(weights)
    result = LoadResult(users=users, seconds=seconds)
    deadline = time.monotonic() + seconds
    # An action begun just before the deadline may still wait out its requests or its job.
    grace = 4 * REQUEST_TIMEOUT + JOB_TIMEOUT
    async with _http() as http:
        simulated = [
            _User(
                _Api(http, target.base, _bearer(target.tokens[n % len(target.tokens)])),
                target,
                f"{FOLDER}/user-{n}.txt",
                random.Random(seed * 1_000_003 + n),
            )
            for n in range(users)
        ]
        tasks = [
            asyncio.create_task(_simulate(user, mix, result, deadline, think)) for user in simulated
        ]
        _done, pending = await asyncio.wait(tasks, timeout=seconds + grace)
        for task in pending:
            task.cancel()
            result.errors.append(
                LoadError("run", f"a user was still busy {grace:g} s after the end")
            )
        await asyncio.gather(*pending, return_exceptions=True)
    return result


def socket_url(base: str, workspace: str) -> str:
    """The workspace's WebSocket URL at the service ``base`` (ws:, or wss: behind HTTPS)."""
    scheme, rest = base.split("://", 1)
    return f"{'wss' if scheme == 'https' else 'ws'}://{rest}/ws/workspaces/{workspace}"


class _Heard:
    """When each socket heard each revision of the broadcast file announced."""

    def __init__(self, path: str) -> None:
        self.path = path
        self.clients = 0
        self.arrivals: defaultdict[int, list[float]] = defaultdict(list)
        self.everyone: defaultdict[int, asyncio.Event] = defaultdict(asyncio.Event)
        self.last = time.monotonic()

    def message(self, text: str | bytes) -> None:
        now = time.perf_counter()
        self.last = time.monotonic()
        message = json.loads(text)
        if message.get("type") != "event" or message.get("kind") != "files_changed":
            return
        for changed in message["payload"]["files"]:
            if changed["path"] == self.path:
                revision = changed["revision"]
                self.arrivals[revision].append(now)
                if len(self.arrivals[revision]) >= self.clients:
                    self.everyone[revision].set()

    async def quiet(self, seconds: float, timeout: float) -> bool:
        """Whether no socket heard anything for ``seconds`` before ``timeout`` ran out."""
        limit = time.monotonic() + timeout
        while time.monotonic() - self.last < seconds:
            if time.monotonic() > limit:
                return False
            await asyncio.sleep(seconds / 5)
        return True


async def _listen(socket: ClientConnection, heard: _Heard, result: FanoutResult) -> None:
    """Hear a socket until it closes; a close before the run's end is an error."""
    try:
        async for text in socket:
            heard.message(text)
    except ConnectionClosed as closed:
        reason = f"closed: {closed}"
    except Exception as error:  # a message that is not what the API documents
        reason = reason_of(error)
    else:
        reason = f"closed by the server ({socket.close_code})"
    result.errors.append(LoadError("socket", reason))


async def run_fanout(
    target: Target, *, sockets: int = 200, broadcasts: int = 20, timeout: float = SOCKET_TIMEOUT
) -> FanoutResult:
    """``sockets`` clients on the workspace's WebSocket (the tokens of ``target`` in turn);
    then ``broadcasts`` times, a save of one file, whose ``files_changed`` event each client
    should hear, timed from just before the save's request."""
    result = FanoutResult(sockets=sockets)
    heard = _Heard(f"{FOLDER}/broadcast.txt")
    url = socket_url(target.base, target.workspace)
    gate = asyncio.Semaphore(CONNECTING)
    connected: list[ClientConnection] = []
    listeners: list[asyncio.Task[None]] = []

    async def join(number: int) -> None:
        """Open a socket and hear it from the start (unheard, its queue would fill)."""
        token = target.tokens[number % len(target.tokens)]
        try:
            async with gate:
                socket = await connect(url, additional_headers=_bearer(token), open_timeout=timeout)
        except Exception as error:
            result.errors.append(LoadError("connect", reason_of(error)))
            return
        connected.append(socket)
        listeners.append(asyncio.create_task(_listen(socket, heard, result)))

    try:
        await asyncio.gather(*(join(n) for n in range(sockets)))
        result.connected = heard.clients = len(connected)
        if not await heard.quiet(QUIET, timeout):
            result.errors.append(
                LoadError("connect", f"the sockets still talked after {timeout:g} s")
            )
        async with _http() as http:
            sender = _User(
                _Api(http, target.base, _bearer(target.tokens[0])),
                target,
                heard.path,
                random.Random(),
            )
            for _ in range(broadcasts):
                await _broadcast(sender, heard, result, timeout)
                await asyncio.sleep(BROADCAST_GAP)
    finally:
        for task in listeners:
            task.cancel()
        await asyncio.gather(*listeners, return_exceptions=True)
        await asyncio.gather(*(s.close() for s in connected), return_exceptions=True)
    return result


async def _broadcast(sender: _User, heard: _Heard, result: FanoutResult, timeout: float) -> None:
    sent = time.perf_counter()
    try:
        saved = await sender.save()
    except Exception as error:
        result.errors.append(LoadError("broadcast", reason_of(error)))
        return
    result.broadcasts += 1
    with contextlib.suppress(TimeoutError):  # who missed it is counted below
        await asyncio.wait_for(heard.everyone[saved.revision].wait(), timeout)
    arrivals = heard.arrivals[saved.revision]
    result.latencies += [at - sent for at in arrivals]
    result.missed += heard.clients - len(arrivals)


async def run(
    url: str,
    username: str,
    password: str,
    *,
    users: int = 50,
    seconds: float = 60.0,
    sockets: int = 200,
    broadcasts: int = 20,
    demo: str = DEMO,
    think: float = THINK,
    weights: Mapping[Action, float] = WEIGHTS,
) -> Report:
    """The load run, then the fan-out (either skipped when given no users or sockets)."""
    async with prepared(url, username, password, tokens=max(users, 1), demo=demo) as target:
        load = None
        if users > 0:
            load = await run_load(
                target, users=users, seconds=seconds, weights=weights, think=think
            )
        fanout = None
        if sockets > 0:
            fanout = await run_fanout(target, sockets=sockets, broadcasts=broadcasts)
    return Report(load, fanout)
