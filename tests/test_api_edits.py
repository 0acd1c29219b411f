"""Unsaved edits through the API: applied to a draft that the scene and compute routes read,
announced over the workspace WebSocket with the edit that undoes them, checked against the
obstacles (nodes marked, colliding edges refused), saved as a new revision that the readers
read back, and a stale save refused with 409 and saved under another name instead."""

from __future__ import annotations

import json
import threading
from pathlib import Path
from typing import Any

import pytest
from fastapi.testclient import TestClient

from tests import api_support
from tests.api_support import (
    API,
    Api,
    connect,
    crossing_files,
    download,
    error_of,
    make_app,
    receive_until,
    scene_files,
    upload,
)
from vizmo.api.routes import files as file_routes
from vizmo.formats import roadmap as roadmap_format
from vizmo.model import Environment
from vizmo.scene import decode_roadmap_configs

fast_passwords = api_support.fast_passwords
OPENED = {"env": "narrow.env", "map": "narrow.map", "path": "narrow.path", "query": "narrow.query"}
ORIGIN = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]


started = api_support.scene_workspace


def _edit(client: TestClient, workspace: str, file: str, edit: dict[str, Any], **extra: Any) -> Any:
    body = {"id": "e1", "env": "narrow.env", "file": file, "edit": edit, **extra}
    return client.post(f"{API}/workspaces/{workspace}/edits", json=body)


def _scene(client: TestClient, workspace: str) -> dict[str, Any]:
    response = client.get(f"{API}/workspaces/{workspace}/scene", params=OPENED)
    assert response.status_code == 200, response.text
    scene: dict[str, Any] = response.json()
    return scene


def _collides(client: TestClient, workspace: str, config: list[float]) -> bool:
    body = {"env": "narrow.env", "robots": {"0": [config]}}
    response = client.post(f"{API}/workspaces/{workspace}/compute/collision", json=body)
    assert response.status_code == 200, response.text
    return not response.json()["valid"][0]


def _plate(client: TestClient, workspace: str, y: float) -> dict[str, Any]:
    """Obstacle multibody 1 (the plate below the robot) moved to height ``y``."""
    response = client.get(
        f"{API}/workspaces/{workspace}/scene/environment", params={"env": "narrow.env"}
    )
    assert response.status_code == 200, response.text
    plate = Environment.model_validate(response.json()).multibodies[1]
    body = plate.bodies[0]
    moved = body.model_copy(
        update={"transform": body.transform.model_copy(update={"position": (0.0, y, 0.0)})}
    )
    multibody: dict[str, Any] = plate.model_copy(update={"bodies": [moved]}).model_dump(mode="json")
    return multibody


def test_moving_an_obstacle_changes_the_scene_and_its_collisions_and_undo_restores_them(
    started: tuple[Api, TestClient, str],
) -> None:
    _api, client, workspace = started
    assert not _collides(client, workspace, ORIGIN)
    before = _scene(client, workspace)
    moved = {"op": "put_multibody", "index": 1, "multibody": _plate(client, workspace, -0.5)}
    response = _edit(client, workspace, "narrow.env", moved, label="move plate")
    assert response.status_code == 200, response.text
    applied = response.json()
    assert applied["version"] == 1 and applied["label"] == "move plate"
    assert _collides(client, workspace, ORIGIN)
    after = _scene(client, workspace)
    assert after["version"] != before["version"]
    assert after["document"]["bodies"][1]["matrix"] != before["document"]["bodies"][1]["matrix"]
    state = next(s for s in after["states"] if s["path"] == "narrow.env")
    assert state == {"path": "narrow.env", "revision": 1, "edits": 1, "stale": False}
    assert _edit(client, workspace, "narrow.env", applied["inverse"]).status_code == 200
    assert not _collides(client, workspace, ORIGIN)
    assert _scene(client, workspace)["document"]["bodies"] == before["document"]["bodies"]


