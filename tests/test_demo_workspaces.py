"""The demo workspaces: every file parses with our readers, and the planned paths are valid."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from vizmo.collision import CollisionWorld, check_batch, check_edges
from vizmo.demo.workspaces import DemoWorkspace, demo_workspaces
from vizmo.formats import query
from vizmo.formats.registry import read_environment, read_path, read_roadmap


@pytest.fixture(scope="module")
def written(tmp_path_factory: pytest.TempPathFactory) -> list[tuple[DemoWorkspace, Path]]:
    """Each workspace, with its files written into a folder of its own."""
    out = []
    for workspace in demo_workspaces():
        folder = tmp_path_factory.mktemp(workspace.name)
        for name, data in workspace.files.items():
            (folder / name).write_bytes(data)
        out.append((workspace, folder))
    return out


def test_the_demos_are_flat_and_open_their_own_files(
    written: list[tuple[DemoWorkspace, Path]],
) -> None:
    assert [w.name for w, _ in written] == ["narrow", "arm", "maze", "crossing"]
    for workspace, _ in written:
        assert workspace.description
        assert all("/" not in name for name in workspace.files)
        assert set(workspace.opens) <= {"env", "map", "path", "query"}
        assert {"env", "query"} <= set(workspace.opens)
        assert set(workspace.opens.values()) <= set(workspace.files)
        assert {"map", "path"} <= set(workspace.opens) or "map" not in workspace.opens


def test_narrow_has_a_roadmap_and_a_path(written: list[tuple[DemoWorkspace, Path]]) -> None:
    narrow, _ = written[0]
    assert narrow.opens["map"] == "narrow.map" and narrow.opens["path"] == "narrow.path"
    assert {"narrow.env", "narrow.query", "robot.g", "plate.g"} <= set(narrow.files)


def test_every_file_parses_and_every_path_is_valid(
    written: list[tuple[DemoWorkspace, Path]],
) -> None:
    for workspace, folder in written:
        environment = read_environment(folder / workspace.opens["env"])
        assert set(environment.meshes) == {n for n in workspace.files if n.endswith(".g")}
        queries = query.read(folder / workspace.opens["query"], environment=environment)
        if "map" not in workspace.opens:
            continue
        graph = read_roadmap(folder / workspace.opens["map"], environment)
        path = read_path(folder / workspace.opens["path"], environment)
        world = CollisionWorld(environment)
        assert graph.node_count > 2 and graph.component_count >= 1
        assert check_batch(world, {0: graph.configs}, names=False).valid.all()
        frames = path.configs[0]
        assert check_batch(world, {0: frames}, names=False).valid.all()
        assert check_edges(world, {0: frames[:-1]}, {0: frames[1:]}).valid.all()
        waypoints = queries.queries[0].waypoints[0]
        assert np.allclose(frames[0], waypoints[0], atol=1e-9)
        assert np.allclose(frames[-1], waypoints[-1], atol=1e-9)
        for waypoint in waypoints:  # the path passes every waypoint
            assert np.isclose(np.abs(frames - waypoint).max(axis=1), 0, atol=1e-9).any()


def test_crossing_comes_with_the_door_moving_along_its_path(
    written: list[tuple[DemoWorkspace, Path]],
) -> None:
    crossing, folder = written[3]
    assert crossing.opens == {
        "env": "crossing.env",
        "query": "crossing.query",
        "path": "crossing.path",
    }
    environment = read_environment(folder / "crossing.env")
    assert [m.moving for m in environment.obstacles] == [False, False, True]
    path = read_path(folder / "crossing.path", environment)
    assert set(path.obstacles) == {2} and len(path.obstacles[2]) == path.frame_count
