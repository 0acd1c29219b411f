"""Service settings: the data folder, the database, limits; from ``vizmo serve`` arguments
and ``VIZMO_*`` environment variables."""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import vizmo
from vizmo.store.database import sqlite_url

MIB = 1024 * 1024
SOURCE_FRONTEND = Path(vizmo.__file__).resolve().parents[3] / "frontend" / "dist"
"""The built web app of a source checkout (the package is ``backend/src/vizmo``, installed
editable); elsewhere ``VIZMO_FRONTEND`` names it."""
_JOB_VARIABLES: list[tuple[str, str, type[int] | type[float]]] = [
    ("VIZMO_JOB_WORKERS", "job_workers", int),
    ("VIZMO_JOB_GRACE", "job_grace", float),
    ("VIZMO_JOB_STALL", "job_stall", float),
    ("VIZMO_JOB_MEMORY", "job_memory_mib", int),
]
"""Job settings from the environment: variable, field, type."""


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
    frontend: Path = SOURCE_FRONTEND
    """The built web app (vite's ``dist``: index.html, render.html, assets/)."""
    jobs: str = "local"
    """Where planner jobs run: ``local`` (processes of this server) or ``celery``."""
    redis_url: str = ""
    """The Redis of the Celery workers (``jobs="celery"``)."""
    job_workers: int = 2
    """Local jobs that run at once (the others wait)."""
    job_grace: float = 30.0
    """Seconds a job may run past its time limit (loading, saving) before it is killed."""
    job_stall: float = 10.0
    """Seconds a job's process may go silent before it counts as hung and is killed."""
    job_memory_mib: int = 0
    """MiB of memory a job may allocate beyond its loaded code; 0: no limit."""
    public_rate: int = 60
    """Calls a minute that one client may make to a public campus without a login."""
    public_burst: int = 20
    """Calls such a client may make at once before the rate holds them back."""
    public_drawing_rate: int = 12
    """Pictures a minute that one such client may have drawn (a movie counts as several),
    within the calls above: the renderer is shared, and drawing is what costs."""
    public_drawing_burst: int = 6
    """Pictures such a client may have drawn at once."""
    login_rate: int = 10
    """Failed logins a minute that one client may make (each costs the server an argon2
    hash, and guessing is what a failure is)."""
    login_burst: int = 10
    """Failed logins such a client may make at once."""
    cors_origins: tuple[str, ...] = ()
    """Other origins whose pages may call the API with the browser's credentials; none by
    default (the web app is served by the API's own origin)."""
    render_pages: int = 1
    """Warm Chromium pages of the snapshot renderer (a second adds nothing on 2 cores)."""
    render_waiting: int = 32
    """Pictures that may wait for the renderer at once; beyond that, 503."""
    render_at_start: bool = False
    """Start the renderer's Chromium with the server (``vizmo serve`` does), not at the
    first picture."""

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
        origins = env.get("VIZMO_CORS_ORIGINS", "")
        values["cors_origins"] = tuple(o.strip() for o in origins.split(",") if o.strip())
        if "VIZMO_MAX_UPLOAD" in env:
            values["max_upload"] = int(env["VIZMO_MAX_UPLOAD"])
        values["jobs"] = env.get("VIZMO_JOBS", "local").strip().lower() or "local"
        values["redis_url"] = env.get("VIZMO_REDIS_URL", "")
        if env.get("VIZMO_FRONTEND", "").strip():
            values["frontend"] = Path(env["VIZMO_FRONTEND"])
        for name, key, kind in _JOB_VARIABLES:
            if env.get(name, "").strip():
                values[key] = kind(env[name])
        values.update(overrides)
        return cls(**values)  # type: ignore[arg-type]
