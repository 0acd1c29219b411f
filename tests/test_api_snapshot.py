"""``GET .../snapshot``: the scene drawn by the server's renderer as a PNG, the same picture
of the same files from a cache (ETag, 304), a new one after an edit, and 503 without a
renderer."""

from __future__ import annotations

import io
from pathlib import Path

from fastapi.testclient import TestClient
from PIL import Image

from tests import api_support
from tests.api_support import API, Api, error_of, make_app, scene_files, upload

fast_passwords = api_support.fast_passwords
started = api_support.scene_workspace
OPENED: dict[str, str | int] = {
    "env": "narrow.env",
    "map": "narrow.map",
    "path": "narrow.path",
    "query": "narrow.query",
}


def _shot(client: TestClient, workspace: str, **params: str | int) -> tuple[int, bytes, str]:
    response = client.get(f"{API}/workspaces/{workspace}/snapshot", params={**OPENED, **params})
    return response.status_code, response.content, response.headers.get("etag", "")


def test_the_scene_comes_as_a_png_and_again_from_the_cache(
    started: tuple[Api, TestClient, str],
) -> None:
    _api, client, workspace = started
    status, png, etag = _shot(client, workspace, width=400, height=300, camera="iso")
    assert status == 200, png[:200]
    assert Image.open(io.BytesIO(png)).size == (400, 300)
    url = f"{API}/workspaces/{workspace}/snapshot"
    params: dict[str, str | int] = {**OPENED, "width": 400, "height": 300, "camera": "iso"}
    again = client.get(url, params=params, headers={"If-None-Match": etag})
    assert again.status_code == 304
    other = _shot(client, workspace, width=400, height=300, camera="top")
    assert other[0] == 200 and other[2] != etag
    assert client.get(url, params={**params, "width": 0}).status_code == 422
    assert client.get(url, params={**params, "camera": "sideways"}).status_code == 422

    moved = {"op": "remove_query", "index": 0}
    body = {"id": "e1", "env": "narrow.env", "file": "narrow.query", "edit": moved}
    assert client.post(f"{API}/workspaces/{workspace}/edits", json=body).status_code == 200
    after = _shot(client, workspace, width=400, height=300, camera="iso")
    assert after[0] == 200 and after[2] != etag and after[1] != png  # no markers now


def test_without_a_renderer_a_snapshot_is_503(tmp_path: Path, fast_passwords: None) -> None:
    unbuilt = tmp_path / "no-frontend"
    with Api(make_app(tmp_path / "data", None, frontend=unbuilt)) as api:
        client = api.token_client("painter")
        workspace = api.create_workspace(client)
        assert upload(client, workspace, scene_files()).status_code == 201
        response = client.get(f"{API}/workspaces/{workspace}/snapshot", params=OPENED)
        assert "not built" in error_of(response, 503)["message"]
