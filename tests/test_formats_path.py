"""``.path`` files of each version: units, link poses, several robots, round trips, errors."""

from __future__ import annotations

import math
import pathlib

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from tests.samples_cfg import (
    PATH_2012,
    PATH_20001022,
    PATH_20001125,
    planar_environment,
)
from vizmo.errors import FormatError
from vizmo.formats import path
from vizmo.model import Environment, Path, PathVariant


def test_2012_path() -> None:
    result = path.loads(PATH_2012, environment=planar_environment())
    assert result.variant is PathVariant.V2012
    assert result.frame_count == 3
    assert result.configs[0].tolist() == [
        [-4.5, -4.5, 0],
        [0, 0, math.pi / 4],
        [4.5, 4.5, math.pi / 2],
    ]


def test_20001125_path_has_no_index_and_turns() -> None:
    result = path.loads(PATH_20001125, environment=planar_environment())
    assert result.variant is PathVariant.V20001125
    assert result.configs[0][:, 2].tolist() == [0, math.pi / 4, math.pi / 2]
    unconverted = path.loads(PATH_20001125)
    assert unconverted.configs[0][:, 2].tolist() == [0, 0.125, 0.25]


def test_20001022_link_poses_in_radians() -> None:
    result = path.loads(PATH_20001022)
    assert result.variant is PathVariant.V20001022
    assert result.configs == {}
    assert result.link_poses is not None
    assert result.link_poses.shape == (2, 2, 6)
    assert result.link_poses[0, 1].tolist() == [1, 0, 0, 0, 0, math.pi / 2]
    assert result.link_poses[1, 0].tolist() == [0, 1, 0, 0, 0, math.pi / 4]
    assert result.frame_count == 2


def test_pmpl_20001125_label_over_indexed_cfgs_reads_as_2012() -> None:
    text = PATH_2012.replace("Version 2012", "Version 20001125")
    result = path.loads(text, environment=planar_environment())
    assert result.variant is PathVariant.V2012
    assert result == path.loads(PATH_2012, environment=planar_environment())


def test_writes_2012_by_default_and_the_own_variant_on_request() -> None:
    environment = planar_environment()
    old = path.loads(PATH_20001125, environment=environment)
    text = path.dumps(old, environment)
    assert text.splitlines()[:3] == ["VIZMO_PATH_FILE   Path Version 2012", "1", "3"]
    assert text.splitlines()[4] == (
        "   0 0.00000000000000000e+00 0.00000000000000000e+00 2.50000000000000000e-01"
    )
    assert path.loads(text, environment=environment) == old
    own = path.dumps(old, environment, variant=old.variant)
    assert own.splitlines()[0].endswith("20001125")
    assert own.splitlines()[4] == (
        "0.00000000000000000e+00 0.00000000000000000e+00 1.25000000000000000e-01"
    )


def test_link_pose_path_writes_as_20001022() -> None:
    poses = path.loads(PATH_20001022)
    text = path.dumps(poses)
    assert text.splitlines()[:3] == ["VIZMO_PATH_FILE   Path Version 20001022", "2", "2"]
    again = path.loads(text)
    assert again == poses
    assert path.dumps(again) == text
    with pytest.raises(ValueError, match="per-link poses only"):
        path.dumps(poses, variant=PathVariant.V2012)
    with pytest.raises(ValueError, match="has none"):
        path.dumps(path.loads(PATH_2012), variant=PathVariant.V20001022)


def test_several_robots_interleave_frames() -> None:
    environment = planar_environment(robots=2)
    frames = Path(
        configs={
            0: np.array([[0.0, 0, 0], [1, 1, 0.5], [2, 2, 1]]),
            1: np.array([[5.0, 5, 0], [6, 6, -0.5]]),
        }
    )
    text = path.dumps(frames, environment)
    lines = text.splitlines()
    assert lines[1:3] == ["2", "5"]
    assert [line.split()[0] for line in lines[3:]] == ["0", "1", "0", "1", "0"]
    assert path.loads(text, environment=environment) == path.loads(text, environment=environment)
    assert np.allclose(path.loads(text, environment=environment).configs[1], frames.configs[1])
    with pytest.raises(ValueError, match="only robot 0"):
        path.dumps(frames, environment, variant=PathVariant.V20001125)


