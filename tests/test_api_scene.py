"""The scene and compute routes against the domain functions they serve: the document and
every buffer equal what ``vizmo.scene`` makes of the same files, the computations equal the
collision and kinematics calls made directly, and bad requests get 4xx JSON.

These routes do not depend on the database, so they run on SQLite only."""

from __future__ import annotations

import functools
import json
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from fastapi.testclient import TestClient

from tests import api_support
from tests.api_support import API, Api, error_of, make_app, scene_files, upload
from vizmo.collision import CollisionWorld, check_batch, check_edges
from vizmo.collision.clearance import clearance
from vizmo.demo.scenes import narrow
from vizmo.demo.workspaces import demo_workspaces
from vizmo.formats import graphml as graphml_format
from vizmo.formats import path as path_format
from vizmo.formats import query as query_format
from vizmo.formats import roadmap as roadmap_format
from vizmo.formats.registry import read_environment, read_path, read_roadmap
from vizmo.kinematics.forward import body_transforms, geometry_transforms, recentring_offsets
from vizmo.model import Path as RobotPath
from vizmo.model import Roadmap
from vizmo.scene import (
    decode_mesh,
    decode_path_frames,
    decode_roadmap,
    decode_roadmap_configs,
    decode_roadmap_validity,
    path_buffer,
    roadmap_buffer,
    scene_document,
)

fast_passwords = api_support.fast_passwords
OPENED = {"env": "narrow.env", "map": "narrow.map", "path": "narrow.path", "query": "narrow.query"}


started = api_support.scene_workspace


@pytest.fixture
def local(tmp_path: Path) -> Path:
    """The same files on disk, read by the domain code directly."""
    folder = tmp_path / "local"
    folder.mkdir()
    for name, content in scene_files().items():
        (folder / name).write_bytes(content)
    return folder


def test_the_scene_is_the_document_of_its_files(
    started: tuple[Api, TestClient, str], local: Path
) -> None:
    _api, client, workspace = started
    response = client.get(f"{API}/workspaces/{workspace}/scene", params=OPENED)
    assert response.status_code == 200, response.text
    scene = response.json()
    environment = read_environment(local / "narrow.env")
    expected = scene_document(
        environment,
        queries=query_format.read(local / "narrow.query", environment=environment),
        roadmap=read_roadmap(local / "narrow.map", environment=environment),
        path=read_path(local / "narrow.path", environment=environment),
    )
    assert scene["document"] == json.loads(expected.model_dump_json())
    assert scene["files"] == OPENED
    assert set(scene["buffers"]["meshes"]) == {"robot.g", "plate.g"}
    assert scene["document"]["roadmap"]["path_nodes"] == [0, 1], "the path runs node to node"


def test_buffers_decode_to_the_domain_buffers(
    started: tuple[Api, TestClient, str], local: Path
) -> None:
    _api, client, workspace = started
    scene = client.get(f"{API}/workspaces/{workspace}/scene", params=OPENED).json()
    buffers = scene["buffers"]
    environment = read_environment(local / "narrow.env")
    roadmap = read_roadmap(local / "narrow.map", environment=environment)
    path = read_path(local / "narrow.path", environment=environment)
    for key, url in buffers["meshes"].items():
        positions, indices = decode_mesh(client.get(url).content)
        np.testing.assert_allclose(positions, environment.meshes[key].vertices, rtol=1e-6)
        assert indices.tolist() == environment.meshes[key].faces.tolist()
    fetched = client.get(buffers["roadmap"])
    assert fetched.headers["content-type"] == "application/octet-stream"
    assert fetched.content == roadmap_buffer(environment, roadmap)
    assert decode_roadmap(fetched.content)[1].tolist() == [[0, 1]]
    configs, ids = decode_roadmap_configs(client.get(buffers["roadmap_configs"]).content)
    np.testing.assert_allclose(configs, roadmap.configs, rtol=1e-6)
    assert ids.tolist() == roadmap.ids.tolist()
    frames = client.get(buffers["path"]).content
    assert frames == path_buffer(environment, path)
    assert decode_path_frames(frames).shape == (2, 3, 7)


