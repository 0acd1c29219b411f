"""Logging in and out, CSRF, API tokens, passwords, user administration, the first start's
admin, and the shape of every error; on SQLite and PostgreSQL."""

from __future__ import annotations

import re
from http.cookies import SimpleCookie
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from tests import api_support
from tests.api_support import API, ERROR_KEYS, Api, error_of, password_of
from vizmo.api.app import build_services, create_app, start
from vizmo.api.settings import Settings

database_url = api_support.database_url
fast_passwords = api_support.fast_passwords
api = api_support.api


def cookies_of(response) -> dict[str, SimpleCookie]:
    """Each Set-Cookie header, by cookie name."""
    found = {}
    for header in response.headers.get_list("set-cookie"):
        cookie: SimpleCookie = SimpleCookie()
        cookie.load(header)
        (name,) = cookie.keys()
        found[name] = cookie
    return found


def login(client: TestClient, username: str, password: str):
    return client.post(f"{API}/auth/login", json={"username": username, "password": password})


def test_login_sets_the_session_and_csrf_cookies(api: Api) -> None:
    api.create_user("sam")
    client = api.anonymous()
    response = login(client, "sam", password_of("sam"))
    assert response.status_code == 200, response.text
    body = response.json()
    assert body["user"]["username"] == "sam" and not body["user"]["is_admin"]
    cookies = cookies_of(response)
    assert set(cookies) == {"vizmo_session", "vizmo_csrf"}
    session = cookies["vizmo_session"]["vizmo_session"]
    csrf = cookies["vizmo_csrf"]["vizmo_csrf"]
    assert session["httponly"] is True and session["samesite"].lower() == "lax"
    assert not csrf["httponly"] and csrf["samesite"].lower() == "lax"
    assert session["path"] == csrf["path"] == "/"
    assert csrf.value == body["csrf"] and len(csrf.value) >= 20
    assert len(session.value) >= 32 and session.value != csrf.value
    assert not session["secure"], "Secure only when configured for HTTPS"
    me = client.get(f"{API}/auth/me")
    assert me.status_code == 200 and me.json()["user"]["username"] == "sam"
    assert me.json()["csrf"] == body["csrf"]


def test_secure_cookies_when_configured(tmp_path: Path, fast_passwords: None) -> None:
    app = create_app(
        Settings(
            data=tmp_path, admin_password="admin-password-1", seed_demos=False, secure_cookies=True
        )
    )
    with TestClient(app, base_url="https://testserver") as client:
        response = login(client, "admin", "admin-password-1")
        assert response.status_code == 200, response.text
        cookies = cookies_of(response)
        assert cookies["vizmo_session"]["vizmo_session"]["secure"] is True
        assert cookies["vizmo_csrf"]["vizmo_csrf"]["secure"] is True


def test_wrong_password_is_refused(api: Api) -> None:
    api.create_user("sam")
    wrong = login(api.anonymous(), "sam", "not the password")
    body = error_of(wrong, 401)
    assert body["error"] == "bad_credentials"
    assert "set-cookie" not in wrong.headers
    nobody = login(api.anonymous(), "nobody", "not the password")
    assert error_of(nobody, 401) == body, "an unknown name gets the same answer"


def test_unsafe_requests_with_a_cookie_need_the_csrf_token(api: Api) -> None:
    api.create_user("sam")
    client = api.login("sam")
    csrf = client.headers.pop("X-CSRF-Token")
    assert client.get(f"{API}/workspaces").status_code == 200, "safe methods need no token"
    missing = client.post(f"{API}/workspaces", json={"name": "w"})
    assert error_of(missing, 403)["error"] == "csrf"
    wrong = client.post(f"{API}/workspaces", json={"name": "w"}, headers={"X-CSRF-Token": "x"})
    assert error_of(wrong, 403)["error"] == "csrf"
    assert client.get(f"{API}/workspaces").json() == [], "the refused requests created nothing"
    right = client.post(f"{API}/workspaces", json={"name": "w"}, headers={"X-CSRF-Token": csrf})
    assert right.status_code == 201, right.text


def test_bearer_tokens_need_no_csrf(api: Api) -> None:
    client = api.token_client("tina")
    created = client.post(f"{API}/workspaces", json={"name": "by token"})
    assert created.status_code == 201, created.text
    assert client.get(f"{API}/auth/me").json()["csrf"] is None


