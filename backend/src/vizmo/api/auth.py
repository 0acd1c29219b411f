"""Who is calling, and may they: a session cookie (browsers; unsafe methods must echo the
CSRF token) or an API token (``Authorization: Bearer``), then the caller's role in the
workspace a route names. A non-member gets 404, exactly as for a workspace that does not
exist, so membership is the only way to learn of one."""

from __future__ import annotations

import hmac
from collections.abc import Callable
from dataclasses import dataclass
from typing import Annotated

from fastapi import Depends, Request
from starlette.requests import HTTPConnection

from vizmo.store import accounts
from vizmo.store.tables import Role, User, Workspace
from vizmo.store.workspaces import workspace_and_role

from .problems import ApiError, forbidden, not_authenticated, not_found
from .services import Services, get_services

SESSION_COOKIE = "vizmo_session"
CSRF_COOKIE = "vizmo_csrf"
CSRF_HEADER = "x-csrf-token"
SAFE_METHODS = frozenset({"GET", "HEAD", "OPTIONS"})


@dataclass(frozen=True)
class Caller:
    user: User
    csrf: str | None
    """The session's CSRF token; None when the caller used an API token."""
    session_token: str | None = None


def bearer_token(connection: HTTPConnection) -> str | None:
    header = connection.headers.get("authorization", "")
    scheme, _, value = header.partition(" ")
    return value.strip() if scheme.lower() == "bearer" and value.strip() else None


def identify(services: Services, connection: HTTPConnection) -> Caller | None:
    """The caller of a request or WebSocket, from its token or session cookie."""
    token = bearer_token(connection)
    if token is None and connection.scope["type"] == "websocket":
        token = connection.query_params.get("token")
    if token is not None:
        with services.db.read() as session:
            found = accounts.token_user(session, token)
        if found is None:
            return None
        user, row = found
        if accounts.token_needs_touch(row):
            with services.db.write() as session:
                accounts.touch_token(session, row.id)
        return Caller(user, None)
    cookie = connection.cookies.get(SESSION_COOKIE)
    if not cookie:
        return None
    with services.db.read() as session:
        live = accounts.session_user(session, cookie)
    if live is None:
        return None
    return Caller(live[0], live[1].csrf, cookie)


def require_caller(
    request: Request, services: Annotated[Services, Depends(get_services)]
) -> Caller:
    caller = identify(services, request)
    if caller is None:
        raise not_authenticated()
    if caller.csrf is not None and request.method not in SAFE_METHODS:
        sent = request.headers.get(CSRF_HEADER, "")
        if not hmac.compare_digest(sent.encode(), caller.csrf.encode()):
            raise ApiError(
                403,
                "csrf",
                "send the vizmo_csrf cookie's value in the X-CSRF-Token header",
            )
    return caller


def require_admin(caller: Annotated[Caller, Depends(require_caller)]) -> Caller:
    if not caller.user.is_admin:
        raise forbidden("only an administrator may do this")
    return caller


CallerDep = Annotated[Caller, Depends(require_caller)]
AdminDep = Annotated[Caller, Depends(require_admin)]


@dataclass(frozen=True)
class Access:
    """The caller, a workspace, and the caller's role in it."""

    caller: Caller
    workspace: Workspace
    role: Role

    @property
    def user(self) -> User:
        return self.caller.user


def check_access(
    services: Services, workspace_id: str, user: User, minimum: Role
) -> tuple[Workspace, Role]:
    """The workspace and the user's role in it, if at least ``minimum``; else 404 / 403."""
    with services.db.read() as session:
        workspace, role = workspace_and_role(session, workspace_id, user)
    if workspace is None or role is None:
        raise not_found("no such workspace")
    if role.rank < minimum.rank:
        raise forbidden(f"this needs the {minimum.value} role; you are a {role.value}")
    return workspace, role


def _access(minimum: Role) -> Callable[[str, Request, Services], Access]:
    def dependency(
        workspace_id: str,
        request: Request,
        services: Annotated[Services, Depends(get_services)],
    ) -> Access:
        # The caller is found here rather than by a dependency of its own: one thread-pool
        # hop per request instead of two (these routes are called while a user drags).
        caller = require_caller(request, services)
        workspace, role = check_access(services, workspace_id, caller.user, minimum)
        return Access(caller, workspace, role)

    return dependency


ViewerDep = Annotated[Access, Depends(_access(Role.VIEWER))]
EditorDep = Annotated[Access, Depends(_access(Role.EDITOR))]
OwnerDep = Annotated[Access, Depends(_access(Role.OWNER))]
