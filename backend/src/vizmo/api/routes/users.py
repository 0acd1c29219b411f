"""User administration (administrators only): list, create, reset passwords, disable."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Depends
from sqlalchemy import select

from vizmo.api.auth import AdminDep
from vizmo.api.problems import ApiError
from vizmo.api.schemas import UserCreate, UserOut, UserUpdate
from vizmo.api.services import Services, get_services
from vizmo.store import accounts
from vizmo.store.tables import User

router = APIRouter(prefix="/users", tags=["users"])
ServicesDep = Annotated[Services, Depends(get_services)]


@router.get("", summary="Every user")
def list_users(_admin: AdminDep, services: ServicesDep) -> list[UserOut]:
    with services.db.read() as session:
        return [UserOut.of(user) for user in session.scalars(select(User).order_by(User.id))]


@router.post("", status_code=201, summary="Create a user")
def create_user(body: UserCreate, _admin: AdminDep, services: ServicesDep) -> UserOut:
    with services.db.write() as session:
        user = accounts.create_user(session, body.username, body.password, admin=body.is_admin)
        return UserOut.of(user)


@router.patch("/{user_id}", summary="Reset a password, grant or drop admin, disable")
def update_user(user_id: int, body: UserUpdate, admin: AdminDep, services: ServicesDep) -> UserOut:
    with services.db.write() as session:
        user = accounts.user_by_id(session, user_id)
        if user.id == admin.user.id and (body.disabled or body.is_admin is False):
            raise ApiError(409, "conflict", "administrators cannot disable or demote themselves")
        if body.password is not None:
            accounts.set_password(session, user, body.password)
        if body.is_admin is not None:
            user.is_admin = body.is_admin
        if body.disabled is not None:
            user.disabled = body.disabled
        return UserOut.of(user)
