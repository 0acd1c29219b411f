"""The web app's security basics: the policy's headers on every answer, no cross-origin
reads unless origins are configured, failed logins rate-limited per client, and no
credential in the server's log."""

from __future__ import annotations

import logging
import sys
from collections.abc import Iterator
from pathlib import Path

import httpx2
import pytest
from fastapi.testclient import TestClient
from websockets.exceptions import InvalidStatus, WebSocketException
from websockets.sync.client import connect

from tests import api_support
from tests.api_support import ADMIN_PASSWORD, API, Api, error_of, make_app
from tests.servers import vizmo_serve
from vizmo.api.security import PAGE_POLICY
from vizmo.redact import RedactSecrets, redacted

fast_passwords = api_support.fast_passwords
EVIL = "https://evil.example"


@pytest.fixture
def app(tmp_path: Path, fast_passwords: None) -> Iterator[Api]:
    with Api(make_app(tmp_path / "data", None, login_burst=3, login_rate=1)) as api:
        yield api


def test_every_answer_carries_the_policys_headers(app: Api) -> None:
    client = app.anonymous()
    for answer in (
        client.get("/"),  # the web app's page
        client.get(f"{API}/health"),
        client.get(f"{API}/workspaces"),  # a 401
        client.get("/assets/nothing.js"),  # a 404
    ):
        headers = answer.headers
        assert headers["x-content-type-options"] == "nosniff", answer.url
        assert headers["x-frame-options"] == "DENY"
        assert headers["referrer-policy"] == "same-origin"
        assert headers["content-security-policy"] == PAGE_POLICY
        assert "strict-transport-security" not in headers  # not served over HTTPS here
    policy = dict(p.strip().split(" ", 1) for p in PAGE_POLICY.split(";"))
    assert policy["script-src"] == "'self'"  # no inline script, no eval, nothing from elsewhere
    assert policy["frame-ancestors"] == "'none'" and policy["object-src"] == "'none'"
    assert "https:" not in PAGE_POLICY and "*" not in PAGE_POLICY
    docs = client.get(f"{API}/docs").headers["content-security-policy"]
    assert "https://cdn.jsdelivr.net" in docs and "frame-ancestors 'none'" in docs


def test_an_internal_error_carries_them_too(app: Api) -> None:
    def broken() -> None:
        raise RuntimeError("a bug")

    app.app.add_api_route(f"{API}/broken", broken)
    answer = TestClient(app.app, raise_server_exceptions=False).get(f"{API}/broken")
    assert answer.status_code == 500 and answer.json()["error"] == "internal"
    assert answer.headers["content-security-policy"] == PAGE_POLICY
    assert answer.headers["x-content-type-options"] == "nosniff"
    assert answer.headers["connection"] == "close"


def test_over_https_browsers_are_told_to_keep_to_it(tmp_path: Path, fast_passwords: None) -> None:
    with Api(make_app(tmp_path / "data", None, secure_cookies=True)) as secure:
        assert (
            secure.anonymous().get("/").headers["strict-transport-security"].startswith("max-age=")
        )


def test_no_other_origin_may_read_an_answer_unless_configured(
    app: Api, tmp_path: Path, fast_passwords: None
) -> None:
    client = app.anonymous()
    preflight = {"Origin": EVIL, "Access-Control-Request-Method": "PUT"}
    assert (
        "access-control-allow-origin"
        not in client.options(f"{API}/workspaces", headers=preflight).headers
    )
    read = client.get(f"{API}/health", headers={"Origin": EVIL})
    assert read.status_code == 200 and "access-control-allow-origin" not in read.headers
    friend = "https://lab.example"
    settings = {"cors_origins": (friend,)}
    with Api(make_app(tmp_path / "friendly", None, **settings)) as friendly:
        other = friendly.anonymous()
        allowed = other.options(
            f"{API}/workspaces", headers={**preflight, "Origin": friend}
        ).headers
        assert allowed["access-control-allow-origin"] == friend
        assert allowed["access-control-allow-credentials"] == "true"
        refused = other.options(f"{API}/workspaces", headers=preflight)
        assert "access-control-allow-origin" not in refused.headers
    with pytest.raises(ValueError, match="'\\*' is not one"):
        make_app(tmp_path / "any", None, cors_origins=("*",))