def test_a_dragged_obstacle_is_checked_without_an_edit(
    started: tuple[Api, TestClient, str],
) -> None:
    _api, client, workspace = started
    plate = _plate(client, workspace, -0.5)
    body: dict[str, Any] = {
        "env": "narrow.env",
        "robots": {"0": [ORIGIN]},
        "multibodies": {"1": plate},
    }
    response = client.post(f"{API}/workspaces/{workspace}/compute/collision", json=body)
    assert response.status_code == 200, response.text
    assert response.json()["collisions"][0] == [["robot/0", "obstacle/0"]]
    assert not _collides(client, workspace, ORIGIN)  # nothing was edited
    body["multibodies"] = {"0": plate}
    error = error_of(client.post(f"{API}/workspaces/{workspace}/compute/collision", json=body), 422)
    assert "robot stays a robot" in error["message"]


def test_a_node_inside_an_obstacle_is_kept_and_marked_invalid(
    started: tuple[Api, TestClient, str],
) -> None:
    _api, client, workspace = started
    inside = [0.0, 0.75, 0.0, 0.0, 0.0, 0.0]
    free = [0.0, 3.0, 0.0, 0.0, 0.0, 0.0]
    response = _edit(
        client, workspace, "narrow.map", {"op": "put_nodes", "configs": [inside, free]}
    )
    assert response.status_code == 200, response.text
    applied = response.json()
    assert applied["edit"]["ids"] == [2, 3]
    assert applied["invalid_nodes"] == [2]
    assert applied["inverse"] == {"op": "remove_nodes", "ids": [2, 3]}
    assert _scene(client, workspace)["document"]["roadmap"]["nodes"] == 4


def test_an_edge_through_an_obstacle_is_refused_and_a_free_one_added(
    started: tuple[Api, TestClient, str],
) -> None:
    _api, client, workspace = started
    above = [0.0, 3.0, 0.0, 0.0, 0.0, 0.0]
    aside = [6.5, 3.0, 6.5, 0.0, 0.0, 0.0]
    assert (
        _edit(
            client, workspace, "narrow.map", {"op": "put_nodes", "configs": [above, aside]}
        ).status_code
        == 200
    )
    through = {"op": "put_edges", "edges": [{"source": 0, "target": 2}]}
    error = error_of(_edit(client, workspace, "narrow.map", through), 422)
    assert error["error"] == "collides"
    assert "from node 0 to node 2" in error["message"]
    free = {"op": "put_edges", "edges": [{"source": 2, "target": 3}]}
    response = _edit(client, workspace, "narrow.map", free)
    assert response.status_code == 200, response.text
    assert len(response.json()["edit"]["edges"]) == 2  # the map lists its pairs both ways
    assert _scene(client, workspace)["document"]["roadmap"]["edges"] == 2


def test_saving_writes_a_new_revision_that_reads_back_with_the_edit(
    started: tuple[Api, TestClient, str],
) -> None:
    _api, client, workspace = started
    _edit(client, workspace, "narrow.map", {"op": "put_nodes", "configs": [[0.0, 3.0, 0, 0, 0, 0]]})
    body = {"path": "narrow.map", "env": "narrow.env", "revision": 1}
    response = client.post(f"{API}/workspaces/{workspace}/edits/save", json=body)
    assert response.status_code == 200, response.text
    assert response.json()["revision"] == 2
    text = download(client, workspace, "narrow.map").text
    assert roadmap_format.loads(text).node_count == 3
    state = _scene(client, workspace)["states"]
    assert {"path": "narrow.map", "revision": 2, "edits": 0, "stale": False} in state
    again = error_of(client.post(f"{API}/workspaces/{workspace}/edits/save", json=body), 409)
    assert again["error"] == "conflict"
    assert again["detail"] == {"path": "narrow.map", "current_revision": 2}, "the one to name"


