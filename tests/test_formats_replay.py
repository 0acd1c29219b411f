"""``.vd`` debug replays: commands, inferred and environment widths, replaying, round trips."""

from __future__ import annotations

import math
import pathlib

import numpy as np
import pytest
from hypothesis import given

from tests.samples_cfg import planar_environment
from tests.samples_vizmo import DEBUG_VD, LEGACY_VD
from tests.strategies_vizmo import replays
from vizmo.errors import FormatError
from vizmo.formats import replay
from vizmo.model import (
    Environment,
    Region,
    RegionShape,
    RegionType,
    Replay,
    ReplayOp,
    ReplayProblem,
    replay_checkpoints,
    replay_state,
)

A = (0, (-4.5, -4.5, 0.0))
B = (0, (4.5, -4.5, math.pi / 2))
C = (0, (4.5, 4.5, math.pi))
BOX = Region(type=RegionType.ATTRACT, shape=RegionShape.BOX2D, values=(-1, -1, 1, 1))


def _sample() -> Replay:
    return replay.loads(DEBUG_VD, environment=planar_environment())


def test_commands_in_radians_and_query_lines_dropped() -> None:
    commands = _sample().commands
    assert len(commands) == 17  # 18 lines, PMPL's Query skipped
    assert [c.op for c in commands[:3]] == [
        ReplayOp.ADD_NODE,
        ReplayOp.ADD_NODE,
        ReplayOp.ADD_TEMP_CFG,
    ]
    assert commands[1].cfgs.tolist() == [[4.5, -4.5, math.pi / 2]]
    assert commands[2].valid is False
    assert commands[5].text == "connecting #1 to #2"
    assert commands[6].cfgs.shape == (2, 3)
    assert commands[8].region == BOX
    assert _sample().count(ReplayOp.ADD_EDGE) == 2


def test_without_environment_widths_are_inferred_and_values_kept() -> None:
    commands = replay.loads(DEBUG_VD).commands
    assert commands[6].cfgs.tolist() == [[-4.5, -4.5, 0], [4.5, -4.5, 0.5]]
    assert replay.loads(DEBUG_VD).indexed


def test_replaying_step_by_step() -> None:
    commands = _sample()
    state = replay_state(commands, 6)
    assert list(state.nodes) == [A, B]
    assert state.temp_cfgs == [((0, (0.0, 0.0, math.pi / 4)), False)]
    assert state.ray == (0, (1.0, 0.0, 0.0))
    assert len(state.temp_edges) == 1
    assert state.comments == ["connecting #1 to #2"]
    state.step(commands.commands[6])  # AddEdge A B
    state.step(commands.commands[7])  # ClearLastTemp
    assert list(state.edges) == [(A, B)]
    assert not state.temp_cfgs
    assert not state.temp_edges
    assert state.ray is None
    state = replay_state(commands, 12)
    assert state.regions == [BOX]
    assert state.query == (A, C)
    assert state.query_path == [A, B, C]
    final = replay_state(commands)
    assert list(final.nodes) == [A, B]
    assert final.edges == {}
    assert (final.regions, final.comments, final.query, final.query_path) == ([], [], None, [])
    assert final.problems == []
    assert final.steps == 17


def test_edges_to_unknown_nodes_are_recorded_problems() -> None:
    text = "AddNode 0 1 2\nAddEdge 0 1 2 0 3 4\nRemoveNode 0 3 4\nAddNode 0 1 2\nAddNode 0 3 4\n"
    state = replay_state(replay.loads(text))
    assert [p.step for p in state.problems] == [1, 2, 3]
    assert isinstance(state.problems[0], ReplayProblem)
    assert "no node" in state.problems[0].message
    assert list(state.nodes) == [(0, (1.0, 2.0)), (0, (3.0, 4.0))]
    assert state.edges == {}


def test_removing_a_node_removes_its_edges_and_state_gives_a_roadmap() -> None:
    state = replay_state(_sample(), 11)
    roadmap = state.roadmap()
    assert roadmap.configs.tolist() == [list(k[1]) for k in (A, B, C)]
    assert sorted(map(tuple, roadmap.edges.tolist())) == [(0, 1), (1, 0), (1, 2), (2, 1)]
    state.step(Replay.model_validate(_sample()).commands[15])  # RemoveNode C
    assert list(state.nodes) == [A, B]
    assert list(state.edges) == [(A, B)]


def test_checkpoints_are_independent_snapshots() -> None:
    commands = _sample()
    states = replay_checkpoints(commands, every=5)
    assert [s.steps for s in states] == [0, 5, 10, 15, 17]
    assert [len(s.nodes) for s in states] == [0, 2, 3, 3, 2]
    resumed = states[2].copy()
    for command in commands.commands[10:12]:
        resumed.step(command)
    assert resumed.query_path == [A, B, C]
    assert states[2].query is None
    with pytest.raises(ValueError):
        replay_checkpoints(commands, every=0)


