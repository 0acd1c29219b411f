"""Shared fixtures: real servers (tests/servers.py), one per xdist worker, started on first use."""

from __future__ import annotations

import re
import uuid
from collections.abc import Iterator

import pytest
from hypothesis import settings

from tests.servers import PostgresServer, RedisServer

# No per-example deadline: the suite shares two cores with browsers and servers, so an
# example's time says nothing about the code (speed is measured by bench/, not by tests).
settings.register_profile("vizmo", deadline=None)
settings.load_profile("vizmo")


@pytest.fixture(scope="session")
def postgres_server() -> Iterator[PostgresServer]:
    """One PostgreSQL server per xdist worker (session scope is per worker), stopped at the end."""
    with PostgresServer() as server:
        yield server


@pytest.fixture(scope="session")
def postgres_url(postgres_server: PostgresServer) -> str:
    """SQLAlchemy URL of the worker's shared ``vizmo_test`` database (not reset between tests)."""
    return postgres_server.url


@pytest.fixture
def postgres_database_url(
    postgres_server: PostgresServer, request: pytest.FixtureRequest
) -> Iterator[str]:
    """SQLAlchemy URL of a new empty database for this test alone, dropped afterwards.

    The name starts with the test's name so a leftover is easy to trace; dropping forces out
    sessions a test left open (an engine not disposed), so it cannot fail the next test.
    """
    stem = re.sub(r"[^a-z0-9]+", "_", request.node.name.lower()).strip("_")[:40]
    name = postgres_server.create_database(f"t_{stem}_{uuid.uuid4().hex[:8]}")
    yield postgres_server.database_url(name)
    postgres_server.drop_database(name)


@pytest.fixture(scope="session")
def redis_server() -> Iterator[RedisServer]:
    """One Redis server per xdist worker, started on first use, stopped at the end."""
    with RedisServer() as server:
        yield server
