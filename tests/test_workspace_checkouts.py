"""Checkouts of a workspace's files (the folders readers read from): a checkout a request
has just taken outlives the saves after it, and goes once unused for a while; what was read
from one is kept for the next while its files keep their revisions."""

from __future__ import annotations

import os
import time

from fastapi.testclient import TestClient

from tests import api_support
from tests.api_support import Api, upload
from vizmo.api.workspace_files import CHECKOUT_GRACE, KEPT_CHECKOUTS, checkout, environment

started = api_support.scene_workspace
fast_passwords = api_support.fast_passwords


def _save(client: TestClient, workspace: str, k: int) -> None:
    """A new file: the workspace's files change, so the next read takes a new checkout."""
    answer = upload(client, workspace, {f"notes{k}.txt": f"note {k}\n".encode()})
    assert answer.status_code == 201, answer.text


def test_a_taken_checkout_outlives_the_saves_after_it(
    started: tuple[Api, TestClient, str],
) -> None:
    app, client, workspace = started
    services = app.app.state.services
    taken = checkout(services, workspace)
    for k in range(2 * KEPT_CHECKOUTS):
        _save(client, workspace, k)
        checkout(services, workspace)
    assert taken.local("narrow.env").is_file()  # still readable by the request that took it
    # Unused for longer than the grace, it goes with the next new checkout; the newest stay.
    past = time.time() - CHECKOUT_GRACE - 1
    os.utime(taken.folder, (past, past))
    _save(client, workspace, 99)
    newest = checkout(services, workspace)
    assert not taken.folder.exists() and newest.local("notes99.txt").is_file()
    assert len(list(taken.folder.parent.iterdir())) >= KEPT_CHECKOUTS


def test_an_environment_is_read_again_only_when_one_of_its_files_changes(
    started: tuple[Api, TestClient, str],
) -> None:
    app, client, workspace = started
    services = app.app.state.services
    first = environment(services, checkout(services, workspace), "narrow.env")
    assert set(first.sources) == {"narrow.env", "plate.g", "robot.g"}
    world = first.world
    _save(client, workspace, 1)
    later = checkout(services, workspace)
    kept = environment(services, later, "narrow.env")
    assert kept is first, "another file changed: the same parse and collision world"
    changed = upload(client, workspace, {"plate.g": later.local("plate.g").read_bytes() + b"\n"})
    assert changed.status_code == 201, changed.text
    again = environment(services, checkout(services, workspace), "narrow.env")
    assert again.world is not world and again.sources["plate.g"] != first.sources["plate.g"]


def test_the_files_a_robot_file_reads_are_its_sources(
    started: tuple[Api, TestClient, str],
) -> None:
    """A URDF loads its scaled meshes while it is parsed, under names of its own: the files
    it read are still what its parse depends on."""
    app, client, workspace = started
    urdf = """<robot name="r"><link name="base"><visual><geometry>
    <mesh filename="meshes/plate.g" scale="0.5 0.5 0.5"/></geometry></visual></link></robot>
    """
    mesh = checkout(app.app.state.services, workspace).local("plate.g").read_bytes()
    answer = upload(client, workspace, {"r.urdf": urdf.encode(), "meshes/plate.g": mesh})
    assert answer.status_code == 201, answer.text
    services = app.app.state.services
    read = environment(services, checkout(services, workspace), "r.urdf")
    assert set(read.sources) == {"r.urdf", "meshes/plate.g"}
    changed = upload(client, workspace, {"meshes/plate.g": mesh + b"\n"})
    assert changed.status_code == 201, changed.text
    assert environment(services, checkout(services, workspace), "r.urdf") is not read