def test_buffers_revalidate_with_their_etag_when_a_file_of_the_scene_changes(
    started: tuple[Api, TestClient, str],
) -> None:
    _api, client, workspace = started
    url = client.get(f"{API}/workspaces/{workspace}/scene", params=OPENED).json()["buffers"][
        "roadmap"
    ]
    first = client.get(url)
    etag = first.headers["etag"]
    assert client.get(url, headers={"If-None-Match": etag}).status_code == 304
    files = f"{API}/workspaces/{workspace}/files"
    other = client.put(
        f"{files}/notes.txt", content=b"not a file of the scene", headers={"If-None-Match": "*"}
    )
    assert other.status_code == 201
    assert client.get(url, headers={"If-None-Match": etag}).status_code == 304
    mesh = client.get(f"{files}/plate.g")
    revision = mesh.headers["etag"]
    changed = client.put(
        f"{files}/plate.g", content=mesh.content + b"\n", headers={"If-Match": revision}
    )
    assert changed.status_code == 200, changed.text
    again = client.get(url, headers={"If-None-Match": etag})
    assert again.status_code == 200 and again.content == first.content
    assert again.headers["etag"] != etag, "a mesh of the environment changed"


def test_the_saved_scene_opens_by_default(started: tuple[Api, TestClient, str]) -> None:
    _api, client, workspace = started
    base = f"{API}/workspaces/{workspace}"
    only_env = client.get(f"{base}/scene").json()
    assert only_env["files"] == {"env": "narrow.env", "map": None, "path": None, "query": None}
    saved = json.dumps({"open": {"env": "narrow.env", "map": "narrow.map"}}).encode()
    put = client.put(f"{base}/files/vizmo-scene.json", content=saved, headers={"If-Match": '"0"'})
    assert put.status_code == 201, put.text
    opened = client.get(f"{base}/scene").json()
    assert opened["files"]["map"] == "narrow.map" and opened["document"]["roadmap"]["nodes"] == 2
    client.put(f"{base}/files/vizmo-scene.json", content=b"{not json", headers={"If-Match": '"1"'})
    broken = error_of(client.get(f"{base}/scene"), 422)
    assert broken["file"] == "vizmo-scene.json"


def test_scene_errors(started: tuple[Api, TestClient, str]) -> None:
    api, client, workspace = started
    base = f"{API}/workspaces/{workspace}"
    assert error_of(client.get(f"{base}/scene", params={"env": "nope.env"}), 404)
    client.put(f"{base}/files/bad.env", content=b"garbage\n", headers={"If-None-Match": "*"})
    bad = error_of(client.get(f"{base}/scene", params={"env": "bad.env"}), 422)
    assert (bad["error"], bad["file"], bad["line"]) == ("format_error", "bad.env", 1)
    assert "/data/" not in bad["message"], "errors name workspace paths, not the server's"
    error_of(client.get(f"{base}/buffers/roadmap", params={"env": "narrow.env"}), 422)
    error_of(client.get(f"{base}/buffers/mesh", params={"env": "narrow.env", "key": "x.g"}), 404)
    empty = api.create_workspace(client)
    assert error_of(client.get(f"{API}/workspaces/{empty}/scene"), 404)


def random_configs(count: int, seed: int = 3) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return np.concatenate(
        [rng.uniform([-7, -3.5, -7], [7, 3.5, 7], (count, 3)), rng.uniform(-3, 3, (count, 3))],
        axis=1,
    )


def test_collision_equals_check_batch(started: tuple[Api, TestClient, str]) -> None:
    _api, client, workspace = started
    configs = random_configs(200)
    body = {"env": "narrow.env", "robots": {"0": configs.tolist()}}
    response = client.post(f"{API}/workspaces/{workspace}/compute/collision", json=body)
    assert response.status_code == 200, response.text
    expected = check_batch(CollisionWorld(narrow().environment), {0: configs})
    assert response.json()["valid"] == expected.valid.tolist()
    assert expected.collisions is not None
    assert response.json()["collisions"] == [[list(p) for p in c] for c in expected.collisions]
    assert 0 < sum(expected.valid) < len(configs), "both kinds among the samples"
    unnamed = client.post(
        f"{API}/workspaces/{workspace}/compute/collision", json={**body, "names": False}
    ).json()
    assert unnamed["collisions"] is None and unnamed["valid"] == expected.valid.tolist()


