"""Service settings: the data folder, the database, limits; from ``vizmo serve`` arguments
and ``VIZMO_*`` environment variables."""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from vizmo.store.database import sqlite_url

MIB = 1024 * 1024


@dataclass(frozen=True)
class Settings:
    data: Path
    database_url: str = ""
    """SQLAlchemy URL; empty means SQLite in the data folder."""
    admin_password: str | None = None
    max_upload: int = 512 * MIB
    """Bytes per request (one file, several, or a zip's unpacked size)."""
    secure_cookies: bool = False
    """Mark cookies Secure: set it when the app is served over HTTPS."""
    seed_demos: bool = True
    """Create the demo workspaces on first start."""

    @property
    def url(self) -> str:
        return self.database_url or sqlite_url(self.data)

    @classmethod
    def from_environment(cls, data: Path, **overrides: object) -> Settings:
        env = os.environ
        values: dict[str, object] = {
            "data": data,
            "database_url": env.get("VIZMO_DATABASE_URL", ""),
            "admin_password": env.get("VIZMO_ADMIN_PASSWORD") or None,
            "secure_cookies": env.get("VIZMO_SECURE_COOKIES", "") in ("1", "true", "yes"),
        }
        if "VIZMO_MAX_UPLOAD" in env:
            values["max_upload"] = int(env["VIZMO_MAX_UPLOAD"])
        values.update(overrides)
        return cls(**values)  # type: ignore[arg-type]
