"""``vizmo plan`` as a user runs it: the files it writes read back with their preamble, the
command it prints runs again, OMPL.app problems, bad input, and the command line of a
request parsed back into the same request."""

from __future__ import annotations

import json
import shlex
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from vizmo.cli import build_parser, main
from vizmo.collision import CollisionWorld, check_batch, check_edges
from vizmo.commands.plan import request_from_args
from vizmo.demo.scenes import box_mesh, maze, write_demo
from vizmo.formats import byu
from vizmo.formats import query as query_format
from vizmo.formats.registry import read_environment, read_path, read_roadmap
from vizmo.model import Mesh
from vizmo.planning.request import PlanRequest
from vizmo.planning.results import command_line

KEYS = {
    "solved",
    "exact",
    "time",
    "nodes",
    "edges",
    "connected_components",
    "path_length",
    "simplified_length",
    "collision_checks",
    "command",
}


def vizmo(*args: str | Path, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "vizmo.cli", *map(str, args)],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
        cwd=cwd,
    )


def planned(*args: str | Path, cwd: Path | None = None) -> dict[str, Any]:
    done = vizmo("plan", *args, cwd=cwd)
    assert done.returncode == 0, done.stderr
    assert done.stderr == ""  # no warnings, and no nanobind leak report at exit
    (line,) = done.stdout.splitlines()
    document: dict[str, Any] = json.loads(line)
    assert set(document) >= KEYS
    return document


@pytest.fixture(scope="module")
def demo(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("plan")
    write_demo(maze(), folder)
    return folder / "maze"


def test_plan_writes_files_that_read_back_and_prints_its_command(demo: Path) -> None:
    out = demo / "out dir"  # a space, to see the command quoted
    document = planned(
        "maze.env",
        "--query",
        "maze.query",
        "--planner",
        "prm",
        "--seed",
        "2",
        "--time",
        "5",
        "--param",
        "max_nearest_neighbors=12",
        "--out-map",
        out / "maze.map",
        "--out-path",
        out / "maze.path",
        cwd=demo,
    )
    assert document["solved"] and document["exact"] and document["nodes"] >= 2
    assert document["path_length"] >= document["simplified_length"] > 0
    assert document["written"] == [str(out / "maze.map"), str(out / "maze.path")]
    expected = [
        *("vizmo", "plan", "maze.env", "--query", "maze.query", "--planner", "prm"),
        *("--time", "5.0", "--seed", "2", "--param", "max_nearest_neighbors=12"),
        *("--out-map", str(out / "maze.map"), "--out-path", str(out / "maze.path")),
    ]
    assert shlex.split(document["command"]) == expected
    environment = read_environment(demo / "maze.env")
    graph = read_roadmap(out / "maze.map", environment)
    path = read_path(out / "maze.path", environment)
    assert graph.env_file == "../maze.env"
    assert (graph.node_count, graph.edge_count) == (document["nodes"], document["edges"])
    assert graph.component_count == document["connected_components"]
    map_text = (out / "maze.map").read_text()
    head = map_text.splitlines()[:4]
    assert head == [
        "# Planned by vizmo plan",
        "# planner: prm",
        '# params: {"max_nearest_neighbors": 12}',
        "# sampler: uniform",
    ]
    assert "# seed: 2" in map_text and "# seed: 2" in (out / "maze.path").read_text()
    world = CollisionWorld(environment)
    frames = path.configs[0]
    assert check_batch(world, {0: frames}, names=False).valid.all()
    assert check_edges(world, {0: frames[:-1]}, {0: frames[1:]}).valid.all()
    goal = query_format.read(demo / "maze.query", environment=environment).queries[0]
    assert np.allclose(frames[[0, -1]], goal.waypoints[0][[0, -1]])

    # the printed command runs again; continued from the map, it keeps the roadmap
    again = shlex.split(document["command"])[2:]
    again[again.index(str(out / "maze.map"))] = str(out / "more.map")
    document = planned(*again, "--map", out / "maze.map", cwd=demo)
    more = read_roadmap(out / "more.map", environment)
    assert more.node_count >= graph.node_count and document["exact"]
    assert "--map" in shlex.split(document["command"])


def test_plan_an_ompl_app_problem(tmp_path: Path) -> None:
    """A .cfg names its meshes and query; its [planner] and [benchmark] fill in the planner
    (with its parameters) and the time limit."""
    byu.write(box_mesh(1, 1, 1), tmp_path / "robot.g")
    low, high = box_mesh(2, 16, 2), box_mesh(2, 6, 2)
    walls = Mesh(
        vertices=np.concatenate([low.vertices + (0, -6, 0), high.vertices + (0, 9, 0)]),
        faces=np.concatenate([low.faces, high.faces + len(low.vertices)]),
    )
    byu.write(walls, tmp_path / "world.g")
    (tmp_path / "gap.cfg").write_text(
        "[problem]\nrobot=robot.g\nworld=world.g\n"
        "start.x=-6\nstart.y=0\nstart.theta=0\ngoal.x=6\ngoal.y=0\ngoal.theta=1.57\n"
        "volume.min.x=-10\nvolume.min.y=-10\nvolume.max.x=10\nvolume.max.y=10\n"
        "[benchmark]\ntime_limit=4.0\n[planner]\nkpiece=\nkpiece.range=2\nrrt=\n"
    )
    document = planned(
        "gap.cfg", "--seed", "4", "--out-map", "gap.map", "--out-path", "gap.path", cwd=tmp_path
    )
    assert document["exact"]
    assert "--planner KPIECE1 --time 4.0 --seed 4 --param range=2.0" in document["command"]
    environment = read_environment(tmp_path / "gap.cfg")
    path = read_path(tmp_path / "gap.path", environment)
    world = CollisionWorld(environment)
    assert check_batch(world, {0: path.configs[0]}, names=False).valid.all()
    assert read_roadmap(tmp_path / "gap.map", environment).node_count == document["nodes"]


def test_plan_bitstar_leaves_no_leak_report(demo: Path) -> None:
    """BIT*'s planner data would leak OMPL's space information: the run does not read it."""
    document = planned(
        "maze.env", "--query", "maze.query", "--planner", "BITstar", "--time", "0.3", cwd=demo
    )
    assert document["nodes"] >= 0


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--planner", "SBL"], "vizmo plan: unknown planner 'SBL': expected one of"),
        (["--param", "range=1"], "vizmo plan: PRM has no parameter 'range'"),
        (["--sampler", "bridge_test", "--sampler-param", "stddev=x"], "stddev must be a number"),
        (["--seed", "0"], "vizmo plan: seed: Input should be greater than or equal to 1"),
        (["--query", "bad.query"], "bad.query:2:"),
        (["--query", "stuck.query"], "stuck.query: start configuration 0 of robot 0 collides"),
        (["--planner", "RRT", "--map", "missing.map"], "missing.map: no such file"),
        ([], "maze.env: the environment holds no query: give --query Q"),
    ],
)
def test_plan_bad_input_exits_2_with_one_line(
    demo: Path,
    args: list[str],
    message: str,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.chdir(demo)
    (demo / "bad.query").write_text("0 1\n0 not-a-number\n")
    (demo / "stuck.query").write_text("0 0\n3 -3\n")  # the start is in a wall
    if args and "--query" not in args:
        args = ["--query", "maze.query", *args]
    assert main(["plan", "maze.env", *args]) == 2
    err = capsys.readouterr().err
    assert message in err
    assert len(err.strip().splitlines()) == 1


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--param", "range"], "argument --param: expected key=value, got 'range'"),
        (["--time", "-1"], "argument --time: must be positive, got -1"),
        (["--all-queries", "--query-index", "1"], "not allowed with argument"),
    ],
)
def test_plan_usage_errors_exit_2(
    args: list[str], message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit) as done:
        main(["plan", "maze.env", "--query", "maze.query", *args])
    assert done.value.code == 2
    assert message in capsys.readouterr().err