def test_kinematics_equals_forward_kinematics(started: tuple[Api, TestClient, str]) -> None:
    _api, client, workspace = started
    configs = random_configs(5)
    body = {"env": "narrow.env", "robots": {"0": configs.tolist()}}
    result = client.post(f"{API}/workspaces/{workspace}/compute/kinematics", json=body).json()
    environment = narrow().environment
    robot = environment.multibodies[0]
    expected = geometry_transforms(
        body_transforms(robot, configs), recentring_offsets(robot, environment.meshes)
    )
    assert result["bodies"] == ["robot/0"]
    got = np.array(result["matrices"]).reshape(5, 1, 4, 4).swapaxes(-1, -2)
    np.testing.assert_allclose(got, expected, atol=1e-12)


def test_edges_and_clearance_equal_the_direct_calls(started: tuple[Api, TestClient, str]) -> None:
    _api, client, workspace = started
    world = CollisionWorld(narrow().environment)
    starts, goals = random_configs(20, seed=4), random_configs(20, seed=5)
    body = {"env": "narrow.env", "starts": {"0": starts.tolist()}, "goals": {"0": goals.tolist()}}
    edges = client.post(f"{API}/workspaces/{workspace}/compute/edges", json=body).json()
    expected = check_edges(world, {0: starts}, {0: goals})
    assert edges["valid"] == expected.valid.tolist()
    assert edges["steps"] == expected.steps.tolist()
    first = [None if np.isnan(t) else t for t in expected.first_invalid.tolist()]
    assert edges["first_invalid"] == pytest.approx(first)
    configs = random_configs(4, seed=6)
    measured = client.post(
        f"{API}/workspaces/{workspace}/compute/clearance",
        json={"env": "narrow.env", "robots": {"0": configs.tolist()}},
    ).json()
    direct = clearance(world, {0: configs})
    assert measured["distance"] == pytest.approx(direct.distance.tolist())
    assert measured["pairs"] == [list(p) if p else None for p in direct.pairs]


def test_compute_sees_a_new_revision_of_the_environment(
    started: tuple[Api, TestClient, str],
) -> None:
    _api, client, workspace = started
    base = f"{API}/workspaces/{workspace}"
    inside_plate = {"env": "narrow.env", "robots": {"0": [[0, 0.75, 0, 0, 0, 0]]}}
    assert client.post(f"{base}/compute/collision", json=inside_plate).json()["valid"] == [False]
    text = client.get(f"{base}/files/narrow.env").text
    head = client.get(f"{base}/files/narrow.env").headers["etag"]
    moved = text.replace("plate.g", "robot.g")  # the plates become small cubes
    saved = client.put(
        f"{base}/files/narrow.env", content=moved.encode(), headers={"If-Match": head}
    )
    assert saved.status_code == 200, saved.text
    away = {"env": "narrow.env", "robots": {"0": [[0, 1.6, 0, 0, 0, 0]]}}
    assert client.post(f"{base}/compute/collision", json=away).json()["valid"] == [True]


@pytest.mark.parametrize(
    ("robots", "status", "fragment"),
    [
        ({"0": [[0, 0, 0]]}, 422, "has 3 values; it needs 6"),
        ({"5": [[0, 0, 0, 0, 0, 0]]}, 422, "no robot 5"),
        ({"0": []}, 422, "at least one configuration"),
        ({}, 422, "at least one configuration"),
        ({"0": [[0, 0, 0, 0, 0, "x"]]}, 422, "robots"),
    ],
)
def test_bad_compute_requests_are_refused(
    started: tuple[Api, TestClient, str], robots: dict[str, object], status: int, fragment: str
) -> None:
    _api, client, workspace = started
    response = client.post(
        f"{API}/workspaces/{workspace}/compute/collision",
        json={"env": "narrow.env", "robots": robots},
    )
    assert fragment in error_of(response, status)["message"]


def test_non_finite_and_oversized_batches_are_refused(
    started: tuple[Api, TestClient, str], monkeypatch: pytest.MonkeyPatch
) -> None:
    _api, client, workspace = started
    url = f"{API}/workspaces/{workspace}/compute/collision"
    nan = b'{"env": "narrow.env", "robots": {"0": [[NaN, 0, 0, 0, 0, 0]]}}'
    response = client.post(url, content=nan, headers={"content-type": "application/json"})
    assert response.status_code == 422 and set(response.json()) == api_support.ERROR_KEYS
    monkeypatch.setattr("vizmo.api.routes.compute.MAX_BATCH", 3)
    big = {"env": "narrow.env", "robots": {"0": random_configs(4).tolist()}}
    assert "at most 3" in error_of(client.post(url, json=big), 413)["message"]