def test_an_edit_racing_a_save_comes_after_the_saves_announcement(
    started: tuple[Api, TestClient, str], monkeypatch: pytest.MonkeyPatch
) -> None:
    """An edit sent while a save is being announced waits for it: in the log, no edit of
    the new revision comes before the event that tells of that revision."""
    _api, client, workspace = started
    _edit(client, workspace, "narrow.map", {"op": "put_nodes", "configs": [[0.0, 3.0, 0, 0, 0, 0]]})
    racing: list[threading.Thread] = []
    original = file_routes.announce

    def announce_slowly(*args: Any) -> None:
        edit = {"op": "put_nodes", "configs": [[0.0, 2.0, 0, 0, 0, 0]]}
        racing.append(threading.Thread(target=_edit, args=(client, workspace, "narrow.map", edit)))
        racing[0].start()
        racing[0].join(0.5)  # blocked until the announcement is made
        original(*args)

    monkeypatch.setattr(file_routes, "announce", announce_slowly)
    body = {"path": "narrow.map", "env": "narrow.env", "revision": 1}
    saved = client.post(f"{API}/workspaces/{workspace}/edits/save", json=body)
    assert saved.status_code == 200, saved.text
    racing[0].join(10)
    log = client.get(f"{API}/workspaces/{workspace}/events").json()
    kinds = [event["type"] for event in log if event["type"] in ("files_changed", "scene_edit")]
    assert kinds[-2:] == ["files_changed", "scene_edit"], kinds
    assert {"path": "narrow.map", "revision": 2, "edits": 1, "stale": False} in _scene(
        client, workspace
    )["states"]


def test_a_stale_draft_gets_409_and_is_saved_under_another_name(
    started: tuple[Api, TestClient, str],
) -> None:
    _api, client, workspace = started
    _edit(client, workspace, "narrow.map", {"op": "remove_nodes", "ids": [1]})
    original = download(client, workspace, "narrow.map").content
    put = client.put(
        f"{API}/workspaces/{workspace}/files/narrow.map",
        content=original + b"# changed elsewhere\n",
        headers={"If-Match": '"1"'},
    )
    assert put.status_code == 200, put.text
    assert {"path": "narrow.map", "revision": 1, "edits": 1, "stale": True} in _scene(
        client, workspace
    )["states"]
    body = {"path": "narrow.map", "env": "narrow.env", "revision": 1}
    assert error_of(client.post(f"{API}/workspaces/{workspace}/edits/save", json=body), 409)
    body["save_as"] = "narrow-edited.map"
    response = client.post(f"{API}/workspaces/{workspace}/edits/save", json=body)
    assert response.status_code == 200, response.text
    assert (
        roadmap_format.loads(download(client, workspace, "narrow-edited.map").text).node_count == 1
    )
    assert roadmap_format.loads(download(client, workspace, "narrow.map").text).node_count == 2


def test_edits_come_over_the_websocket_to_everyone_and_refusals_to_the_sender(
    started: tuple[Api, TestClient, str],
) -> None:
    api, client, workspace = started
    api.create_user("watcher")
    api.add_member(client, workspace, "watcher", "viewer")
    watcher = api.token_client("watcher")
    url = f"/ws/workspaces/{workspace}"
    with connect(client, url) as editor_socket, connect(watcher, url) as viewer_socket:
        receive_until(editor_socket, lambda m: m["type"] == "hello")
        receive_until(viewer_socket, lambda m: m["type"] == "hello")
        edit = {"op": "put_nodes", "configs": [[0.0, 3.0, 0, 0, 0, 0]]}
        request = {"id": "n1", "env": "narrow.env", "file": "narrow.map", "edit": edit}
        editor_socket.send_json({"type": "scene_edit", "edit": request})
        for socket in (editor_socket, viewer_socket):
            event, _ = receive_until(
                socket, lambda m: m["type"] == "event" and m["kind"] == "scene_edit"
            )
            assert event["payload"]["id"] == "n1"
            assert event["payload"]["edit"]["ids"] == [2]
            assert event["actor"] == "sceneuser"
        bad = {**request, "id": "n2", "edit": {"op": "remove_nodes", "ids": [99]}}
        editor_socket.send_json({"type": "scene_edit", "edit": bad})
        error, _ = receive_until(editor_socket, lambda m: m["type"] == "error")
        assert error["edit_id"] == "n2" and "no node 99" in error["message"]
        viewer_socket.send_json({"type": "scene_edit", "edit": request})
        refused, _ = receive_until(viewer_socket, lambda m: m["type"] == "error")
        assert refused["error"] == "forbidden"


