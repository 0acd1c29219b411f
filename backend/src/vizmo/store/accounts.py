"""Accounts: users with argon2 password hashes, browser sessions and personal API tokens.
Secrets (session cookies, tokens) are random, shown once, and stored only as SHA-256."""

from __future__ import annotations

import hashlib
import re
import secrets
from dataclasses import dataclass
from datetime import UTC, datetime, timedelta

from argon2 import PasswordHasher
from argon2.exceptions import InvalidHashError, VerificationError
from sqlalchemy import select
from sqlalchemy.orm import Session

from vizmo.store.errors import ConflictError, InvalidInputError, NotFoundError
from vizmo.store.tables import ApiToken, LoginSession, User

SESSION_LIFETIME = timedelta(days=14)
TOKEN_PREFIX = "vzt_"
USERNAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]{0,63}$")
MIN_PASSWORD = 8
TOKEN_TOUCH = timedelta(minutes=1)
"""How stale a token's ``last_used_at`` may get before a request rewrites it."""

_hasher = PasswordHasher()
_DUMMY_HASH = _hasher.hash("not a password of anyone")


def digest(secret: str) -> str:
    return hashlib.sha256(secret.encode()).hexdigest()


def _now() -> datetime:
    return datetime.now(UTC)


def _check_password(password: str) -> None:
    if len(password) < MIN_PASSWORD:
        raise InvalidInputError(f"a password needs at least {MIN_PASSWORD} characters")


def create_user(session: Session, username: str, password: str, *, admin: bool = False) -> User:
    if not USERNAME.match(username):
        raise InvalidInputError(
            "a user name is 1-64 letters, digits, '.', '_' or '-', starting with a letter or digit",
            username=username,
        )
    _check_password(password)
    if session.scalar(select(User).where(User.username == username)) is not None:
        raise ConflictError(f"the user name {username!r} is taken", username=username)
    user = User(username=username, password_hash=_hasher.hash(password), is_admin=admin)
    session.add(user)
    session.flush()
    return user


def set_password(
    session: Session, user: User, password: str, *, keep_session: str | None = None
) -> None:
    """Set the password and end the user's sessions (so a stolen cookie stops working),
    except ``keep_session``: the one that made the change, when the user did."""
    _check_password(password)
    user.password_hash = _hasher.hash(password)
    kept = None if keep_session is None else digest(keep_session)
    for row in session.scalars(select(LoginSession).where(LoginSession.user_id == user.id)):
        if row.token_hash != kept:
            session.delete(row)


def authenticate(session: Session, username: str, password: str) -> User | None:
    """The user with this name and password, or None (taking as long either way)."""
    user = session.scalar(select(User).where(User.username == username))
    try:
        _hasher.verify(user.password_hash if user else _DUMMY_HASH, password)
    except (VerificationError, InvalidHashError):
        return None
    if user is None or user.disabled:
        return None
    if _hasher.check_needs_rehash(user.password_hash):
        user.password_hash = _hasher.hash(password)
    return user


def user_by_id(session: Session, user_id: int) -> User:
    user = session.get(User, user_id)
    if user is None:
        raise NotFoundError(f"no user {user_id}")
    return user


def user_by_name(session: Session, username: str) -> User:
    user = session.scalar(select(User).where(User.username == username))
    if user is None:
        raise NotFoundError(f"no user named {username!r}", username=username)
    return user


@dataclass(frozen=True)
class FirstAdmin:
    """The admin created on a first start; ``generated_password`` is set when no password
    was given (it is printed once, then only its hash exists)."""

    generated_password: str | None


def ensure_admin(session: Session, password: str | None) -> FirstAdmin | None:
    """Create ``admin`` when there are no users yet (the first start)."""
    if session.scalar(select(User.id).limit(1)) is not None:
        return None
    chosen = password or secrets.token_urlsafe(12)
    create_user(session, "admin", chosen, admin=True)
    return FirstAdmin(None if password else chosen)


@dataclass(frozen=True)
class NewSession:
    token: str
    csrf: str
    expires_at: datetime


def open_session(session: Session, user: User) -> NewSession:
    token, csrf = secrets.token_urlsafe(32), secrets.token_urlsafe(24)
    expires = _now() + SESSION_LIFETIME
    session.add(
        LoginSession(token_hash=digest(token), csrf=csrf, user_id=user.id, expires_at=expires)
    )
    return NewSession(token, csrf, expires)


def session_user(session: Session, token: str) -> tuple[User, LoginSession] | None:
    """The user of a live session cookie, with its session row (one query: every request
    asks this)."""
    row = session.execute(
        select(User, LoginSession)
        .join(LoginSession, LoginSession.user_id == User.id)
        .where(LoginSession.token_hash == digest(token))
    ).first()
    if row is None:
        return None
    user, login = row
    if login.expires_at <= _now() or user.disabled:
        return None
    return user, login


def close_session(session: Session, token: str) -> None:
    row = session.scalar(select(LoginSession).where(LoginSession.token_hash == digest(token)))
    if row is not None:
        session.delete(row)


@dataclass(frozen=True)
class NewToken:
    token: str
    row: ApiToken


def create_token(session: Session, user: User, name: str) -> NewToken:
    if not name.strip() or len(name) > 100:
        raise InvalidInputError("a token name is 1-100 characters")
    token = TOKEN_PREFIX + secrets.token_urlsafe(32)
    row = ApiToken(user_id=user.id, name=name.strip(), token_hash=digest(token), prefix=token[:12])
    session.add(row)
    session.flush()
    return NewToken(token, row)


def user_tokens(session: Session, user: User) -> list[ApiToken]:
    query = select(ApiToken).where(ApiToken.user_id == user.id, ApiToken.revoked_at.is_(None))
    return list(session.scalars(query.order_by(ApiToken.id)))


def revoke_token(session: Session, user: User, token_id: int) -> None:
    row = session.get(ApiToken, token_id)
    if row is None or row.user_id != user.id or row.revoked_at is not None:
        raise NotFoundError(f"no token {token_id}")
    row.revoked_at = _now()


def token_user(session: Session, token: str) -> tuple[User, ApiToken] | None:
    """The user of a live API token, with its row (one query)."""
    row = session.execute(
        select(User, ApiToken)
        .join(ApiToken, ApiToken.user_id == User.id)
        .where(ApiToken.token_hash == digest(token))
    ).first()
    if row is None:
        return None
    user, found = row
    if found.revoked_at is not None or user.disabled:
        return None
    return user, found


def token_needs_touch(row: ApiToken) -> bool:
    return row.last_used_at is None or _now() - row.last_used_at > TOKEN_TOUCH


def touch_token(session: Session, token_id: int) -> None:
    row = session.get(ApiToken, token_id)
    if row is not None:
        row.last_used_at = _now()