demo_files = functools.cache(demo_workspaces)
"""The demo workspaces (planned anew, a few seconds), once per test process."""


@pytest.fixture
def demos(tmp_path: Path, fast_passwords: None) -> Iterator[tuple[TestClient, dict[str, str]]]:
    """A client and the demo workspaces it owns: name -> workspace id."""
    with Api(make_app(tmp_path / "data", None)) as api:
        client = api.token_client("demouser")
        ids = {}
        for demo in demo_files():
            ids[demo.name] = api.create_workspace(client, demo.name)
            assert upload(client, ids[demo.name], demo.files).status_code == 201
        yield client, ids


def test_the_demo_paths_are_valid_frame_by_frame(
    demos: tuple[TestClient, dict[str, str]],
) -> None:
    client, ids = demos
    for demo in demo_files():
        base = f"{API}/workspaces/{ids[demo.name]}"
        response = client.get(f"{base}/scene/path-validity", params=demo.opens)
        assert response.status_code == 200, response.text
        validity = response.json()
        scene = client.get(f"{base}/scene", params=demo.opens).json()
        frames = scene["document"]["path"]["frames"]
        assert frames > 2 and validity["frames"] == frames, demo.name
        if demo.name == "crossing":  # the door closes on the robot in the middle frames
            hit = [k for k, valid in enumerate(validity["valid"]) if not valid]
            assert hit == list(range(hit[0], hit[-1] + 1)) and 0 < hit[0] < hit[-1] < frames - 1
            continue
        assert validity["valid"] == [True] * frames, demo.name
        assert validity["colliding"] == [[]] * frames and validity["invalid"] == 0, demo.name


def test_the_demo_roadmaps_are_valid_node_and_edge(
    demos: tuple[TestClient, dict[str, str]],
) -> None:
    client, ids = demos
    for demo in (d for d in demo_files() if "map" in d.opens):
        base = f"{API}/workspaces/{ids[demo.name]}"
        scene = client.get(f"{base}/scene", params=demo.opens).json()
        url = scene["buffers"]["roadmap_validity"]
        assert url == (
            f"{base}/buffers/roadmap-validity?env={demo.opens['env']}&map={demo.opens['map']}"
        )
        fetched = client.get(url)
        assert fetched.status_code == 200, fetched.text
        assert fetched.headers["content-type"] == "application/octet-stream"
        nodes, edges = decode_roadmap_validity(fetched.content)
        roadmap = scene["document"]["roadmap"]
        assert (len(nodes), len(edges)) == (roadmap["nodes"], roadmap["edges"]), demo.name
        assert nodes.all() and edges.all(), demo.name
        etag = fetched.headers["etag"]
        assert client.get(url, headers={"If-None-Match": etag}).status_code == 304


THROUGH_PLATES = np.array(
    [
        [0.0, 0.0, 0.0, 0, 0, 0],  # in the slot: valid
        [0.0, 0.75, 0.0, 0, 0, 0],  # in the upper plate (obstacle/1, body 2)
        [0.0, -0.75, 0.0, 0, 0, 0],  # in the lower plate (obstacle/0, body 1)
        [0.0, 2.5, 0.0, 0, 0, 0],  # above the plates: valid
        [0.0, 3.9, 0.0, 0, 0, 0],  # partly above the boundary (y <= 4): the robot alone
    ]
)


BESIDE = [6.5, 2.5, 6.5, 0, 0, 0]
"""Beside the plates, level with the frame above them."""


@pytest.fixture
def through(started: tuple[Api, TestClient, str]) -> tuple[TestClient, str]:
    """The small scene's workspace with ``through.path`` (THROUGH_PLATES), a roadmap of the
    same configurations and BESIDE (``through.map``) whose edges cross a plate, pass beside
    or touch invalid nodes, and ``links.path``, a path of legacy per-link poses."""
    _api, client, workspace = started
    environment = narrow().environment
    configs = np.vstack([THROUGH_PLATES, [BESIDE]])
    edges = np.array([[1, 0], [0, 3], [3, 5], [4, 3], [5, 3]])
    roadmap = Roadmap.from_arrays(np.arange(6), configs, edges, env_file="narrow.env")
    files = {
        "through.path": path_format.dumps(
            RobotPath(configs={0: THROUGH_PLATES}), environment
        ).encode(),
        "through.map": roadmap_format.dumps(roadmap, environment).encode(),
        "links.path": path_format.dumps(
            RobotPath(link_poses=np.zeros((3, 1, 6))), environment
        ).encode(),
    }
    assert upload(client, workspace, files).status_code == 201
    return client, workspace