def test_failed_logins_are_limited_per_client(app: Api) -> None:
    client = app.anonymous()
    login = f"{API}/auth/login"
    wrong = {"username": "admin", "password": "guess"}
    right = {"username": "admin", "password": ADMIN_PASSWORD}
    assert client.post(login, json=wrong).status_code == 401
    for _ in range(3):  # logins that succeed do not count
        assert client.post(login, json=right).status_code == 200
    assert [client.post(login, json=wrong).status_code for _ in range(2)] == [401, 401]
    limited = client.post(login, json=wrong)  # the fourth failure: the burst was 3
    assert "too many failed logins" in error_of(limited, 429)["message"]
    assert int(limited.headers["Retry-After"]) >= 1
    # Guessing is held back even when the guess is right.
    assert client.post(login, json=right).status_code == 429


def test_wrong_old_passwords_count_as_failed_logins(app: Api) -> None:
    admin = app.admin
    change = {"old_password": "guess", "new_password": "a-new-password-1"}
    assert [admin.put(f"{API}/auth/password", json=change).status_code for _ in range(3)] == [
        403
    ] * 3
    limited = admin.put(f"{API}/auth/password", json=change)
    assert "too many failed logins" in error_of(limited, 429)["message"]


def test_credentials_are_redacted_from_log_lines() -> None:
    assert redacted("GET /ws/workspaces/1?token=abc.DEF-123&x=1 HTTP/1.1") == (
        "GET /ws/workspaces/1?token=[redacted]&x=1 HTTP/1.1"
    )
    assert redacted("cannot reach Redis at redis://:s3cret@db:6379/0") == (
        "cannot reach Redis at redis://:[redacted]@db:6379/0"
    )
    assert (
        redacted("postgresql://vizmo:pw@host/vizmo") == "postgresql://vizmo:[redacted]@host/vizmo"
    )
    assert redacted("no secret here: /api/v1/health") == "no secret here: /api/v1/health"
    assert redacted("/x?csrf_token=abc&page=2#top") == "/x?csrf_token=[redacted]&page=2#top"
    assert redacted("mytokens=3") == "mytokens=3"  # a name that only contains the word
    record = logging.LogRecord(
        "uvicorn.access", 20, "", 0, '%s - "%s" %d', ("1.2.3.4", "GET /?password=x", 200), None
    )
    assert RedactSecrets().filter(record) and record.getMessage() == (
        '1.2.3.4 - "GET /?password=[redacted]" 200'
    )
    # A credential in the template is redacted with its argument, and nothing is left over.
    templated = logging.LogRecord("x", 30, "", 0, "sent token=%s to %s", ("abc", "b"), None)
    assert (
        RedactSecrets().filter(templated) and templated.getMessage() == "sent token=[redacted] to b"
    )
    try:
        raise ValueError("cannot reach redis://:s3cret@db:6379")
    except ValueError:
        failed = logging.LogRecord("x", 40, "", 0, "failed", (), sys.exc_info())
    assert RedactSecrets().filter(failed) and failed.exc_text is not None
    assert "s3cret" not in failed.exc_text and ":[redacted]@db" in failed.exc_text


def test_the_servers_log_holds_no_token(tmp_path: Path) -> None:
    with vizmo_serve(tmp_path, "admin-password-1") as served:
        client = httpx2.Client(base_url=served.url, timeout=10)
        logged_in = client.post(
            f"{API}/auth/login", json={"username": "admin", "password": "admin-password-1"}
        )
        csrf = logged_in.json()["csrf"]
        made = client.post(
            f"{API}/auth/tokens", json={"name": "log"}, headers={"X-CSRF-Token": csrf}
        )
        token = made.json()["token"]
        assert client.get(f"{API}/health", params={"token": token}).status_code == 200
        socket_url = served.url.replace("http", "ws") + f"/ws/workspaces/nowhere?token={token}"
        with (
            pytest.raises((InvalidStatus, WebSocketException)),
            connect(socket_url, open_timeout=10) as socket,
        ):
            socket.recv(timeout=10)  # closed: no such workspace
        log = served.log.read_text()
    assert "token=[redacted]" in log  # the lines are there, the token is not
    assert token not in log and "admin-password-1" not in log
