from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Depends
from sqlalchemy import text

from vizmo import __version__
from vizmo.api.schemas import Health
from vizmo.api.services import Services, get_services

router = APIRouter(tags=["health"])


@router.get("/health", summary="Is the service up (no login needed)")
def health(services: Annotated[Services, Depends(get_services)]) -> Health:
    with services.db.read() as session:
        session.execute(text("SELECT 1"))
    return Health(status="ok", version=__version__, database=services.db.engine.dialect.name)