def test_legacy_cfgs_without_index() -> None:
    legacy = replay.loads(LEGACY_VD, environment=planar_environment())
    assert not legacy.indexed
    assert legacy.commands[2].cfgs[:, 2].tolist() == [math.pi / 2, 3 * math.pi / 2]
    text = replay.dumps(legacy, planar_environment(), indexed=legacy.indexed)
    assert text.splitlines()[0].split() == ["AddNode", *[f"{v:.17e}" for v in (-4.5, -4.5, 0.25)]]
    current = replay.dumps(legacy, planar_environment())
    assert current.splitlines()[0].split()[1] == "0"
    assert replay.loads(current, environment=planar_environment()) == legacy


def test_dumps_layout() -> None:
    text = replay.dumps(
        replay.loads("AddTempCfg 0 1 2 1\nComment\nClearAll\nAddRegion 1 SPHERE 1 2 3 0.5\n")
    )
    assert text == (
        "AddTempCfg    0 1.00000000000000000e+00 2.00000000000000000e+00 1\n"
        "Comment\n"
        "ClearAll\n"
        "AddRegion 1 SPHERE 1 2 3 0.5\n"
    )


@pytest.mark.parametrize(
    ("text", "line", "column", "message"),
    [
        ("AddNode 0 1 2\nJump 0 1 2\n", 2, 1, "unknown debug command"),
        ("AddEdge 0 1 2 0 3\n", 1, 17, "unequal width"),
        ("AddEdge\n", 1, 1, "unequal width"),
        ("AddTempCfg 0 1 2 5\n", 1, 18, "bad validity"),
        ("AddTempCfg\n", 1, 1, "bad validity"),
        ("ClearAll now\n", 1, 10, "unexpected token"),
        ("AddNode 0 1 2\nAddNode 0 1 2 3\n", 2, 15, "wrong number of configuration values"),
        ("AddNode 0 1 nan\n", 1, 13, "bad number"),
        ("AddEdge 0 1 2 1 3 4\n", 1, 15, "between robots"),
        ("AddRegion 0 BOX 1 1 1 0 0 0\n", 1, 11, "minimum exceeds"),
        ("AddRegion 0 BOX2D 1 1 2\n", 1, None, "unexpected end"),
        ("RemoveRegion 0 BOX2D 0 0 1 1 9\n", 1, 30, "after the region"),
        ("AddNode 0 1 2\nAddNode x 1 2\n", 2, 9, "bad number"),
    ],
)
def test_errors_say_where(text: str, line: int, column: int | None, message: str) -> None:
    with pytest.raises(FormatError, match=message) as error:
        replay.loads(text, file="x.vd")
    assert (error.value.file, error.value.line, error.value.column) == ("x.vd", line, column)


def test_environment_fixes_the_width() -> None:
    with pytest.raises(FormatError, match="wrong number of configuration values") as error:
        replay.loads("AddNode 0 1 2 0 5\n", file="x.vd", environment=planar_environment())
    assert error.value.line == 1
    legacy = replay.loads("AddNode 0 1 0.5\n", environment=planar_environment())
    assert not legacy.indexed
    assert legacy.commands[0].cfgs.tolist() == [[0, 1, math.pi]]
    with pytest.raises(FormatError, match="no such robot"):
        replay.loads("AddNode 1 1 2 0\n", environment=planar_environment())


def test_empty_and_comment_only_files() -> None:
    assert replay.loads("") == Replay()
    assert replay.loads("# nothing\n\nQuery 0 1 0 2\n").commands == []


def test_read_and_write_files(tmp_path: pathlib.Path) -> None:
    source = tmp_path / "run.vd"
    source.write_text(DEBUG_VD)
    commands = replay.read(source, environment=planar_environment())
    target = tmp_path / "out" / "copy.vd"
    replay.write(commands, target, environment=planar_environment())
    assert replay.read(target, environment=planar_environment()) == commands
    (tmp_path / "bad.vd").write_text("Fly\n")
    with pytest.raises(FormatError) as error:
        replay.read(tmp_path / "bad.vd")
    assert error.value.file == str(tmp_path / "bad.vd")
    with pytest.raises(FormatError, match="no such file"):
        replay.read(tmp_path / "missing.vd")


def _round_trip(commands: Replay, environment: Environment | None) -> None:
    text = replay.dumps(commands, environment)
    once = replay.loads(text, environment=environment)
    again = replay.dumps(once, environment)
    assert replay.loads(again, environment=environment) == once
    assert replay.dumps(replay.loads(again, environment=environment), environment) == again
    assert len(once.commands) == len(commands.commands)
    for a, b in zip(once.commands, commands.commands, strict=True):
        assert (a.op, a.robot, a.valid, a.text, a.region) == (
            b.op,
            b.robot,
            b.valid,
            b.text,
            b.region,
        )
        assert np.allclose(a.cfgs, b.cfgs, rtol=1e-15, atol=1e-12)


@given(replays())
def test_round_trip_without_environment(commands: Replay) -> None:
    _round_trip(commands, None)
    assert replay.loads(replay.dumps(commands)) == commands


@given(replays(width=3))
def test_round_trip_with_environment(commands: Replay) -> None:
    _round_trip(commands, planar_environment(robots=2))


@given(replays(width=3))
def test_replay_never_fails_and_checkpoints_agree(commands: Replay) -> None:
    final = replay_state(commands)
    assert replay_checkpoints(commands, every=4)[-1] == final
    assert final.steps == len(commands.commands)
