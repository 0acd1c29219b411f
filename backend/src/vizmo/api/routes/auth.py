"""Log in and out (session cookie + CSRF cookie), the caller, own password, API tokens."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Depends, Request, Response

from vizmo.api.auth import CSRF_COOKIE, SESSION_COOKIE, CallerDep
from vizmo.api.problems import ApiError
from vizmo.api.rate import RateLimit, client_of, rate_limit
from vizmo.api.schemas import (
    LoginRequest,
    Me,
    PasswordChange,
    TokenCreate,
    TokenCreated,
    TokenOut,
    UserOut,
)
from vizmo.api.services import Services, get_services
from vizmo.store import accounts
from vizmo.store.tables import ApiToken

LOGIN_RATE = "failed logins"
"""The services cache key of the failed-login rate limit."""
router = APIRouter(prefix="/auth", tags=["auth"])
ServicesDep = Annotated[Services, Depends(get_services)]


def _token_out(row: ApiToken) -> TokenOut:
    return TokenOut(
        id=row.id,
        name=row.name,
        prefix=row.prefix,
        created_at=row.created_at,
        last_used_at=row.last_used_at,
    )


def _failures(services: Services) -> RateLimit:
    """The limit on failed logins (and wrong old passwords), per client."""
    settings = services.settings
    return rate_limit(
        services, LOGIN_RATE, settings.login_rate, settings.login_burst, "failed logins"
    )


@router.post(
    "/login",
    summary="Log in: sets the session and CSRF cookies (failed logins are rate-limited per "
    "client: 429 with Retry-After)",
)
def login(body: LoginRequest, request: Request, response: Response, services: ServicesDep) -> Me:
    settings = services.settings
    failures, client = _failures(services), client_of(request)
    failures.take(client)  # a try costs a token, given back when it succeeds
    with services.db.write() as session:
        user = accounts.authenticate(session, body.username, body.password)
        if user is None:
            raise ApiError(401, "bad_credentials", "wrong user name or password")
        opened = accounts.open_session(session, user)
    failures.refund(client)
    secure = settings.secure_cookies
    max_age = int(accounts.SESSION_LIFETIME.total_seconds())
    response.set_cookie(
        SESSION_COOKIE,
        opened.token,
        max_age=max_age,
        httponly=True,
        samesite="lax",
        secure=secure,
    )
    response.set_cookie(
        CSRF_COOKIE, opened.csrf, max_age=max_age, httponly=False, samesite="lax", secure=secure
    )
    return Me(user=UserOut.of(user), csrf=opened.csrf)


@router.post("/logout", status_code=204, summary="End this session")
def logout(caller: CallerDep, response: Response, services: ServicesDep) -> None:
    if caller.session_token is not None:
        with services.db.write() as session:
            accounts.close_session(session, caller.session_token)
    secure = services.settings.secure_cookies
    response.delete_cookie(SESSION_COOKIE, httponly=True, samesite="lax", secure=secure)
    response.delete_cookie(CSRF_COOKIE, samesite="lax", secure=secure)


@router.get("/me", summary="The caller")
def me(caller: CallerDep) -> Me:
    return Me(user=UserOut.of(caller.user), csrf=caller.csrf)


@router.put("/password", status_code=204, summary="Change one's own password")
def change_password(
    body: PasswordChange, request: Request, caller: CallerDep, services: ServicesDep
) -> None:
    """A wrong old password counts as a failed login (someone with a stolen session could
    otherwise guess it at will)."""
    failures, client = _failures(services), client_of(request)
    failures.take(client)
    with services.db.write() as session:
        user = accounts.authenticate(session, caller.user.username, body.old_password)
        if user is None:
            raise ApiError(403, "bad_credentials", "the old password is wrong")
        accounts.set_password(session, user, body.new_password, keep_session=caller.session_token)
    failures.refund(client)


@router.get("/tokens", summary="The caller's live API tokens (never their secrets)")
def list_tokens(caller: CallerDep, services: ServicesDep) -> list[TokenOut]:
    with services.db.read() as session:
        return [_token_out(row) for row in accounts.user_tokens(session, caller.user)]


@router.post("/tokens", status_code=201, summary="Create an API token (its secret shown once)")
def create_token(body: TokenCreate, caller: CallerDep, services: ServicesDep) -> TokenCreated:
    with services.db.write() as session:
        created = accounts.create_token(session, caller.user, body.name)
        return TokenCreated(**_token_out(created.row).model_dump(), token=created.token)


@router.delete("/tokens/{token_id}", status_code=204, summary="Revoke an API token")
def revoke_token(token_id: int, caller: CallerDep, services: ServicesDep) -> None:
    with services.db.write() as session:
        accounts.revoke_token(session, caller.user, token_id)