@pytest.mark.parametrize(
    "request_",
    [
        PlanRequest(),
        PlanRequest(planner="RRTConnect", time_limit=2.5, seed=7, params={"range": 0.25}),
        PlanRequest(
            planner="RRTstar",
            params={"goal_bias": 0.1, "use_k_nearest": False, "number_sampling_attempts": 50},
            query=None,
            simplify=False,
            resolution=0.005,
        ),
        PlanRequest(
            planner="prm",
            sampler="gaussian",
            sampler_params={"stddev": 0.03},
            params={"max_nearest_neighbors": 9},
            query=2,
            time_limit=1e-3,
            seed=2**32 - 1,
        ),
        PlanRequest(planner="LazyPRM", params={"range": 1.5, "samples_per_batch": 20}),
    ],
)
def test_command_line_parses_back_into_the_request(request_: PlanRequest) -> None:
    argv = command_line(
        request_,
        env="my env.env",
        query="q's.query",
        map_in=None if request_.query else "in.map",
        out_map="out/a.map",
        out_path="out/a path.path",
    )
    assert argv[:3] == ["vizmo", "plan", "my env.env"]
    assert shlex.split(shlex.join(argv)) == argv
    args = build_parser().parse_args(argv[1:])
    assert args.env == "my env.env" and args.query == "q's.query"
    assert (args.out_map, args.out_path) == ("out/a.map", "out/a path.path")
    assert request_from_args(args) == request_
