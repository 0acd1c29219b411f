"""The ``vizmo`` command as a user runs it: JSON out, ``FILE:LINE: message`` errors, exit 2."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from vizmo.formats import roadmap
from vizmo.model import Roadmap


def vizmo(*args: str | Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "vizmo.cli", *map(str, args)],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )


def documents(*args: str | Path) -> list[dict[str, Any]]:
    done = vizmo(*args)
    assert done.returncode == 0, done.stderr
    return [json.loads(line) for line in done.stdout.splitlines()]


@pytest.fixture(scope="module")
def demo(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("demo")
    documents("demo", folder)
    return folder


def test_info_summarizes_each_kind(demo: Path) -> None:
    env, query, mesh = documents(
        "info", demo / "narrow/narrow.env", demo / "narrow/narrow.query", demo / "narrow/plate.g"
    )
    assert env["kind"] == "environment"
    assert (env["robots"], env["obstacles"], env["bodies"], env["dofs"]) == (1, 2, 3, [6])
    assert query["kind"] == "query" and query["configurations"] == 2
    assert (mesh["kind"], mesh["vertices"], mesh["triangles"]) == ("geometry", 8, 12)
    assert mesh["bounds"] == [[-5, -0.25, -5], [5, 0.25, 5]]
    (arm,) = documents("info", demo / "arm/arm.env")
    assert arm["dofs"] == [9] and arm["bodies"] == 5


def _write_map(folder: Path) -> Path:
    # Two components: 0-1-2 (PRM style, both directions) and 3 alone; 2D point robot.
    graph = Roadmap.from_arrays(
        np.array([0, 1, 2, 3]),
        np.array([[-3.0, 3.0], [-1.0, 3.0], [-3.0, 1.0], [3.0, -3.0]]),
        np.array([[0, 1], [1, 0], [0, 2], [2, 0]]),
        env_file="maze.env",
    )
    target = folder / "maze.map"
    roadmap.write(graph, target)
    return target


def test_info_counts_roadmap_pairs_once(demo: Path) -> None:
    (info,) = documents("info", _write_map(demo / "maze"))
    assert (info["nodes"], info["edges"], info["connected_components"]) == (4, 2, 2)


def test_check_reports_configurations_and_edges(demo: Path) -> None:
    report = documents(
        "check",
        demo / "maze/maze.env",
        "--query",
        demo / "maze/maze.query",
        "--map",
        _write_map(demo / "maze"),
        "--cfg",
        "0 0 0",
    )[0]
    configurations = report["configurations"]
    assert [c["source"] for c in configurations] == ["query"] * 2 + ["map"] * 4 + ["cfg"]
    assert all(c["valid"] for c in configurations[:6])
    # (0, 0) is in the middle of a wall block of the maze.
    assert configurations[6]["valid"] is False
    assert configurations[6]["collisions"] and configurations[6]["collisions"][0][0] == "robot/0"
    # Edge 0-1 runs along the free top corridor; edge 0-2 goes down the free left corridor.
    assert report["edges"] == [
        {"from": 0, "to": 1, "valid": True},
        {"from": 0, "to": 2, "valid": True},
    ]
    assert (report["valid"], report["invalid"]) == (8, 1)


def test_check_narrow_plates(demo: Path) -> None:
    report = documents(
        "check",
        demo / "narrow/narrow.env",
        "--cfg",
        "0 0 0 0 0 0 0",
        "--cfg",
        "0 0 0.6 0 0 0 0",
        "--cfg",
        "0 0 0 0 0 0 0.25",
        "--cfg",
        "0 0 9 0 0 0 0",
    )[0]
    outcome = [(c["valid"], c["collisions"]) for c in report["configurations"]]
    assert outcome == [
        (True, []),
        (False, [["robot/0", "obstacle/1"]]),
        (False, [["robot/0", "obstacle/0"], ["robot/0", "obstacle/1"]]),
        (False, [["robot/0", "boundary"]]),
    ]


def test_convert_between_formats(demo: Path, tmp_path: Path) -> None:
    documents("convert", demo / "narrow/robot.g", tmp_path / "robot.obj")
    documents("convert", tmp_path / "robot.obj", tmp_path / "robot.g")
    (info,) = documents("info", tmp_path / "robot.g")
    assert (info["vertices"], info["triangles"]) == (8, 12)

    source = _write_map(demo / "maze")
    documents("convert", source, tmp_path / "maze.graphml")
    documents("convert", tmp_path / "maze.graphml", tmp_path / "back.map")
    assert roadmap.read(tmp_path / "back.map").edge_count == 2

    documents("convert", demo / "arm/arm.env", tmp_path / "plum.env", "--variant", "plum")
    (info,) = documents("info", tmp_path / "plum.env")
    assert info["dofs"] == [9] and info["meshes"] == 3


def test_convert_ompl_problem_to_env_and_query(tmp_path: Path) -> None:
    import trimesh

    trimesh.creation.box(extents=(1, 1, 1)).export(tmp_path / "robot.stl")
    trimesh.creation.box(extents=(10, 1, 10)).export(tmp_path / "world.stl")
    (tmp_path / "p.cfg").write_text(
        "[problem]\nrobot=robot.stl\nworld=world.stl\n"
        "start.x=0\nstart.y=3\nstart.z=0\nstart.axis.x=0\nstart.axis.y=0\nstart.axis.z=1\n"
        "start.theta=0\ngoal.x=0\ngoal.y=-3\ngoal.z=0\ngoal.axis.x=1\ngoal.axis.y=0\n"
        "goal.axis.z=0\ngoal.theta=1.5707963267948966\n"
        "volume.min.x=-6\nvolume.min.y=-6\nvolume.min.z=-6\n"
        "volume.max.x=6\nvolume.max.y=6\nvolume.max.z=6\n"
    )
    out = tmp_path / "out"
    out.mkdir()
    (result,) = documents("convert", tmp_path / "p.cfg", out / "p.env")
    assert result["output"] == [str(out / "p.env"), str(out / "p.query")]
    env_info, query_info = documents("info", out / "p.env", out / "p.query")
    assert env_info["dofs"] == [6] and env_info["obstacles"] == 1
    assert query_info["configurations"] == 2
    report = documents("check", out / "p.env", "--query", out / "p.query")[0]
    assert report["valid"] == 2
    # The same problem checks the same when given as the .cfg itself.
    assert documents("check", tmp_path / "p.cfg", "--cfg", "0 0 0 0 0 0 0")[0]["invalid"] == 1


def test_bad_input_is_file_line_message_and_exit_2(tmp_path: Path) -> None:
    bad = tmp_path / "bad.env"
    bad.write_text("Boundary Box [0:1 ; 0:1 ; 0:1]\nMultibodies\n1\nActive\nx\n")
    done = vizmo("info", bad)
    assert done.returncode == 2 and done.stdout == ""
    assert re.match(
        rf"{re.escape(str(bad))}:3:1: the file ends before its 1 multibodies", done.stderr
    )
    assert "Traceback" not in done.stderr


@pytest.mark.parametrize(
    "args",
    [
        [],
        ["info"],
        ["nonsense"],
        ["info", "/no/such/file.env"],
        ["info", "file.unknown"],
        ["convert", "a.map", "b.env"],
        ["check", "/no/such.env", "--cfg", "0 1"],
    ],
)
def test_usage_and_missing_files_exit_2(args: list[str]) -> None:
    done = vizmo(*args)
    assert done.returncode == 2
    assert done.stderr.strip() and "Traceback" not in done.stderr


def test_info_goes_on_after_a_bad_file(demo: Path, tmp_path: Path) -> None:
    bad = tmp_path / "bad.query"
    bad.write_text("0 1 x\n")
    done = vizmo("info", bad, demo / "maze/maze.query")
    assert done.returncode == 2
    assert json.loads(done.stdout)["kind"] == "query"
    assert done.stderr.startswith(f"{bad}:1")


def test_convert_ompl_path_writes_angles_as_fractions_of_pi(tmp_path: Path) -> None:
    (tmp_path / "solution.path").write_text("1 2 0.5\n1.5 2 1.5707963267948966\n")
    documents("convert", tmp_path / "solution.path", tmp_path / "vizmo.path")
    lines = (tmp_path / "vizmo.path").read_text().splitlines()
    assert lines[0].split()[0] == "VIZMO_PATH_FILE" and lines[2] == "2"
    last = [float(v) for v in lines[4].split()]
    assert last == [0, 1.5, 2, 0.5]
    (info,) = documents("info", tmp_path / "vizmo.path")
    assert info["configurations"] == 2


def test_info_and_convert_vizmo_files(tmp_path: Path) -> None:
    from tests.samples_vizmo import write_samples

    samples = {p.name: p for p in write_samples(tmp_path)}
    kinds = [d["kind"] for d in documents("info", *samples.values())]
    assert sorted(set(kinds)) == ["camera", "regions", "replay", "skeleton", "sketch"]
    documents("convert", samples["user.regions"], tmp_path / "copy.regions")
    (copy,) = documents("info", tmp_path / "copy.regions")
    (original,) = documents("info", samples["user.regions"])
    assert copy["regions"] == original["regions"] == 4
    documents("convert", samples["legacy.vd"], tmp_path / "copy.vd")
    lines = (tmp_path / "copy.vd").read_text().splitlines()
    # Still without robot indices, so the angles keep their unit (fractions of a turn).
    assert [float(v) for v in lines[0].split()[1:]] == [-4.5, -4.5, 0.25]
    refused = vizmo("convert", samples["sketch.pathmap"], tmp_path / "one.userpath")
    assert refused.returncode == 2 and "one path" in refused.stderr


def test_info_of_xml_problems(tmp_path: Path) -> None:
    from tests.samples_xml import write_samples

    found = documents("info", *write_samples(tmp_path))
    assert [d["kind"] for d in found] == ["problem", "problem", "environment"]
    assert found[0]["labels"] == ["arm", "box", "snake"] and found[0]["robots"] == 3