def test_path_validity_names_the_colliding_bodies(through: tuple[TestClient, str]) -> None:
    client, workspace = through
    base = f"{API}/workspaces/{workspace}"
    opened = {"env": "narrow.env", "path": "through.path"}
    response = client.get(f"{base}/scene/path-validity", params=opened)
    assert response.status_code == 200, response.text
    bodies = client.get(f"{base}/scene", params=opened).json()["document"]["bodies"]
    assert [b["name"] for b in bodies] == ["robot/0", "obstacle/0", "obstacle/1"]
    assert response.json() == {
        "frames": 5,
        "valid": [True, False, False, True, False],
        "colliding": [[], [0, 2], [0, 1], [], [0]],
        "invalid": 3,
    }
    expected = check_batch(CollisionWorld(narrow().environment), {0: THROUGH_PLATES})
    assert response.json()["valid"] == expected.valid.tolist()


def test_roadmap_validity_marks_a_node_in_a_plate_and_an_edge_through_one(
    through: tuple[TestClient, str],
) -> None:
    client, workspace = through
    base = f"{API}/workspaces/{workspace}"
    opened = {"env": "narrow.env", "map": "through.map"}
    urls = client.get(f"{base}/scene", params=opened).json()["buffers"]
    _positions, pairs, _components = decode_roadmap(client.get(urls["roadmap"]).content)
    assert pairs.tolist() == [[0, 1], [0, 3], [3, 4], [3, 5]]
    nodes, edges = decode_roadmap_validity(client.get(urls["roadmap_validity"]).content)
    assert nodes.tolist() == [True, False, False, True, False, True]
    # (0 3) joins two valid nodes through the upper plate; (3 5) passes above it
    assert edges.tolist() == [False, False, False, True]
    valid = client.get(f"{base}/buffers/roadmap-validity", params=opened)
    assert valid.content == client.get(urls["roadmap_validity"]).content


def test_validity_errors(through: tuple[TestClient, str]) -> None:
    client, workspace = through
    base = f"{API}/workspaces/{workspace}"
    legacy = client.get(
        f"{base}/scene/path-validity", params={"env": "narrow.env", "path": "links.path"}
    )
    refused = error_of(legacy, 422)
    assert refused["file"] == "links.path" and "per-link poses" in refused["message"]
    no_path = error_of(client.get(f"{base}/scene/path-validity", params={"env": "narrow.env"}), 422)
    assert "?path=" in no_path["message"]
    no_map = client.get(f"{base}/buffers/roadmap-validity", params={"env": "narrow.env"})
    assert "?map=" in error_of(no_map, 422)["message"]
    missing = {"env": "narrow.env", "path": "nope.path"}
    error_of(client.get(f"{base}/scene/path-validity", params=missing), 404)


def test_a_roadmap_that_does_not_fit_is_refused_by_every_roadmap_route(
    started: tuple[Api, TestClient, str],
) -> None:
    """A GraphML map is read without the environment: one for a robot the environment lacks,
    or with configurations of the wrong size, is a 422 naming the misfit, not a crash."""
    _api, client, workspace = started
    base = f"{API}/workspaces/{workspace}"
    start, goal = narrow().queries.queries[0].waypoints[0]
    misfits = {
        "robot3.graphml": Roadmap.from_arrays(np.array([0, 1]), np.array([start, goal]), robot=3),
        "short.graphml": Roadmap.from_arrays(np.array([0, 1]), np.zeros((2, 2))),
    }
    files = {name: graphml_format.dumps(roadmap).encode() for name, roadmap in misfits.items()}
    assert upload(client, workspace, files).status_code == 201
    for name in files:
        opened = {"env": "narrow.env", "map": name}
        for route in ("buffers/roadmap", "buffers/roadmap-validity", "scene"):
            found = error_of(client.get(f"{base}/{route}", params=opened), 422)
            assert "fit" in found["message"] or "robot" in found["message"], (name, route)
