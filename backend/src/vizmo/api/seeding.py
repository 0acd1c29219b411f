"""The demo workspaces, created for ``admin`` on the first start: the thesis' narrow plates
with a PRM roadmap and path, an arm on a free base, a 2D maze and the crossing door (built by
:mod:`vizmo.demo.workspaces`, planner runs included). Each one's ``vizmo-scene.json`` says
which files the viewer opens. And the navigator's demo campus, while there is no campus."""

from __future__ import annotations

import json

from sqlalchemy.exc import IntegrityError

from vizmo.demo.workspaces import demo_workspaces
from vizmo.navigator.demo_campus import demo_campus
from vizmo.store import accounts, campuses, files, workspaces

from .services import Services

SCENE_FILE = "vizmo-scene.json"
"""A workspace's saved scene: which environment, roadmap, path and query files it opens."""


def scene_file(opens: dict[str, str]) -> bytes:
    return (json.dumps({"open": opens}, indent=2, sort_keys=True) + "\n").encode()


def seed_demos(services: Services) -> list[str]:
    """Create the demo workspaces; their ids."""
    created = []
    demos = demo_workspaces()
    with services.db.write() as session:
        admin = accounts.user_by_name(session, "admin")
        for demo in demos:
            workspace = workspaces.create_workspace(session, admin, demo.name, demo.description)
            contents = {**demo.files, SCENE_FILE: scene_file(demo.opens)}
            files.add_new(
                session,
                services.blobs,
                workspace.id,
                sorted(contents.items()),
                author=admin,
                message="demo",
            )
            created.append(workspace.id)
    return created


def seed_campus(services: Services) -> bool:
    """Store the demo campus if there is no campus yet; whether it did (False too when a
    second server starting at the same moment stored it first)."""
    try:
        with services.db.write() as session:
            if campuses.campus_infos(session):
                return False
            campuses.put_campus(session, demo_campus())
    except IntegrityError:
        return False
    return True
