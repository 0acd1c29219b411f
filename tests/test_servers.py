"""The real servers tests use (tests/servers.py) start, answer SQL, isolate tests and clean up."""

from __future__ import annotations

import os
import socket
import time
from pathlib import Path

import psycopg
import pytest
from sqlalchemy import create_engine, inspect, make_url, text

from tests import servers
from tests.servers import (
    PostgresServer,
    ServerError,
    find_postgres_bindir,
    free_port,
    wait_until,
)


def test_postgres_answers_real_queries(postgres_url: str) -> None:
    engine = create_engine(postgres_url)
    try:
        with engine.begin() as connection:
            version = connection.execute(text("SELECT version()")).scalar_one()
            assert str(version).startswith("PostgreSQL ")
            connection.execute(text("CREATE TABLE greeting (id serial PRIMARY KEY, word text)"))
            connection.execute(
                text("INSERT INTO greeting (word) VALUES (:a), (:b)"), [{"a": "hello", "b": "ü"}]
            )
            rows = connection.execute(text("SELECT word FROM greeting ORDER BY id")).scalars()
            assert list(rows) == ["hello", "ü"]
            connection.execute(text("DROP TABLE greeting"))
    finally:
        engine.dispose()


def test_url_is_the_documented_sqlalchemy_url(postgres_server: PostgresServer) -> None:
    url = make_url(postgres_server.url)
    assert url.drivername == "postgresql+psycopg"
    assert (url.username, url.password) == ("postgres", None)
    assert (url.host, url.port, url.database) == ("127.0.0.1", postgres_server.port, "vizmo_test")


def test_server_runs_with_test_settings(postgres_url: str, postgres_server: PostgresServer) -> None:
    engine = create_engine(postgres_url)
    try:
        with engine.connect() as connection:

            def show(name: str) -> str:
                return str(connection.execute(text(f"SHOW {name}")).scalar_one())

            assert show("fsync") == "off"
            assert show("synchronous_commit") == "off"
            assert show("full_page_writes") == "off"
            assert show("max_connections") == "100"
            assert show("listen_addresses") == "127.0.0.1"
            assert show("server_encoding") == "UTF8"
            assert show("unix_socket_directories") == str(postgres_server.socket_dir)
            user = connection.execute(text("SELECT current_user")).scalar_one()
            assert user == "postgres"
    finally:
        engine.dispose()
    assert postgres_server.socket_dir.is_relative_to(postgres_server.workdir)
    assert (postgres_server.socket_dir / f".s.PGSQL.{postgres_server.port}").exists()


@pytest.mark.parametrize("turn", ["first", "second"])
def test_each_test_gets_a_fresh_empty_database(postgres_database_url: str, turn: str) -> None:
    """Both turns create the same table: either would fail if it saw the other's database."""
    engine = create_engine(postgres_database_url)
    try:
        assert inspect(engine).get_table_names() == []
        with engine.begin() as connection:
            connection.execute(text("CREATE TABLE mine (turn text)"))
            connection.execute(text("INSERT INTO mine VALUES (:turn)"), {"turn": turn})
        assert inspect(engine).get_table_names() == ["mine"]
    finally:
        engine.dispose()
    assert make_url(postgres_database_url).database != "vizmo_test"


def test_databases_are_dropped_even_with_sessions_open(postgres_server: PostgresServer) -> None:
    name = postgres_server.create_database()
    with postgres_server.connect(name) as session:  # still open: the drop must end it
        session.execute("SELECT 1")
        postgres_server.drop_database(name)
        with pytest.raises(psycopg.OperationalError):
            session.execute("SELECT 1")
    with postgres_server.connect() as admin:
        found = admin.execute("SELECT 1 FROM pg_database WHERE datname = %s", [name]).fetchall()
    assert found == []


def test_start_and_stop_leave_nothing_behind() -> None:
    started = time.perf_counter()
    server = PostgresServer().start()
    startup = time.perf_counter() - started
    directory, port, process = server.workdir, server.port, server.process
    assert process is not None
    assert directory.is_dir()
    if os.geteuid() == 0:  # PostgreSQL refuses root: it must run as the postgres user
        assert server.data_dir.owner() == "postgres"
    with server.connect(server.database) as connection:
        assert connection.execute("SELECT current_database()").fetchone() == ("vizmo_test",)
    started = time.perf_counter()
    server.stop()
    shutdown = time.perf_counter() - started
    assert process.poll() is not None
    assert not directory.exists()
    with pytest.raises(ConnectionRefusedError), socket.create_connection(("127.0.0.1", port), 1):
        pass
    assert startup < 30 and shutdown < 10, (startup, shutdown)
    server.stop()  # stopping twice is harmless


def test_a_server_that_dies_while_starting_fails_fast_with_its_log() -> None:
    server = PostgresServer(settings={"max_connections": "-5"})
    started = time.perf_counter()
    with pytest.raises(ServerError, match=r"(?s)exited with code.*max_connections"):
        server.start()
    assert time.perf_counter() - started < 15  # noticed the exit, did not sit out the timeout
    assert server.directory is None and server.process is None


def test_a_port_taken_before_the_server_binds_it_is_retried(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    with socket.socket() as squatter:
        squatter.bind(("127.0.0.1", 0))
        squatter.listen()
        taken = squatter.getsockname()[1]
        ports = iter([taken, free_port()])
        monkeypatch.setattr(servers, "free_port", lambda: next(ports))
        with PostgresServer() as server:
            assert server.port != taken
            assert "already in use" in server.log_path.read_text()
            with server.connect() as connection:
                assert connection.execute("SELECT 1").fetchone() == (1,)


def test_missing_binaries_say_how_to_install_them(tmp_path: Path) -> None:
    with pytest.raises(RuntimeError, match=r"make test.*postgresql"):
        find_postgres_bindir(tmp_path)
    with pytest.raises(RuntimeError, match=r"make test.*postgresql"):
        PostgresServer(root=tmp_path)


def test_the_newest_postgresql_version_is_picked(tmp_path: Path) -> None:
    for version in ["9.6", "15", "13"]:
        bindir = tmp_path / version / "bin"
        bindir.mkdir(parents=True)
        (bindir / "initdb").touch()
        (bindir / "postgres").touch()
    (tmp_path / "17" / "bin").mkdir(parents=True)  # client-only install: no server binaries
    (tmp_path / "17" / "bin" / "initdb").touch()
    assert find_postgres_bindir(tmp_path) == tmp_path / "15" / "bin"


def test_free_port_can_be_bound() -> None:
    port = free_port()
    assert 1024 <= port <= 65535
    with socket.socket() as listener:
        listener.bind(("127.0.0.1", port))


def test_wait_until_reports_what_it_waited_for() -> None:
    calls = []

    def never() -> bool:
        calls.append(1)
        return False

    with pytest.raises(TimeoutError, match="the log says: nope"):
        wait_until(never, timeout=0.2, describe=lambda: "the log says: nope", interval=0.01)
    assert len(calls) > 1
    wait_until(lambda: True, timeout=0, describe="instant")