@pytest.mark.parametrize(
    ("text", "line", "message"),
    [
        (PATH_2012.replace("\n3\n", "\n4\n"), 3, "frame count out of range"),
        (PATH_2012.replace("\n3\n", "\n3 3\n"), 3, "bad frame count"),
        (PATH_2012.replace("Version 2012", "Version 1999"), 1, "unknown path file version"),
        (PATH_2012.replace("0 0 0 0.25", "0 0 0.25"), 5, "wrong number of configuration values"),
        (PATH_2012.replace("0 0 0 0.25", "0 0 0 inf"), 5, "bad number"),
        (PATH_2012.replace("   0 0 0", "   x 0 0"), 5, "bad robot index"),
        ("VIZMO_PATH_FILE Path Version 2012\n1\n", 2, "too short"),
        (PATH_20001022.replace("\n2\n2\n", "\nx\n2\n"), 2, "bad link count"),
        (PATH_20001022.replace("0 0.25\n", "0\n"), 4, "wrong number of link pose values"),
        (PATH_20001022.replace("0 0.125", "0 nan"), 5, "bad number"),
        (PATH_20001022.replace("\n2\n2\n", "\n0\n2\n"), 2, "no links"),
    ],
)
def test_errors_say_where(text: str, line: int, message: str) -> None:
    with pytest.raises(FormatError, match=message) as error:
        path.loads(text, file="a.path")
    assert (error.value.file, error.value.line) == ("a.path", line)


def test_extra_lines_after_the_frames_are_ignored() -> None:
    assert path.loads(PATH_2012 + "junk after the path\n") == path.loads(PATH_2012)


def test_read_and_write_files(tmp_path: pathlib.Path) -> None:
    source = tmp_path / "robot.path"
    source.write_text(PATH_2012)
    loaded = path.read(source)
    path.write(loaded, tmp_path / "copy.path")
    assert (tmp_path / "copy.path").read_text() == path.dumps(loaded)
    (tmp_path / "bad.path").write_text("VIZMO_PATH_FILE Path Version 2012\n1\n2\n0 1\n")
    with pytest.raises(FormatError) as error:
        path.read(tmp_path / "bad.path")
    assert (error.value.file, error.value.line) == (str(tmp_path / "bad.path"), 3)


VALUES = st.floats(-1e3, 1e3, allow_nan=False, allow_infinity=False)


@st.composite
def paths(draw: st.DrawFn, robots: int, dofs: int) -> Path:
    configs = {}
    for robot in range(draw(st.integers(1, robots))):
        frames = draw(st.integers(1, 5))
        row = st.lists(VALUES, min_size=dofs, max_size=dofs)
        configs[robot] = np.array(draw(st.lists(row, min_size=frames, max_size=frames)))
    return Path(configs=configs)


def _settles(model: Path, environment: Environment | None, variant: PathVariant) -> None:
    once = path.loads(path.dumps(model, environment, variant), environment=environment)
    text = path.dumps(once, environment, variant)
    assert path.loads(text, environment=environment) == once
    assert path.dumps(path.loads(text, environment=environment), environment, variant) == text


@given(paths(robots=2, dofs=3))
def test_2012_round_trip(model: Path) -> None:
    _settles(model, planar_environment(robots=2), PathVariant.V2012)
    _settles(model, None, PathVariant.V2012)


@given(paths(robots=1, dofs=3))
def test_20001125_round_trip(model: Path) -> None:
    _settles(model, planar_environment(), PathVariant.V20001125)


@given(
    st.integers(0, 4).flatmap(
        lambda frames: st.integers(1, 3).flatmap(
            lambda links: st.lists(
                VALUES, min_size=frames * links * 6, max_size=frames * links * 6
            ).map(lambda v: np.array(v).reshape(frames, links, 6))
        )
    )
)
def test_20001022_round_trip(poses: np.ndarray) -> None:
    _settles(Path(link_poses=poses), None, PathVariant.V20001022)