def test_discarding_drops_the_draft_for_everyone(started: tuple[Api, TestClient, str]) -> None:
    _api, client, workspace = started
    _edit(client, workspace, "narrow.query", {"op": "remove_query", "index": 0})
    assert _scene(client, workspace)["document"]["queries"] == []
    response = client.post(
        f"{API}/workspaces/{workspace}/edits/discard", params={"path": "narrow.query"}
    )
    assert response.status_code == 204
    assert len(_scene(client, workspace)["document"]["queries"]) == 1
    again = client.post(
        f"{API}/workspaces/{workspace}/edits/discard", params={"path": "narrow.query"}
    )
    assert error_of(again, 404)


def test_bad_edits_are_422_with_what_did_not_fit(started: tuple[Api, TestClient, str]) -> None:
    _api, client, workspace = started
    short = {"op": "put_nodes", "configs": [[0.0, 1.0]]}
    assert "6 values" in error_of(_edit(client, workspace, "narrow.map", short), 422)["message"]
    wrong = {"op": "put_frames", "index": 0, "configs": {"0": [ORIGIN]}}
    assert "cannot take" in error_of(_edit(client, workspace, "narrow.map", wrong), 422)["message"]
    mesh = {
        "op": "put_multibody",
        "index": 1,
        "multibody": {"kind": "passive", "bodies": [{"mesh": "nowhere.g"}]},
    }
    assert "nowhere.g" in error_of(_edit(client, workspace, "narrow.env", mesh), 422)["message"]
    assert error_of(_edit(client, workspace, "robot.g", short), 422)
    frames = {"op": "put_frames", "index": 5, "configs": {"0": [ORIGIN]}}
    assert "2 frames" in error_of(_edit(client, workspace, "narrow.path", frames), 422)["message"]


def test_the_path_is_checked_again_with_a_dragged_obstacle(
    started: tuple[Api, TestClient, str],
) -> None:
    _api, client, workspace = started
    url = f"{API}/workspaces/{workspace}/scene/path-validity"
    assert client.get(url, params=OPENED).json()["valid"] == [True, True]
    body = {**OPENED, "multibodies": {"1": _plate(client, workspace, -0.5)}}
    response = client.post(url, json=body)
    assert response.status_code == 200, response.text
    assert response.json()["valid"] == [False, True]
    assert client.get(url, params=OPENED).json()["valid"] == [True, True]


def test_a_path_frame_is_read_for_editing_and_changed(started: tuple[Api, TestClient, str]) -> None:
    _api, client, workspace = started
    url = f"{API}/workspaces/{workspace}/scene/path-frame"
    params = {"env": "narrow.env", "path": "narrow.path"}
    frame = client.get(url, params={**params, "frame": 1}).json()
    assert frame["frames"] == 2 and frame["configs"]["0"][0] == 6.5 and frame["node_ids"] is None
    moved = {"op": "put_frames", "index": 1, "configs": {"0": [[1.0, 2.5, 0, 0, 0, 0]]}}
    assert _edit(client, workspace, "narrow.path", moved).status_code == 200
    assert client.get(url, params={**params, "frame": 1}).json()["configs"]["0"][:2] == [1.0, 2.5]
    assert "2 frames" in error_of(client.get(url, params={**params, "frame": 2}), 422)["message"]


