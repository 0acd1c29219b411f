"""Real server processes for tests: a generic base, and PostgreSQL and Redis on top of it.

Tests talk to the same kind of servers production uses (docker-compose.yml), started here as
plain processes from Debian's packages, which `make test` installs. A missing binary is an error,
never a skip: a test that cannot reach its real dependency has not passed.
"""

from __future__ import annotations

import os
import pwd
import re
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import uuid
from abc import ABC, abstractmethod
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from types import TracebackType
from typing import IO, Self

import httpx2
import psycopg
import redis
from psycopg import sql

POSTGRES_ROOT = Path("/usr/lib/postgresql")
INSTALL_HINT = "`make test` installs Debian's {package} package (target system-deps)"


def free_port() -> int:
    """A TCP port on 127.0.0.1 that nothing listens on right now (the kernel picks it)."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as probe:
        probe.bind(("127.0.0.1", 0))
        port: int = probe.getsockname()[1]
        return port


def wait_until(
    predicate: Callable[[], bool],
    *,
    timeout: float,
    describe: str | Callable[[], str],
    interval: float = 0.05,
) -> None:
    """Poll ``predicate`` until it is true; on timeout raise with ``describe`` (e.g. a log).

    The predicate may raise to give up early (say, when the server process has died).
    """
    deadline = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() >= deadline:
            text = describe() if callable(describe) else describe
            raise TimeoutError(f"not ready after {timeout:g} s: {text}")
        time.sleep(interval)


def tail(path: Path, lines: int = 40) -> str:
    """The last lines of a log file, for error messages."""
    try:
        text = path.read_text(errors="replace")
    except FileNotFoundError:
        return "(no log written)"
    return "\n".join(text.splitlines()[-lines:]) or "(log is empty)"


@dataclass(frozen=True)
class Served:
    """A running ``vizmo serve``: its URL, process and log."""

    url: str
    process: subprocess.Popen[bytes]
    log: Path


SERVE_STARTUP = 60.0
"""Seconds a first ``vizmo serve`` start may take: migrations, the admin, and planning the
demos (about 10 s on an idle machine)."""


@contextmanager
def vizmo_serve(
    folder: Path, admin_password: str, settings: Mapping[str, str] | None = None
) -> Iterator[Served]:
    """``vizmo serve`` on a free port with its data and log in ``folder``, none of the
    caller's ``VIZMO_`` settings but ``settings`` (e.g. ``VIZMO_DATABASE_URL``), and
    ``admin_password``; ready (healthy) inside, stopped by SIGTERM after (killed, and an
    AssertionError, if it ignores it)."""
    port = free_port()
    env = {key: value for key, value in os.environ.items() if not key.startswith("VIZMO_")}
    env.update(settings or {})
    env["VIZMO_ADMIN_PASSWORD"] = admin_password
    log = folder / "serve.log"
    command = [sys.executable, "-m", "vizmo.cli", "serve", "--port", str(port)]
    command += ["--data", str(folder / "data")]
    with log.open("wb") as output:
        process = subprocess.Popen(
            command, stdin=subprocess.DEVNULL, stdout=output, stderr=subprocess.STDOUT, env=env
        )
    served = Served(f"http://127.0.0.1:{port}", process, log)

    def healthy() -> bool:
        if process.poll() is not None:
            raise RuntimeError(f"vizmo serve exited with {process.returncode}:\n{tail(log)}")
        try:
            return httpx2.get(f"{served.url}/api/v1/health", timeout=2).status_code == 200
        except httpx2.TransportError:
            return False

    try:
        wait_until(
            healthy,
            timeout=SERVE_STARTUP,
            describe=lambda: f"vizmo serve on port {port}:\n{tail(log)}",
            interval=0.2,
        )
        yield served
    finally:
        if process.poll() is None:
            process.terminate()
            try:
                process.wait(15)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()
                raise AssertionError(f"vizmo serve ignored SIGTERM:\n{tail(log)}") from None


class ServerError(RuntimeError):
    """A server would not start or a setup command failed; the message carries its log."""


class ServerProcess(ABC):
    """One real server process in a private temp dir, with its output captured in a log file.

    Subclasses say how to prepare the dir, which command to run and when the server is ready.
    ``start()`` picks a free port (retrying if another process takes it first), waits until the
    server is ready and fails fast with the log if it dies. ``stop()`` ends it and removes the dir.
    The server gets the parent-death signal ``stop_signal`` (via ``setpriv``), so a test run that
    is killed outright does not leave servers behind; start servers from a thread that lives as
    long as they should (pytest's main thread does).
    """

    name: str = "server"
    user: str | None = None  # run as this system user (only when we are root)
    stop_signal: signal.Signals = signal.SIGTERM
    startup_timeout: float = 30.0
    stop_timeout: float = 10.0
    port_attempts: int = 3
    probe_errors: tuple[type[Exception], ...] = (OSError,)  # what ready() raises while starting

    def __init__(self) -> None:
        self.directory: Path | None = None
        self.port = 0
        self.process: subprocess.Popen[bytes] | None = None
        self._log: IO[bytes] | None = None
        self._attempt_start = 0  # log offset where the current start attempt's output begins

    @property
    def log_path(self) -> Path:
        return self.workdir / f"{self.name}.log"

    @property
    def workdir(self) -> Path:
        if self.directory is None:
            raise ServerError(f"{self.name} is not started")
        return self.directory

    @abstractmethod
    def prepare(self) -> None:
        """Fill the fresh work dir before the first start (e.g. initdb)."""

    @abstractmethod
    def command(self) -> list[str]:
        """The server's command line; ``self.port`` is already chosen."""

    @abstractmethod
    def ready(self) -> bool:
        """Whether the server answers requests yet (a cheap probe; False while starting)."""

    def after_start(self) -> None:  # noqa: B027 - an optional hook, not an abstract step
        """Set up what the tests need once the server answers (e.g. create a database)."""

    def _run_as(self) -> pwd.struct_passwd | None:
        """The account to switch to, or None to keep ours."""
        if self.user is None or os.geteuid() != 0:
            return None
        try:
            return pwd.getpwnam(self.user)
        except KeyError:
            raise ServerError(
                f"{self.name} must not run as root and there is no {self.user!r} user to run "
                f"it as; {INSTALL_HINT.format(package=self.name)} which creates it"
            ) from None

    def spawn(
        self, argv: Sequence[str], *, env: Mapping[str, str] | None = None
    ) -> subprocess.Popen[bytes]:
        """Start ``argv`` as the server's user, output appended to the log."""
        account = self._run_as()
        prefix: list[str] = []
        if shutil.which("setpriv"):
            prefix = ["setpriv", "--pdeathsig", self.stop_signal.name.removeprefix("SIG"), "--"]
        if self._log is None:
            self._log = self.log_path.open("ab", buffering=0)
        return subprocess.Popen(
            [*prefix, *argv],
            stdin=subprocess.DEVNULL,
            stdout=self._log,
            stderr=subprocess.STDOUT,
            cwd=self.workdir,
            env={**os.environ, "LC_ALL": "C", **(env or {})},
            user=account.pw_uid if account else None,
            group=account.pw_gid if account else None,
            extra_groups=[] if account else None,
            start_new_session=True,  # a Ctrl-C in the terminal reaches pytest, not the server
        )

    def run(self, argv: Sequence[str], *, timeout: float = 120.0) -> None:
        """Run a setup command to the end as the server's user; raise with the log if it fails."""
        self.log(f"$ {' '.join(argv)}")
        process = self.spawn(argv)
        try:
            code = process.wait(timeout)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()
            raise ServerError(
                f"{argv[0]} took over {timeout:g} s:\n{tail(self.log_path)}"
            ) from None
        if code != 0:
            raise ServerError(f"{argv[0]} failed (exit {code}):\n{tail(self.log_path)}")

    def log(self, line: str) -> None:
        """Add a line of our own to the server log (commands run, restarts)."""
        if self._log is None:
            self._log = self.log_path.open("ab", buffering=0)
        self._log.write(f"[tests.servers] {line}\n".encode())

    def start(self) -> Self:
        """Make the work dir, prepare it, start the server and wait until it is ready."""
        if self.process is not None:
            raise ServerError(f"{self.name} is already running")
        account = self._run_as()
        # Another user must reach the dir: /tmp is world-traversable, $TMPDIR may not be.
        parent = "/tmp" if account else None
        self.directory = Path(tempfile.mkdtemp(prefix=f"vizmo-{self.name}-", dir=parent))
        try:
            if account:
                os.chown(self.directory, account.pw_uid, account.pw_gid)
            self.prepare()
            self._start_listening()
            self.after_start()
        except BaseException:
            self.stop()
            raise
        return self

    def _start_listening(self) -> None:
        for attempt in range(1, self.port_attempts + 1):
            self.port = free_port()
            self.log(f"starting on port {self.port}")
            self._attempt_start = self.log_path.stat().st_size
            self.process = self.spawn(self.command())
            try:
                wait_until(
                    self._ready_or_died,
                    timeout=self.startup_timeout,
                    describe=lambda: (
                        f"{self.name} on port {self.port}; its log:\n{tail(self.log_path)}"
                    ),
                )
                return
            except _PortTakenError:
                self.process = None
                if attempt == self.port_attempts:
                    raise ServerError(
                        f"{self.name}: port taken {attempt} times in a row; its log:\n"
                        f"{tail(self.log_path)}"
                    ) from None
            except TimeoutError as error:
                raise ServerError(str(error)) from None

    def _ready_or_died(self) -> bool:
        assert self.process is not None
        code = self.process.poll()
        if code is not None:
            with self.log_path.open("rb") as log:
                log.seek(self._attempt_start)
                if b"already in use" in log.read():
                    raise _PortTakenError
            raise ServerError(
                f"{self.name} exited with code {code} while starting; its log:\n"
                f"{tail(self.log_path)}"
            )
        try:
            return self.ready()
        except self.probe_errors:
            return False

    def stop(self) -> None:
        """End the server (``stop_signal``, then SIGKILL after ``stop_timeout``), remove the dir."""
        process, self.process = self.process, None
        if process is not None and process.poll() is None:
            process.send_signal(self.stop_signal)
            try:
                process.wait(self.stop_timeout)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()
        if self._log is not None:
            self._log.close()
            self._log = None
        if self.directory is not None:
            shutil.rmtree(self.directory, ignore_errors=True)
            self.directory = None

    def __enter__(self) -> Self:
        return self.start()

    def __exit__(
        self,
        kind: type[BaseException] | None,
        error: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        self.stop()


class _PortTakenError(Exception):
    """The server lost the race for its port to another process; try another port."""


def _version_key(path: Path) -> tuple[int, ...]:
    return tuple(int(part) for part in re.findall(r"\d+", path.parent.parent.name)) or (0,)


def find_postgres_bindir(root: Path = POSTGRES_ROOT) -> Path:
    """The bin dir of the newest PostgreSQL in Debian's layout (``root/<ver>/bin``)."""
    found = [
        initdb.parent
        for initdb in sorted(root.glob("*/bin/initdb"), key=_version_key)
        if (initdb.parent / "postgres").is_file()
    ]
    if not found:
        raise ServerError(
            f"no PostgreSQL server binaries under {root}/<version>/bin; "
            f"{INSTALL_HINT.format(package='postgresql')}"
        )
    return found[-1]


class PostgresServer(ServerProcess):
    """A throwaway PostgreSQL cluster on 127.0.0.1, tuned for speed over durability.

    ``url`` points at the database ``vizmo_test``; ``create_database()`` makes more, one per test.
    Authentication is ``trust`` as the superuser ``postgres``: the server listens only on
    loopback and a socket dir inside its private temp dir.
    """

    name = "postgresql"
    user = "postgres"  # PostgreSQL refuses to run as root; Debian's package creates this user
    stop_signal = signal.SIGQUIT  # immediate shutdown: nothing here needs to survive
    probe_errors = (OSError, psycopg.Error)
    database = "vizmo_test"
    superuser = "postgres"
    settings: Mapping[str, str] = {
        "fsync": "off",
        "synchronous_commit": "off",
        "full_page_writes": "off",
        "max_connections": "100",
        "shared_buffers": "32MB",  # one server per xdist worker: keep each small
        "listen_addresses": "127.0.0.1",
    }

    def __init__(
        self, *, root: Path = POSTGRES_ROOT, settings: Mapping[str, str] | None = None
    ) -> None:
        super().__init__()
        self.bindir = find_postgres_bindir(root)
        self.settings = {**self.settings, **(settings or {})}

    @property
    def data_dir(self) -> Path:
        return self.workdir / "data"

    @property
    def socket_dir(self) -> Path:
        return self.workdir / "socket"

    @property
    def url(self) -> str:
        """SQLAlchemy URL of the test database, e.g. for ``create_engine``."""
        return self.database_url(self.database)

    def database_url(self, database: str) -> str:
        """SQLAlchemy URL (psycopg 3 driver) of a database on this server."""
        return f"postgresql+psycopg://{self.superuser}@127.0.0.1:{self.port}/{database}"

    def prepare(self) -> None:
        account = self._run_as()
        self.socket_dir.mkdir(mode=0o700)
        if account:
            os.chown(self.socket_dir, account.pw_uid, account.pw_gid)
        self.run(
            [
                str(self.bindir / "initdb"),
                f"--pgdata={self.data_dir}",
                f"--username={self.superuser}",
                "--auth=trust",
                "--encoding=UTF8",
                "--locale=C",
                "--no-sync",
            ]
        )

    def command(self) -> list[str]:
        settings = {
            **self.settings,
            "port": str(self.port),
            "unix_socket_directories": str(self.socket_dir),
        }
        options = [part for key, value in settings.items() for part in ("-c", f"{key}={value}")]
        return [str(self.bindir / "postgres"), "-D", str(self.data_dir), *options]

    def connect(self, database: str = "postgres") -> psycopg.Connection[tuple[object, ...]]:
        """A psycopg autocommit connection as the superuser, for administration."""
        return psycopg.connect(
            host="127.0.0.1",
            port=self.port,
            user=self.superuser,
            dbname=database,
            connect_timeout=2,
            autocommit=True,
        )

    def ready(self) -> bool:
        with self.connect() as connection:
            connection.execute("SELECT 1")
        return True

    def after_start(self) -> None:
        self.create_database(self.database)

    def create_database(self, name: str | None = None) -> str:
        """Create an empty database (a unique name unless given) and return its name."""
        name = name or f"test_{uuid.uuid4().hex[:16]}"
        with self.connect() as connection:
            connection.execute(
                sql.SQL("CREATE DATABASE {} TEMPLATE template0").format(sql.Identifier(name))
            )
        return name

    def drop_database(self, name: str) -> None:
        """Drop a database, ending any sessions still connected to it."""
        with self.connect() as connection:
            connection.execute(
                sql.SQL("DROP DATABASE IF EXISTS {} WITH (FORCE)").format(sql.Identifier(name))
            )


def find_redis_server() -> str:
    """The ``redis-server`` binary (Debian's package)."""
    found = shutil.which("redis-server")
    if found is None:
        raise ServerError(f"no redis-server on PATH; {INSTALL_HINT.format(package='redis-server')}")
    return found


class RedisServer(ServerProcess):
    """A throwaway Redis on 127.0.0.1 that keeps nothing on disk (no snapshots, no AOF).

    ``url(db)`` is the ``redis://`` URL of one of its 16 databases; ``flush(db)`` empties one.
    """

    name = "redis"
    stop_signal = signal.SIGTERM
    probe_errors = (OSError, redis.RedisError)

    def __init__(self) -> None:
        super().__init__()
        self.binary = find_redis_server()

    def prepare(self) -> None:
        """Nothing to prepare: the server starts empty and saves nothing."""

    def command(self) -> list[str]:
        settings = {
            "port": str(self.port),
            "bind": "127.0.0.1",
            "dir": str(self.workdir),
            "save": "",
            "appendonly": "no",
            "daemonize": "no",
            "databases": "16",
        }
        return [
            self.binary,
            *(part for key, value in settings.items() for part in (f"--{key}", value)),
        ]

    def url(self, db: int = 0) -> str:
        return f"redis://127.0.0.1:{self.port}/{db}"

    def client(self, db: int = 0) -> redis.Redis:
        return redis.Redis.from_url(self.url(db), socket_timeout=2)

    def ready(self) -> bool:
        with self.client() as connection:
            return bool(connection.ping())

    def flush(self, db: int = 0) -> None:
        with self.client(db) as connection:
            connection.flushdb()


@contextmanager
def stopped(server: ServerProcess, *, kill: bool = False) -> Iterator[None]:
    """The server's process ended (``stop_signal``, or SIGKILL with ``kill``) inside, and
    started again after on the same port and work dir, with what it had kept on disk: a
    server that goes away and comes back, as in a restart or a crash."""
    process = server.process
    if process is None:
        raise ServerError(f"{server.name} is not running")
    server.log("stopped by the test" + (" (SIGKILL)" if kill else ""))
    if kill:
        process.kill()
    else:
        process.send_signal(server.stop_signal)
    process.wait(server.stop_timeout)
    try:
        yield
    finally:
        server.log(f"starting again on port {server.port}")
        server.process = server.spawn(server.command())
        wait_until(
            server._ready_or_died,
            timeout=server.startup_timeout,
            describe=lambda: f"{server.name} to come back; its log:\n{tail(server.log_path)}",
        )


def processes(naming: bytes, *, parent: int | None = None) -> list[int]:
    """The ids of the live processes whose command line holds ``naming`` (and, given
    ``parent``, that are its children): to find, and kill by id, a process a test did not
    start itself (a job's process, a renderer's Chromium)."""
    found = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            status = (entry / "stat").read_text().rsplit(")", 1)[1].split()
            command = (entry / "cmdline").read_bytes()
        except OSError:
            continue
        if status[0] == "Z" or naming not in command:
            continue
        if parent is None or int(status[1]) == parent:
            found.append(int(entry.name))
    return found


def alive(pid: int) -> bool:
    """Whether a process runs (a zombie, dead but not yet reaped, does not)."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except FileNotFoundError:
        return False