def test_tokens_are_shown_once_and_revocable(api: Api) -> None:
    api.create_user("tina")
    session = api.login("tina")
    created = session.post(f"{API}/auth/tokens", json={"name": "laptop"})
    assert created.status_code == 201, created.text
    token = created.json()
    secret = token["token"]
    assert secret.startswith("vzt_") and len(secret) > 30
    assert token["prefix"] == secret[:12] and token["name"] == "laptop"
    listed = session.get(f"{API}/auth/tokens")
    assert listed.status_code == 200
    assert [(t["id"], t["name"], t["prefix"]) for t in listed.json()] == [
        (token["id"], "laptop", secret[:12])
    ]
    assert secret not in listed.text and "token" not in listed.json()[0]
    client = api.bearer(secret)
    assert client.get(f"{API}/auth/me").json()["user"]["username"] == "tina"
    used = session.get(f"{API}/auth/tokens").json()[0]
    assert used["last_used_at"] is not None
    other = api.token_client("other")
    assert error_of(other.delete(f"{API}/auth/tokens/{token['id']}"), 404)["error"] == "not_found"
    assert client.get(f"{API}/auth/me").status_code == 200, "only its owner revokes a token"
    assert session.delete(f"{API}/auth/tokens/{token['id']}").status_code == 204
    assert error_of(client.get(f"{API}/auth/me"), 401)["error"] == "not_authenticated"
    assert session.get(f"{API}/auth/tokens").json() == []
    error_of(session.delete(f"{API}/auth/tokens/{token['id']}"), 404)
    error_of(api.bearer("vzt_made-up").get(f"{API}/auth/me"), 401)


def test_logout_ends_the_session(api: Api) -> None:
    api.create_user("sam")
    client = api.login("sam")
    cookie = client.cookies["vizmo_session"]
    out = client.post(f"{API}/auth/logout")
    assert out.status_code == 204
    assert {"vizmo_session", "vizmo_csrf"} <= set(cookies_of(out)), "the cookies are dropped"
    error_of(client.get(f"{API}/auth/me"), 401)
    replay = api.anonymous()
    replay.cookies.set("vizmo_session", cookie)
    assert error_of(replay.get(f"{API}/auth/me"), 401)["error"] == "not_authenticated"


def test_password_change_ends_other_sessions(api: Api) -> None:
    api.create_user("sam")
    first, second = api.login("sam"), api.login("sam")
    token = api.token_client("sam")
    wrong = first.put(
        f"{API}/auth/password",
        json={"old_password": "not it at all", "new_password": "brand new password"},
    )
    assert error_of(wrong, 403)["error"] == "bad_credentials"
    assert second.get(f"{API}/auth/me").status_code == 200
    changed = first.put(
        f"{API}/auth/password",
        json={"old_password": password_of("sam"), "new_password": "brand new password"},
    )
    assert changed.status_code == 204, changed.text
    assert error_of(second.get(f"{API}/auth/me"), 401)["error"] == "not_authenticated"
    assert first.get(f"{API}/auth/me").status_code == 200, "the changing session stays"
    assert token.get(f"{API}/auth/me").status_code == 200, "API tokens stay"
    error_of(login(api.anonymous(), "sam", password_of("sam")), 401)
    assert login(api.anonymous(), "sam", "brand new password").status_code == 200
    short = api.login("sam", "brand new password").put(
        f"{API}/auth/password",
        json={"old_password": "brand new password", "new_password": "short"},
    )
    assert error_of(short, 400)["error"] == "invalid"


def test_admin_manages_users(api: Api) -> None:
    admin = api.admin
    created = admin.post(f"{API}/users", json={"username": "newbie", "password": "first password"})
    assert created.status_code == 201, created.text
    user = created.json()
    assert (user["username"], user["is_admin"], user["disabled"]) == ("newbie", False, False)
    again = admin.post(f"{API}/users", json={"username": "newbie", "password": "other password"})
    assert error_of(again, 409)["error"] == "conflict"
    error_of(admin.post(f"{API}/users", json={"username": "shorty", "password": "short"}), 400)
    error_of(admin.post(f"{API}/users", json={"username": "../x", "password": "long enough"}), 400)
    names = [u["username"] for u in admin.get(f"{API}/users").json()]
    assert names == ["admin", "newbie"]

    session = api.login("newbie", "first password")
    made = session.post(f"{API}/auth/tokens", json={"name": "script"})
    assert made.status_code == 201
    client = api.bearer(made.json()["token"])

    reset = admin.patch(f"{API}/users/{user['id']}", json={"password": "reset password"})
    assert reset.status_code == 200, reset.text
    error_of(login(api.anonymous(), "newbie", "first password"), 401)
    error_of(session.get(f"{API}/auth/me"), 401)
    assert login(api.anonymous(), "newbie", "reset password").status_code == 200

    disabled = admin.patch(f"{API}/users/{user['id']}", json={"disabled": True})
    assert disabled.status_code == 200 and disabled.json()["disabled"] is True
    assert error_of(client.get(f"{API}/auth/me"), 401)["error"] == "not_authenticated"
    error_of(login(api.anonymous(), "newbie", "reset password"), 401)
    enabled = admin.patch(f"{API}/users/{user['id']}", json={"disabled": False})
    assert enabled.status_code == 200
    assert client.get(f"{API}/auth/me").status_code == 200

    me = admin.get(f"{API}/auth/me").json()["user"]
    error_of(admin.patch(f"{API}/users/{me['id']}", json={"disabled": True}), 409)
    error_of(admin.patch(f"{API}/users/{me['id']}", json={"is_admin": False}), 409)
    error_of(admin.patch(f"{API}/users/99999", json={"disabled": True}), 404)

    promoted = admin.patch(f"{API}/users/{user['id']}", json={"is_admin": True})
    assert promoted.json()["is_admin"] is True
    assert client.get(f"{API}/users").status_code == 200


