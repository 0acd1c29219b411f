"""The text check of the editor (``POST .../check-text``): valid text gets the counts
``vizmo info`` gives of the same file, a parse error is a 200 answer with the error on its
line, and what cannot be checked is refused with 4xx JSON.

The route does not depend on the database, so it runs on SQLite only."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
from fastapi.testclient import TestClient

from tests import api_support
from tests.api_support import API, Api, error_of, files_of, scene_files, upload
from vizmo.formats.registry import read, read_environment
from vizmo.summary import summarize

fast_passwords = api_support.fast_passwords
PROBLEM = """[problem]
name=plates
robot=robot.g
start.x=0
start.y=0
start.theta=0
goal.x=1
goal.y=1
goal.theta=0
"""


started = api_support.scene_workspace


def check(
    client: TestClient, workspace: str, path: str, text: str, env: str | None = "narrow.env"
) -> Any:
    return client.post(
        f"{API}/workspaces/{workspace}/check-text", json={"path": path, "text": text, "env": env}
    )


def answer_of(client: TestClient, workspace: str, path: str, text: str, **kwargs: Any) -> Any:
    response = check(client, workspace, path, text, **kwargs)
    assert response.status_code == 200, response.text
    return response.json()


def text_of(name: str) -> str:
    return scene_files()[name].decode()


def with_line(text: str, number: int, new: str) -> str:
    """``text`` with its 1-based line ``number`` replaced by ``new``."""
    lines = text.splitlines()
    lines[number - 1] = new
    return "\n".join(lines) + "\n"


def line_with(text: str, needle: str) -> int:
    """The 1-based number of the first line of ``text`` that holds ``needle``."""
    return next(i for i, line in enumerate(text.splitlines(), start=1) if needle in line)


@pytest.mark.parametrize("name", ["narrow.env", "narrow.map", "narrow.path", "narrow.query"])
def test_valid_text_gets_the_counts_of_vizmo_info(
    started: tuple[Api, TestClient, str], tmp_path: Path, name: str
) -> None:
    _api, client, workspace = started
    for file, content in scene_files().items():
        (tmp_path / file).write_bytes(content)
    environment = read_environment(tmp_path / "narrow.env")
    expected = summarize(read(tmp_path / name, environment=environment))
    answer = answer_of(client, workspace, name, text_of(name))
    assert answer == {"ok": True, "errors": [], "summary": expected}


def test_an_edited_environment_is_counted_as_typed(started: tuple[Api, TestClient, str]) -> None:
    _api, client, workspace = started
    text = text_of("narrow.env")
    obstacle = text[text.index("Passive") : text.index("\n\n", text.index("Passive")) + 2]
    edited = text.replace("Multibodies\n3", "Multibodies\n4") + "\n" + obstacle
    summary = answer_of(client, workspace, "narrow.env", edited)["summary"]
    assert (summary["kind"], summary["multibodies"], summary["obstacles"]) == ("environment", 4, 3)
    assert summary["meshes"] == 2


def broken_environment() -> tuple[str, int]:
    text = text_of("narrow.env")
    line = line_with(text, "plate.g")
    return with_line(text, line, "plate.g -c(0.35 0.45 0.6 1) 0 -0.75 zero 0 0 0"), line


def broken_roadmap() -> tuple[str, int]:
    text = text_of("narrow.map")
    line = line_with(text, "GRAPHSTART") + 3  # the second vertex
    vertex = text.splitlines()[line - 1].split()
    vertex[-1] = "heavy"  # its edge's weight
    return with_line(text, line, " ".join(vertex)), line


def broken_path() -> tuple[str, int]:
    return with_line(text_of("narrow.path"), 5, "   0 6.5 2.5"), 5


def broken_query() -> tuple[str, int]:
    return with_line(text_of("narrow.query"), 2, "   0 6.5 2.5 6.5 0 0 quarter"), 2


def broken_problem() -> tuple[str, int]:
    return with_line(PROBLEM, 6, "start.theta=half"), 6


@pytest.mark.parametrize(
    ("name", "broken", "message"),
    [
        ("narrow.env", broken_environment, "bad number"),
        ("narrow.map", broken_roadmap, "bad number"),
        ("narrow.path", broken_path, "wrong number of configuration values"),
        ("narrow.query", broken_query, "bad number"),
        ("plates.cfg", broken_problem, "bad number for start.theta"),
    ],
)
def test_a_parse_error_is_an_answer_with_its_line(
    started: tuple[Api, TestClient, str], name: str, broken: Any, message: str
) -> None:
    _api, client, workspace = started
    text, line = broken()
    answer = answer_of(client, workspace, name, text)
    assert answer["ok"] is False
    assert answer["summary"] is None
    [error] = answer["errors"]
    assert error["line"] == line
    assert error["message"].startswith(message), error
    assert "narrow" not in error["message"] and "checkouts" not in error["message"]


def test_the_error_names_the_token_it_found(started: tuple[Api, TestClient, str]) -> None:
    _api, client, workspace = started
    text, line = broken_environment()
    [error] = answer_of(client, workspace, "narrow.env", text)["errors"]
    column = text.splitlines()[line - 1].index("zero") + 1
    assert error["column"] == column
    assert error["message"] == "bad number: expected x y z rx ry rz (degrees), found 'zero'"


def test_a_mesh_missing_from_the_workspace_is_an_error_on_the_line_naming_it(
    started: tuple[Api, TestClient, str],
) -> None:
    _api, client, workspace = started
    text = text_of("narrow.env").replace("robot.g", "meshes/robot.g")
    [error] = answer_of(client, workspace, "narrow.env", text)["errors"]
    assert error["line"] == line_with(text, "meshes/robot.g")
    assert "meshes/robot.g" in error["message"] and "no such file" in error["message"]


def test_a_new_file_in_a_folder_finds_its_meshes_there(
    started: tuple[Api, TestClient, str],
) -> None:
    _api, client, workspace = started
    answer = answer_of(client, workspace, "copies/narrow.env", text_of("narrow.env"))
    assert answer["ok"] is False
    assert "robot.g" in answer["errors"][0]["message"]
    files = {f"copies/{name}": scene_files()[name] for name in ["robot.g", "plate.g"]}
    assert upload(client, workspace, files).status_code == 201
    answer = answer_of(client, workspace, "copies/narrow.env", text_of("narrow.env"))
    assert answer["ok"] is True and answer["summary"]["meshes"] == 2


def test_a_robot_file_and_a_problem_are_read_too(started: tuple[Api, TestClient, str]) -> None:
    _api, client, workspace = started
    text = "1\nrobot.g Volumetric Rotational\nConnections\n{}\n"
    robot = answer_of(client, workspace, "arm.robot", text.format("none"))
    assert robot["ok"] is False
    assert robot["errors"][0]["line"] == 4
    robot = answer_of(client, workspace, "arm.robot", text.format(0))
    assert robot["summary"]["robots"] == 1 and robot["summary"]["dofs"] == [6]
    problem = answer_of(client, workspace, "plates.cfg", PROBLEM)
    assert problem["ok"] is True
    assert (problem["summary"]["kind"], problem["summary"]["name"]) == ("problem", "plates")


def test_without_an_environment_the_layout_is_inferred(
    started: tuple[Api, TestClient, str],
) -> None:
    _api, client, workspace = started
    roadmap = answer_of(client, workspace, "narrow.map", text_of("narrow.map"), env=None)
    assert roadmap["ok"] is True and roadmap["summary"]["dof_count"] == 6
    query = answer_of(client, workspace, "narrow.query", text_of("narrow.query"), env=None)
    assert query["ok"] is True and query["summary"]["configurations"] == 2


def test_checking_saves_nothing(started: tuple[Api, TestClient, str]) -> None:
    _api, client, workspace = started
    before = files_of(client, workspace)
    text, _line = broken_query()
    assert answer_of(client, workspace, "narrow.query", text)["ok"] is False
    assert answer_of(client, workspace, "other.query", text_of("narrow.query"))["ok"] is True
    assert files_of(client, workspace) == before


def test_a_viewer_may_check_and_a_non_member_gets_404(
    started: tuple[Api, TestClient, str],
) -> None:
    api, client, workspace = started
    viewer = api.token_client("viewer")
    stranger = api.token_client("stranger")
    api.add_member(client, workspace, "viewer", "viewer")
    assert answer_of(viewer, workspace, "narrow.query", text_of("narrow.query"))["ok"] is True
    error = error_of(check(stranger, workspace, "narrow.query", text_of("narrow.query")), 404)
    assert error["error"] == "not_found"
    assert check(api.anonymous(), workspace, "narrow.query", "").status_code == 401


@pytest.mark.parametrize("name", ["robot.g", "mesh.obj", "problem.xml"])
def test_a_kind_without_a_text_reader_is_refused(
    started: tuple[Api, TestClient, str], name: str
) -> None:
    _api, client, workspace = started
    error = error_of(check(client, workspace, name, "v 0 0 0\n"), 422)
    assert "no text reader" in error["message"]
    assert error["file"] == name


def test_what_cannot_be_checked_is_refused(started: tuple[Api, TestClient, str]) -> None:
    _api, client, workspace = started
    query = text_of("narrow.query")
    assert error_of(check(client, workspace, "notes.txt", query), 422)["error"] == "format_error"
    assert error_of(check(client, workspace, "../narrow.query", query), 400)["error"] == "invalid"
    error = error_of(check(client, workspace, "narrow.query", query, env="gone.env"), 404)
    assert "gone.env" in error["message"]
    broken, line = broken_environment()
    assert upload(client, workspace, {"broken.env": broken.encode()}).status_code == 201
    error = error_of(check(client, workspace, "narrow.query", query, env="broken.env"), 422)
    assert (error["file"], error["line"]) == ("broken.env", line)
