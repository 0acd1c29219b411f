"""The navigator's campuses in the database: a campus written as rows (one per junction, way
and place) and read back as the domain's :class:`~vizmo.navigator.campus.Campus`."""

from __future__ import annotations

from dataclasses import dataclass
from datetime import datetime
from typing import TypeVar

from sqlalchemy import delete, func, select
from sqlalchemy.orm import Session

from vizmo.navigator.campus import Campus, Junction, Mode, Place, PlaceKind, Way
from vizmo.store.tables import CampusJunction, CampusPlace, CampusRow, CampusWay


@dataclass(frozen=True)
class CampusInfo:
    name: str
    public: bool
    places: int
    ways: int


def put_campus(session: Session, campus: Campus, *, public: bool = False) -> None:
    """Store ``campus`` under its name, in place of any campus of that name."""
    session.execute(delete(CampusRow).where(CampusRow.name == campus.name))
    row = CampusRow(name=campus.name, public=public)
    session.add(row)
    session.flush()
    session.add_all(
        CampusJunction(
            campus_id=row.id,
            number=j.id,
            x=j.x,
            y=j.y,
            transfers=[m.value for m in j.transfers],
            name=j.name,
        )
        for j in campus.junctions
    )
    session.add_all(
        CampusWay(
            campus_id=row.id,
            number=w.id,
            source=w.source,
            target=w.target,
            points=[list(p) for p in w.points],
            name=w.name,
            modes=[m.value for m in w.modes],
            oneway=w.oneway,
            stairs=w.stairs,
            speed=w.speed,
            line=w.line,
        )
        for w in campus.ways
    )
    session.add_all(
        CampusPlace(
            campus_id=row.id,
            key=p.id,
            name=p.name,
            aliases=list(p.aliases),
            kind=p.kind.value,
            junction=p.junction,
            footprint=[list(point) for point in p.footprint],
            height=p.height,
        )
        for p in campus.places
    )


def _row(session: Session, name: str) -> CampusRow | None:
    return session.scalars(select(CampusRow).where(CampusRow.name == name)).first()


Part = TypeVar("Part", CampusJunction, CampusWay, CampusPlace)


def _parts(session: Session, table: type[Part], campus_id: int) -> list[Part]:
    """A campus' rows of one table, in the order they were written."""
    query = select(table).where(table.campus_id == campus_id).order_by(table.id)
    return list(session.scalars(query))


def get_campus(session: Session, name: str) -> Campus | None:
    row = _row(session, name)
    if row is None:
        return None

    junctions = [
        Junction(id=j.number, x=j.x, y=j.y, transfers=[Mode(m) for m in j.transfers], name=j.name)
        for j in _parts(session, CampusJunction, row.id)
    ]
    ways = [
        Way(
            id=w.number,
            source=w.source,
            target=w.target,
            points=[(p[0], p[1]) for p in w.points],
            name=w.name,
            modes=[Mode(m) for m in w.modes],
            oneway=w.oneway,
            stairs=w.stairs,
            speed=w.speed,
            line=w.line,
        )
        for w in _parts(session, CampusWay, row.id)
    ]
    places = [
        Place(
            id=p.key,
            name=p.name,
            aliases=list(p.aliases),
            kind=PlaceKind(p.kind),
            junction=p.junction,
            footprint=[(q[0], q[1]) for q in p.footprint],
            height=p.height,
        )
        for p in _parts(session, CampusPlace, row.id)
    ]
    return Campus(name=row.name, junctions=junctions, ways=ways, places=places)


def campus_infos(session: Session) -> list[CampusInfo]:
    """Every campus with its counts, by name."""
    places = (
        select(CampusPlace.campus_id, func.count().label("n"))
        .group_by(CampusPlace.campus_id)
        .subquery()
    )
    ways = (
        select(CampusWay.campus_id, func.count().label("n"))
        .group_by(CampusWay.campus_id)
        .subquery()
    )
    query = (
        select(CampusRow.name, CampusRow.public, places.c.n, ways.c.n)
        .outerjoin(places, places.c.campus_id == CampusRow.id)
        .outerjoin(ways, ways.c.campus_id == CampusRow.id)
        .order_by(CampusRow.name)
    )
    return [
        CampusInfo(name, public, p or 0, w or 0) for name, public, p, w in session.execute(query)
    ]


def set_public(session: Session, name: str, public: bool) -> bool:
    """Make a campus public or not; False when there is no such campus."""
    row = _row(session, name)
    if row is None:
        return False
    row.public = public
    return True


@dataclass(frozen=True)
class CampusVersion:
    stored: tuple[int, datetime]
    """The campus row's id and time, new whenever the campus is stored again (an id alone
    may come back: SQLite reuses the highest one once it is deleted)."""
    public: bool


def campus_version(session: Session, name: str) -> CampusVersion | None:
    """Which stored version of the campus there is, and whether it is public."""
    row = _row(session, name)
    return None if row is None else CampusVersion((row.id, row.created_at), row.public)