def test_chosen_components_are_saved_to_a_new_map(started: tuple[Api, TestClient, str]) -> None:
    _api, client, workspace = started
    apart = [[6.5, 3.0, 6.5, 0, 0, 0], [6.5, 3.5, 6.5, 0, 0, 0], [6.0, 3.5, 6.5, 0, 0, 0]]
    _edit(client, workspace, "narrow.map", {"op": "put_nodes", "configs": apart})
    joined = [{"source": 2, "target": 3}, {"source": 3, "target": 4}]
    assert (
        _edit(client, workspace, "narrow.map", {"op": "put_edges", "edges": joined}).status_code
        == 200
    )
    url = f"{API}/workspaces/{workspace}/edits/save"
    body = {"path": "narrow.map", "env": "narrow.env", "revision": 1, "components": [0]}
    assert "new file" in error_of(client.post(url, json=body), 422)["message"]
    body["save_as"] = "largest.map"
    assert client.post(url, json=body).status_code == 200, "the 3-node component"
    saved = roadmap_format.loads(download(client, workspace, "largest.map").text)
    assert sorted(saved.ids.tolist()) == [2, 3, 4] and saved.edge_count == 2
    assert {"path": "narrow.map", "revision": 1, "edits": 2, "stale": False} in _scene(
        client, workspace
    )["states"]
    body |= {"components": [5], "save_as": "none.map"}
    assert "components 0 to 1" in error_of(client.post(url, json=body), 422)["message"]