def test_non_admins_cannot_manage_users(api: Api) -> None:
    client = api.token_client("plain")
    assert error_of(client.get(f"{API}/users"), 403)["error"] == "forbidden"
    new = client.post(f"{API}/users", json={"username": "sneaky", "password": "long enough"})
    error_of(new, 403)
    me = client.get(f"{API}/auth/me").json()["user"]
    error_of(client.patch(f"{API}/users/{me['id']}", json={"is_admin": True}), 403)
    names = [u["username"] for u in api.admin.get(f"{API}/users").json()]
    assert names == ["admin", "plain"]
    assert client.get(f"{API}/auth/me").json()["user"]["is_admin"] is False


GENERATED = re.compile(r"created the user 'admin' with the password (\S+) \(shown only once\)")


def test_first_start_prints_a_generated_admin_password_once(
    tmp_path: Path,
    database_url: str | None,
    capfd: pytest.CaptureFixture[str],
    fast_passwords: None,
) -> None:
    settings = Settings(
        data=tmp_path / "data",
        database_url=database_url or "",
        admin_password=None,
        seed_demos=False,
    )
    services = build_services(settings)
    try:
        start(services)
        printed = capfd.readouterr()
        found = GENERATED.findall(printed.err)
        assert len(found) == 1, printed
        password = found[0]
        assert len(password) >= 12 and password not in printed.out
        start(services)
        again = capfd.readouterr()
        assert "password" not in again.err + again.out, "only the first start prints it"
    finally:
        services.db.dispose()
    with TestClient(create_app(settings)) as client:
        assert login(client, "admin", password).status_code == 200
        assert client.get(f"{API}/auth/me").json()["user"]["is_admin"] is True
        error_of(login(TestClient(client.app), "admin", "admin-password-1"), 401)
    assert "password" not in capfd.readouterr().err


def test_a_given_admin_password_is_not_printed(
    tmp_path: Path, capfd: pytest.CaptureFixture[str], fast_passwords: None
) -> None:
    settings = Settings(data=tmp_path, admin_password="chosen password", seed_demos=False)
    with TestClient(create_app(settings)) as client:
        assert login(client, "admin", "chosen password").status_code == 200
    assert "chosen password" not in capfd.readouterr().err


def test_health_needs_no_login(api: Api, database_url: str | None) -> None:
    response = api.anonymous().get(f"{API}/health")
    assert response.status_code == 200, response.text
    body = response.json()
    assert body["status"] == "ok" and body["version"]
    assert body["database"] == ("sqlite" if database_url is None else "postgresql")


def test_workspaces_need_a_login(api: Api) -> None:
    response = api.anonymous().get(f"{API}/workspaces")
    assert error_of(response, 401)["error"] == "not_authenticated"
    stale = api.anonymous()
    stale.cookies.set("vizmo_session", "made-up")
    error_of(stale.get(f"{API}/workspaces"), 401)


def test_errors_are_json_with_fixed_keys(api: Api) -> None:
    client = api.token_client("erin")
    workspace = api.create_workspace(client)
    files = f"{API}/workspaces/{workspace}/files"
    responses = {
        400: client.put(f"{files}/%2E%2E/x", content=b"x", headers={"If-None-Match": "*"}),
        401: api.anonymous().get(f"{API}/auth/me"),
        403: client.get(f"{API}/users"),
        404: client.get(f"{files}/missing.txt"),
        405: client.delete(f"{API}/health"),
        409: client.put(f"{files}/a.txt", content=b"x", headers={"If-Match": '"4"'}),
        422: client.post(f"{API}/workspaces", json={"title": "no name"}),
        428: client.put(f"{files}/a.txt", content=b"x"),
    }
    for status, response in responses.items():
        body = error_of(response, status)
        assert set(body) == ERROR_KEYS
    assert responses[405].json()["error"] == "method_not_allowed"


def test_bad_json_is_a_422_not_a_500(api: Api) -> None:
    client = api.anonymous()
    broken = client.post(
        f"{API}/auth/login",
        content=b'{"username": "admin", "password": ',
        headers={"Content-Type": "application/json"},
    )
    body = error_of(broken, 422)
    assert body["error"] == "invalid" and isinstance(body["detail"], list) and body["detail"]
    wrong_types = client.post(f"{API}/auth/login", json={"username": ["admin"], "password": 5})
    assert error_of(wrong_types, 422)["error"] == "invalid"
    not_json = client.post(
        f"{API}/auth/login", content=b"\xff\xfe", headers={"Content-Type": "application/json"}
    )
    error_of(not_json, 422)
    token = api.token_client("erin")
    workspace = api.create_workspace(token)
    bad_query = token.get(f"{API}/workspaces/{workspace}/events", params={"after": "many"})
    error_of(bad_query, 422)


def test_unknown_routes_are_404_json(api: Api) -> None:
    for path in ("/api/v1/nothing", "/api/v2/health", "/nothing/at/all"):
        response = api.anonymous().get(path)
        assert error_of(response, 404)["error"] == "not_found", path
