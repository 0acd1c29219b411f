"""The routes of a picked roadmap node or edge and the polylines through intermediates, on
the hand-worked roadmap of ``tests.samples_roadmap``: the answers by hand, the edge's frames
against forward kinematics of the local planner's interpolation, the index built once per
roadmap, and bad requests as 4xx JSON."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from fastapi.testclient import TestClient

from tests import api_support
from tests.api_support import API, Api, error_of, make_app, scene_files, upload
from tests.samples_roadmap import NODES, hand_map_file, hand_roadmap
from vizmo.collision import CollisionWorld
from vizmo.demo.scenes import narrow
from vizmo.kinematics.forward import body_transforms, geometry_transforms, recentring_offsets
from vizmo.kinematics.rotations import quaternion_to_matrix
from vizmo.scene import (
    RoadmapIndex,
    decode_path_frames,
    decode_roadmap,
    decode_roadmap_intermediates,
    edge_motion,
)

fast_passwords = api_support.fast_passwords
OPENED = {"env": "narrow.env", "map": "items.map"}
NO_NODE = "no node row 5: the roadmap has 5 nodes (rows 0 to 4)"
NO_EDGE = "no edge row 5: the roadmap has 5 edges (rows 0 to 4)"


@pytest.fixture
def picked(tmp_path: Path, fast_passwords: None) -> Iterator[tuple[TestClient, str]]:
    """A client and a workspace with the small scene and ``items.map``."""
    with Api(make_app(tmp_path / "data", None)) as api:
        client = api.token_client("picker")
        workspace = api.create_workspace(client)
        files = scene_files() | {"items.map": hand_map_file()}
        assert upload(client, workspace, files).status_code == 201
        yield client, f"{API}/workspaces/{workspace}"


def test_node_info_by_row(picked: tuple[TestClient, str]) -> None:
    client, base = picked
    response = client.get(f"{base}/scene/roadmap-node", params={**OPENED, "row": 1})
    assert response.status_code == 200, response.text
    assert response.json() == {
        "row": 1,
        "id": 20,
        "configuration": NODES[1].tolist(),
        "component": 0,
        "degree": 3,
        "neighbors": [0, 2, 3],
        "neighbors_truncated": False,
    }
    alone = client.get(f"{base}/scene/roadmap-node", params={**OPENED, "row": 4}).json()
    assert (alone["id"], alone["component"], alone["degree"]) == (50, 1, 0)


def test_edge_info_by_row_of_the_roadmap_buffer(picked: tuple[TestClient, str]) -> None:
    client, base = picked
    scene = client.get(f"{base}/scene", params=OPENED).json()
    _positions, pairs, _components = decode_roadmap(client.get(scene["buffers"]["roadmap"]).content)
    infos = [
        client.get(f"{base}/scene/roadmap-edge", params={**OPENED, "row": row}).json()
        for row in range(len(pairs))
    ]
    assert [[i["from_row"], i["to_row"]] for i in infos] == pairs.tolist()
    assert infos[0] == {
        "row": 0,
        "from_row": 0,
        "to_row": 1,
        "from_id": 10,
        "to_id": 20,
        "weight": 1.0,  # listed both ways: 0 -> 1 weighs 1, 1 -> 0 weighs 9
        "intermediates": 0,
        "planner_id": None,
        "directions": 2,
    }
    assert [(i["weight"], i["intermediates"], i["directions"]) for i in infos[1:]] == [
        (2.0, 0, 1),
        (4.0, 2, 1),
        (0.5, 0, 1),
        (3.0, 1, 2),
    ]


def test_the_index_is_built_once_per_roadmap(
    picked: tuple[TestClient, str], monkeypatch: pytest.MonkeyPatch
) -> None:
    client, base = picked
    built = []
    original = RoadmapIndex.of.__func__  # type: ignore[attr-defined]

    def counted(cls: type[RoadmapIndex], roadmap: object) -> RoadmapIndex:
        built.append(roadmap)
        index: RoadmapIndex = original(cls, roadmap)
        return index

    monkeypatch.setattr(RoadmapIndex, "of", classmethod(counted))
    with_query = {**OPENED, "query": "narrow.query", "path": "narrow.path", "row": 2}
    calls: list[tuple[str, dict[str, Any]]] = [
        ("scene/roadmap-node", {**OPENED, "row": 0}),
        ("scene/roadmap-edge", {**OPENED, "row": 3}),
        ("scene/roadmap-node", {**OPENED, "row": 2}),
        ("buffers/edge-frames", with_query),
        ("buffers/roadmap-intermediates", OPENED),
    ]
    for route, params in calls:
        assert client.get(f"{base}/{route}", params=params).status_code == 200, route
    assert len(built) == 1
    client.put(f"{base}/files/notes.txt", content=b"a change", headers={"If-None-Match": "*"})
    client.get(f"{base}/scene/roadmap-node", params={**OPENED, "row": 0})
    assert len(built) == 1, "another file changed: the same index"
    roadmap = client.get(f"{base}/files/{OPENED['map']}")
    saved = client.put(
        f"{base}/files/{OPENED['map']}",
        content=roadmap.content + b"\n",
        headers={"If-Match": roadmap.headers["etag"]},
    )
    assert saved.status_code == 200, saved.text
    client.get(f"{base}/scene/roadmap-node", params={**OPENED, "row": 0})
    assert len(built) == 2, "a new revision of the roadmap, a new index"


def test_edge_frames_are_the_poses_of_the_interpolated_motion(
    picked: tuple[TestClient, str],
) -> None:
    client, base = picked
    url = f"{base}/buffers/edge-frames"
    response = client.get(url, params={**OPENED, "row": 2})
    assert response.status_code == 200, response.text
    assert response.headers["content-type"] == "application/octet-stream"
    poses = decode_path_frames(response.content)
    environment = narrow().environment
    roadmap = hand_roadmap()
    configs = edge_motion(
        CollisionWorld(environment), roadmap, RoadmapIndex.of(roadmap), 2
    ).configs[0]
    assert poses.shape == (65, 3, 7)
    robot = environment.multibodies[0]
    expected = geometry_transforms(
        body_transforms(robot, configs), recentring_offsets(robot, environment.meshes)
    )[:, 0]
    np.testing.assert_allclose(poses[:, 0, :3], expected[:, :3, 3], atol=1e-5)
    rotations = quaternion_to_matrix(np.roll(poses[:, 0, 3:].astype(np.float64), 1, axis=-1))
    np.testing.assert_allclose(rotations, expected[:, :3, :3], atol=1e-5)
    np.testing.assert_allclose(poses[[0, -1], 0, :3], NODES[[1, 3], :3], atol=1e-5)
    assert (poses[:, 1:] == poses[0, 1:]).all(), "the plates stand still"
    etag = response.headers["etag"]
    again = client.get(url, params={**OPENED, "row": 2}, headers={"If-None-Match": etag})
    assert again.status_code == 304
    other = client.get(url, params={**OPENED, "row": 4}, headers={"If-None-Match": etag})
    assert other.status_code == 200 and other.headers["etag"] != etag
    # (2 3) through (1 2 -6): moves of 1.12 and 2.06 in steps of 1 % of the box diagonal 24
    assert decode_path_frames(other.content).shape[0] == 5 + 9 + 1


def test_the_polylines_through_intermediates(picked: tuple[TestClient, str]) -> None:
    client, base = picked
    buffers = client.get(f"{base}/scene", params=OPENED).json()["buffers"]
    url = buffers["roadmap_intermediates"]
    assert url == f"{base}/buffers/roadmap-intermediates?env=narrow.env&map=items.map"
    fetched = client.get(url)
    assert fetched.status_code == 200 and fetched.headers["etag"]
    positions, segments, edges = decode_roadmap_intermediates(fetched.content)
    np.testing.assert_allclose(positions, [[-1.5, 3, -6], [1.5, 3, -6], [1.0, 2, -6]])
    assert segments.tolist() == [[1, 5], [5, 6], [6, 3], [2, 7], [7, 3]]
    assert edges.tolist() == [2, 2, 2, 4, 4]


def test_a_roadmap_without_intermediates_has_no_polylines(
    picked: tuple[TestClient, str],
) -> None:
    client, base = picked
    plain = {"env": "narrow.env", "map": "narrow.map"}
    assert (
        client.get(f"{base}/scene", params=plain).json()["buffers"]["roadmap_intermediates"] is None
    )
    empty = client.get(f"{base}/buffers/roadmap-intermediates", params=plain)
    assert [a.shape for a in decode_roadmap_intermediates(empty.content)] == [(0, 3), (0, 2), (0,)]


@pytest.mark.parametrize(
    ("route", "params", "status", "fragment"),
    [
        ("scene/roadmap-node", {**OPENED, "row": 5}, 422, NO_NODE),
        ("scene/roadmap-node", {**OPENED, "row": -1}, 422, "no node row -1"),
        ("scene/roadmap-edge", {**OPENED, "row": 5}, 422, NO_EDGE),
        ("buffers/edge-frames", {**OPENED, "row": 9}, 422, "no edge row 9"),
        ("scene/roadmap-node", {**OPENED, "row": "first"}, 422, "row"),
        ("scene/roadmap-edge", OPENED, 422, "row"),
        ("scene/roadmap-node", {"env": "narrow.env", "row": 0}, 422, "?map="),
        ("buffers/edge-frames", {"env": "narrow.env", "row": 0}, 422, "?map="),
        ("buffers/roadmap-intermediates", {"env": "narrow.env"}, 422, "?map="),
        ("scene/roadmap-edge", {**OPENED, "map": "nope.map", "row": 0}, 404, "nope.map"),
    ],
)  # fmt: skip
def test_bad_requests_are_refused(
    picked: tuple[TestClient, str],
    route: str,
    params: dict[str, Any],
    status: int,
    fragment: str,
) -> None:
    client, base = picked
    refused = error_of(client.get(f"{base}/{route}", params=params), status)
    assert fragment in refused["message"] + str(refused["detail"])