def test_meshes_outside_the_workspace_are_refused(
    started: tuple[Api, TestClient, str], tmp_path: Path
) -> None:
    _api, client, workspace = started
    (tmp_path / "outside.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    text = download(client, workspace, "narrow.env").text
    for name in ("../../../../outside.obj", str(tmp_path / "outside.obj")):
        escaped = text.replace("plate.g", name)
        assert upload(client, workspace, {"escape.env": escaped.encode()}).status_code == 201
        scene = client.get(f"{API}/workspaces/{workspace}/scene", params={"env": "escape.env"})
        assert "outside the workspace" in error_of(scene, 422)["message"]
    plate = _plate(client, workspace, 0.0)
    plate["bodies"][0]["mesh"] = "../../../../outside.obj"
    moved = {"op": "put_multibody", "index": 1, "multibody": plate}
    assert "no mesh" in error_of(_edit(client, workspace, "narrow.env", moved), 422)["message"]


def test_misfit_edits_are_refused_and_their_inverses_apply(
    started: tuple[Api, TestClient, str],
) -> None:
    _api, client, workspace = started
    removed = _edit(client, workspace, "narrow.map", {"op": "remove_nodes", "ids": [1, 1]})
    assert removed.status_code == 200, removed.text
    assert _edit(client, workspace, "narrow.map", removed.json()["inverse"]).status_code == 200
    for bad in (
        {"op": "remove_nodes", "ids": []},
        {"op": "put_nodes", "ids": [-5], "configs": [ORIGIN]},
        {"op": "put_nodes", "ids": [2**70], "configs": [ORIGIN]},
        {"op": "put_edges", "edges": [{"source": 0, "target": 1, "intermediates": [[1.0]]}]},
        {
            "op": "batch",
            "edits": [
                {"op": "put_nodes", "ids": [7], "configs": [ORIGIN]},
                {"op": "remove_nodes", "ids": [7]},
                {"op": "put_edges", "edges": [{"source": 7, "target": 0}]},
            ],
        },
    ):
        response = _edit(client, workspace, "narrow.map", bad)
        assert response.status_code == 422, (bad, response.text)
    nan = {"op": "put_nodes", "configs": [[float("nan"), 0, 0, 0, 0, 0]]}
    raw = json.dumps({"id": "n", "env": "narrow.env", "file": "narrow.map", "edit": nan})
    headers = {"Content-Type": "application/json"}
    sent = client.post(f"{API}/workspaces/{workspace}/edits", content=raw, headers=headers)
    assert sent.status_code == 422, sent.text
    box = {"shape": "box", "ranges": [[1, -1], [0, 0]]}
    refused = _edit(client, workspace, "narrow.env", {"op": "set_boundary", "boundary": box})
    assert "low < high" in error_of(refused, 422)["message"]


def test_a_deleted_nodes_id_is_not_given_again(started: tuple[Api, TestClient, str]) -> None:
    _api, client, workspace = started
    added = _edit(client, workspace, "narrow.map", {"op": "put_nodes", "configs": [ORIGIN]})
    assert added.json()["edit"]["ids"] == [2]
    assert _edit(client, workspace, "narrow.map", added.json()["inverse"]).status_code == 200
    again = _edit(client, workspace, "narrow.map", {"op": "put_nodes", "configs": [ORIGIN]})
    assert again.json()["edit"]["ids"] == [3]


def test_a_new_draft_after_a_discard_gets_fresh_buffers(
    started: tuple[Api, TestClient, str],
) -> None:
    _api, client, workspace = started
    url = f"{API}/workspaces/{workspace}/buffers/roadmap-configs"
    params = {"env": "narrow.env", "map": "narrow.map"}
    for x in (1.0, 2.0):
        moved = {"op": "put_nodes", "ids": [0], "configs": [[x, 0, 0, 0, 0, 0]]}
        assert _edit(client, workspace, "narrow.map", moved).status_code == 200
        configs, _ids = decode_roadmap_configs(client.get(url, params=params).content)
        assert configs[0][0] == x
        discard = f"{API}/workspaces/{workspace}/edits/discard"
        assert client.post(discard, params={"path": "narrow.map"}).status_code == 204


def test_the_websocket_survives_edits_that_fail(started: tuple[Api, TestClient, str]) -> None:
    _api, client, workspace = started
    with connect(client, f"/ws/workspaces/{workspace}") as socket:
        receive_until(socket, lambda m: m["type"] == "hello")
        edit = {"op": "remove_query", "index": 0}
        gone = {"id": "g1", "env": "narrow.env", "file": "gone.query", "edit": edit}
        socket.send_json({"type": "scene_edit", "edit": gone})
        error, _ = receive_until(socket, lambda m: m["type"] == "error")
        assert error["edit_id"] == "g1" and error["error"] == "not_found"
        socket.send_json({"type": "ping"})
        receive_until(socket, lambda m: m["type"] == "pong")


def test_drafts_are_read_back_from_the_event_log_after_a_restart(
    tmp_path: Path, fast_passwords: None
) -> None:
    data = tmp_path / "data"
    with Api(make_app(data, None)) as first:
        client = first.token_client("sceneuser")
        workspace = first.create_workspace(client)
        assert upload(client, workspace, scene_files()).status_code == 201
        token = client.headers["Authorization"]
        for config in ([0.0, 3.0, 0, 0, 0, 0], [6.5, 3.0, 6.5, 0, 0, 0]):
            _edit(client, workspace, "narrow.map", {"op": "put_nodes", "configs": [config]})
        removed = {"op": "remove_nodes", "ids": [3]}  # the largest id
        assert _edit(client, workspace, "narrow.map", removed).status_code == 200
        _edit(client, workspace, "narrow.query", {"op": "remove_query", "index": 0})
        discard = f"{API}/workspaces/{workspace}/edits/discard"
        assert client.post(discard, params={"path": "narrow.query"}).status_code == 204
    with Api(make_app(data, None)) as second:
        client = second.client
        client.headers["Authorization"] = token
        # An edit first (before any scene is read): it goes on from the restored draft, and
        # the deleted node's id is not given again.
        again = _edit(client, workspace, "narrow.map", {"op": "put_nodes", "configs": [ORIGIN]})
        assert again.json()["edit"]["ids"] == [4] and again.json()["version"] == 4
        scene = _scene(client, workspace)
        assert scene["document"]["roadmap"]["nodes"] == 4
        assert {"path": "narrow.map", "revision": 1, "edits": 4, "stale": False} in scene["states"]
        assert len(scene["document"]["queries"]) == 1


def test_a_malformed_dragged_multibody_or_a_deleted_file_is_a_clear_refusal(
    started: tuple[Api, TestClient, str],
) -> None:
    _api, client, workspace = started
    plate = _plate(client, workspace, 0.0)
    plate["joints"] = [{"parent": 0, "child": 5, "kind": "revolute"}]
    body = {"env": "narrow.env", "robots": {"0": [ORIGIN]}, "multibodies": {"1": plate}}
    url = f"{API}/workspaces/{workspace}/compute/collision"
    assert error_of(client.post(url, json=body), 422)["message"].startswith("multibody 1")
    assert client.delete(f"{API}/workspaces/{workspace}/files/narrow.query").status_code == 200
    gone = _edit(client, workspace, "narrow.query", {"op": "remove_query", "index": 0})
    assert "deleted at revision 2" in error_of(gone, 404)["message"]


def test_a_moving_obstacle_gets_a_path_of_its_own_saved_in_the_path_file(
    started: tuple[Api, TestClient, str],
) -> None:
    _api, client, workspace = started
    assert upload(client, workspace, crossing_files()).status_code == 201
    opened = {"env": "crossing.env", "path": "crossing.path"}
    base = f"{API}/workspaces/{workspace}"
    frame = client.get(f"{base}/scene/path-frame", params={**opened, "frame": 50}).json()
    assert frame["frames"] == frame["robot_frames"] == 100
    assert set(frame["obstacles"]) == {"2"} and abs(frame["obstacles"]["2"][1]) < 0.1
    own = client.get(f"{base}/scene/obstacle-path", params={**opened, "obstacle": 2}).json()
    assert own["frames"] == 100 and len(own["configs"]) == 100 and own["configs"][0] == [0, 2]
    wall = client.get(f"{base}/scene/obstacle-path", params={**opened, "obstacle": 0})
    assert "obstacle 0 is not a moving obstacle" in error_of(wall, 422)["message"]
    validity = f"{base}/scene/path-validity"
    assert client.get(validity, params=opened).json()["invalid"] > 0

    def edit(motion: dict[str, Any]) -> Any:
        body = {"id": "m1", "env": "crossing.env", "file": "crossing.path", "edit": motion}
        return client.post(f"{base}/edits", json=body)

    open_door = {"op": "put_motion", "obstacle": 2, "configs": [[0.0, 2.0]] * 120}
    applied = edit(open_door)
    assert applied.status_code == 200, applied.text
    assert client.get(validity, params=opened).json()["invalid"] == 0
    scene = client.get(f"{base}/scene", params=opened).json()["document"]
    assert scene["path"]["frames"] == 120 and scene["path"]["obstacles"] == [2]
    late = client.get(f"{base}/scene/path-frame", params={**opened, "frame": 110}).json()
    assert late["robot_frames"] == 100 and late["configs"]["0"] == [4.0, 0.0]

    static = edit({"op": "put_motion", "obstacle": 0, "configs": [[0.0, 1.0]]})
    assert "obstacle 0, which is not a moving obstacle" in error_of(static, 422)["message"]
    wide = edit({"op": "put_motion", "obstacle": 2, "configs": [[0.0, 1.0, 0.5]]})
    assert "3 values a frame, it has 2 DOFs" in error_of(wide, 422)["message"]

    saved = client.post(
        f"{base}/edits/save", json={"path": "crossing.path", "env": "crossing.env", "revision": 1}
    )
    assert saved.status_code == 200, saved.text
    text = download(client, workspace, "crossing.path").text
    assert "#VIZMO_OBSTACLE 2 120" in text
    undone = edit(applied.json()["inverse"])
    assert undone.status_code == 200, undone.text
    assert client.get(validity, params=opened).json()["invalid"] > 0
