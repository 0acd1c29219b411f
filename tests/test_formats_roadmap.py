"""``.map``/``.cfgmap`` roadmaps: current and legacy variants, width inference, the fast
path against the careful walk, precise errors, round trips."""

from __future__ import annotations

import math
import pathlib

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tests.samples_cfg import (
    LEGACY_041805_MAP,
    LEGACY_061300_MAP,
    MAZE_MAP,
    TREE_CFGMAP,
    planar_environment,
    volumetric_environment,
)
from vizmo.errors import FormatError
from vizmo.formats import roadmap
from vizmo.formats.roadmap import _Layout, _Section, _Structure, _walk, _walk_simple
from vizmo.model import (
    BaseType,
    Body,
    Environment,
    Joint,
    JointKind,
    LegacyMapHeader,
    MultiBody,
    MultiBodyKind,
    Roadmap,
)

PLANAR_ENV = """\
Boundary Box2D [-5:5 ; -5:5]
Multibodies
1
Active
1
robot.g Planar Rotational
Connections
0
"""


def chain_environment(dofs: int) -> Environment:
    """A fixed-base chain of ``dofs`` revolute joints: every DOF an angle."""
    bodies = [Body(mesh="base.g", base_type=BaseType.FIXED)]
    bodies += [Body(mesh="link.g", base_type=BaseType.JOINT) for _ in range(dofs)]
    joints = [Joint(parent=i, child=i + 1, kind=JointKind.REVOLUTE) for i in range(dofs)]
    robot = MultiBody(kind=MultiBodyKind.ACTIVE, bodies=bodies, joints=joints)
    return Environment(multibodies=[robot])


def test_maze_prm_with_intermediates() -> None:
    graph = roadmap.loads(MAZE_MAP, file="maze.map")
    assert graph.env_file == "maze.env"
    assert graph.legacy is None
    assert graph.robot == 0
    assert graph.ids.tolist() == [0, 1, 2, 3]
    assert graph.configs.tolist()[3] == [4.5, 4.5, 1]
    assert graph.edges.tolist() == [
        [0, 1],
        [0, 2],
        [1, 0],
        [1, 3],
        [2, 0],
        [2, 3],
        [3, 1],
        [3, 2],
        [3, 0],
    ]
    assert graph.weights.tolist() == [9, 9.5, 9, 9.25, 9.5, 9, 9.25, 9, 12.75]
    assert graph.intermediate_offsets.tolist() == [0, 0, 1, 1, 3, 4, 4, 6, 6, 6]
    assert graph.edge_intermediates(3).tolist() == [[4.5, -1.5, 0.5], [4.5, 1.5, 0.75]]
    assert graph.planner_ids.tolist() == [-1] * 9
    assert graph.node_info is None
    assert graph.edge_count == 5
    assert graph.component_count == 1


def test_environment_converts_angles() -> None:
    graph = roadmap.loads(MAZE_MAP, environment=planar_environment())
    assert graph.configs[:, 2].tolist() == [0, math.pi / 2, -math.pi / 2, math.pi]
    assert graph.edge_intermediates(1).tolist() == [[-4.5, 0, math.pi / 4]]


def test_environment_named_by_the_header(tmp_path: pathlib.Path) -> None:
    (tmp_path / "maze.env").write_text(PLANAR_ENV)
    (tmp_path / "maze.map").write_text(MAZE_MAP)
    graph = roadmap.read(tmp_path / "maze.map")
    assert graph.configs[:, 2].tolist() == [0, math.pi / 2, -math.pi / 2, math.pi]
    (tmp_path / "maze.env").write_text("not an environment")
    assert roadmap.read(tmp_path / "maze.map").configs[:, 2].tolist() == [0, 0.5, -0.5, 1]


def test_environment_that_does_not_fit_is_not_used(tmp_path: pathlib.Path) -> None:
    (tmp_path / "plates.env").write_text(PLANAR_ENV)
    (tmp_path / "old.map").write_text(LEGACY_061300_MAP)
    graph = roadmap.read(tmp_path / "old.map")
    assert graph.dof_count == 6
    assert graph.configs[1].tolist() == [0, 0, -8, 0.5, 0, 0.75]


def test_tree_with_comments_and_one_way_edges() -> None:
    graph = roadmap.loads(TREE_CFGMAP)
    assert graph.env_file == "Envs/tree.env"
    assert graph.ids.tolist() == [10, 11, 12]
    assert graph.configs.tolist() == [[0, 0], [1, 1], [2, 0.5]]
    assert graph.edges.tolist() == [[0, 1], [1, 2]]
    assert graph.edge_count == 2


def test_crlf_line_endings() -> None:
    assert roadmap.loads(MAZE_MAP.replace("\n", "\r\n")) == roadmap.loads(MAZE_MAP)


def test_legacy_041805_map() -> None:
    graph = roadmap.loads(LEGACY_041805_MAP, environment=planar_environment())
    assert graph.legacy == LegacyMapHeader(
        version="041805",
        sections={
            "PREAMBLE": [
                "../obprm -f maze -nodes BasicPRM 3 -lp straightline -cd cstk -dm euclidean"
            ],
            "LP": ["straightline", "rotate_at_s 0.5"],
            "CD": ["cstk"],
            "DM": ["euclidean 1 1"],
            "RNGSEED": ["1234567"],
        },
    )
    assert graph.env_file == "maze.env"
    assert graph.configs[:, 2].tolist() == [0, math.pi / 2, math.pi]
    assert graph.node_info is not None
    assert graph.node_info.tolist() == [[-1, -1, -1], [-1, 0, -1], [-1, -1, -1]]
    assert graph.planner_ids.tolist() == [0, 0, 1, 1]
    assert graph.weights.tolist() == [9, 9, 9.5, 9.5]


def test_legacy_written_back_in_its_variant() -> None:
    environment = planar_environment()
    graph = roadmap.loads(LEGACY_041805_MAP, environment=environment)
    text = roadmap.dumps(graph, environment, variant="legacy")
    lines = text.splitlines()
    assert lines[:4] == [
        "Roadmap Version Number 041805",
        "#####PREAMBLESTART#####",
        "../obprm -f maze -nodes BasicPRM 3 -lp straightline -cd cstk -dm euclidean",
        "#####PREAMBLESTOP#####",
    ]
    assert "#####RNGSEEDSTART#####" in lines
    assert lines[lines.index("#####GRAPHSTART#####") + 2] == (
        "0 -4.50000000000000000e+00 -4.50000000000000000e+00 0.00000000000000000e+00 "
        "-1 -1 -1 1 1 0 9.0"
    )
    again = roadmap.loads(text, environment=environment)
    assert again == graph
    assert again.legacy == graph.legacy
    assert roadmap.dumps(again, environment, variant="legacy") == text


def test_061300_has_no_rngseed() -> None:
    graph = roadmap.loads(LEGACY_061300_MAP)
    assert graph.legacy is not None
    assert graph.legacy.version == "061300"
    text = roadmap.dumps(graph, variant="legacy")
    assert "RNGSEED" not in text
    assert "#####CDSTART#####\n0\n#####CDSTOP#####" in text
    assert roadmap.loads(text) == graph


def test_legacy_to_current_and_back() -> None:
    environment = planar_environment()
    legacy = roadmap.loads(LEGACY_041805_MAP, environment=environment)
    current = roadmap.loads(roadmap.dumps(legacy, environment), environment=environment)
    assert current.legacy is None
    assert np.array_equal(current.configs, legacy.configs)
    assert current.planner_ids.tolist() == [-1] * 4
    maze = roadmap.loads(MAZE_MAP)
    text = roadmap.dumps(maze, variant="legacy")
    assert text.startswith("Roadmap Version Number 041805\n")
    back = roadmap.loads(text)
    assert np.array_equal(back.configs, maze.configs)
    assert back.edges.tolist() == maze.edges.tolist()
    assert len(back.intermediates) == 0


def test_current_writer_layout() -> None:
    graph = roadmap.loads(MAZE_MAP, environment=planar_environment())
    text = roadmap.dumps(graph, planar_environment())
    lines = text.splitlines()
    assert lines[:5] == [
        "#####ENVFILESTART#####",
        "maze.env",
        "#####ENVFILESTOP#####",
        "#####GRAPHSTART#####",
        "4 9 4",
    ]
    assert lines[5] == (
        "0    0 -4.50000000000000000e+00 -4.50000000000000000e+00 0.00000000000000000e+00 2 "
        "1 0 9.0 "
        "2 1    0 -4.50000000000000000e+00 0.00000000000000000e+00 2.50000000000000000e-01 9.5"
    )
    assert lines[-1] == "#####GRAPHSTOP#####"
    again = roadmap.loads(text, environment=planar_environment())
    assert again == graph
    assert roadmap.dumps(again, planar_environment()) == text


def test_writer_groups_edges_by_source() -> None:
    graph = Roadmap.from_arrays(
        ids=np.array([4, 2]),
        configs=np.array([[0.0], [1.0]]),
        edges=np.array([[1, 0], [0, 1], [1, 1]]),
    )
    again = roadmap.loads(roadmap.dumps(graph))
    assert again.edges.tolist() == [[0, 1], [1, 0], [1, 1]]
    assert again.env_file is None


def test_unknown_variant_is_refused() -> None:
    with pytest.raises(ValueError, match="unknown map variant"):
        roadmap.dumps(roadmap.loads(MAZE_MAP), variant="2012")  # type: ignore[arg-type]


def test_empty_graph() -> None:
    graph = roadmap.loads("#####GRAPHSTART#####\n0 0 0\n#####GRAPHSTOP#####\n")
    assert graph.node_count == 0
    assert graph.configs.shape == (0, 0)
    sized = roadmap.loads(
        "#####GRAPHSTART#####\n0 0 0\n#####GRAPHSTOP#####\n", environment=volumetric_environment()
    )
    assert sized.configs.shape == (0, 6)
    assert roadmap.loads(roadmap.dumps(sized)) == graph


def _swap(old: str, new: str, text: str = MAZE_MAP) -> str:
    assert old in text
    return text.replace(old, new, 1)


@pytest.mark.parametrize(
    ("text", "line", "column", "message"),
    [
        (
            _swap("2 1    0 -4.5 0 0.25 9.5\n1", "7 1    0 -4.5 0 0.25 9.5\n1"),
            6,
            31,
            "missing vertex",
        ),
        ("#####GRAPHSTART#####\n2 0 2\n5 0 1 0\n5 0 2 0\n#####GRAPHSTOP#####\n", 4, 1, "duplicate"),
        (
            "#####GRAPHSTART#####\n2 0 2\n5 0 1 0\n5.5 0 2 0\n#####GRAPHSTOP#####\n",
            4,
            1,
            "bad vertex id",
        ),
        (_swap("9.25  2 0 9", "9.25  2 0 nan"), 9, 72, "number out of range"),
        (_swap("9.25  2 0 9", "9.25  2 0 1e999"), 9, 72, "number out of range"),
        (_swap("9.25  2 0 9", "9.25  2 0 9x"), 9, 72, "bad number"),
        (_swap("#####GRAPHSTOP#####\n", ""), 9, None, "unterminated graph"),
        (_swap("#####GRAPHSTART#####\n", ""), 9, None, "no graph"),
        (_swap("4 9 4", "4000000000 9 4"), 5, 1, "vertex count too large"),
        (_swap("4 9 4", "4 -9 4"), 5, 3, "bad graph header"),
        (_swap("4 9 4", "3 9 4"), 9, 1, "unexpected data after the last vertex"),
        (_swap("4 9 4", "5 9 4"), 10, None, "graph ends early"),
        (_swap("3    0 4.5 4.5 1", "3    1 4.5 4.5 1"), 9, 6, "vertex of another robot"),
        (_swap("0 -4.5 -4.5 0  2  1", "0 -4.5 -4.5 0  2.5  1"), 6, 21, "bad count"),
        (
            _swap("2 1    0 -4.5 0 0.25 9.5\n1", "2 1    2 -4.5 0 0.25 9.5\n1"),
            6,
            38,
            "bad robot index",
        ),
        (_swap("4 9 4\n0", "4 9 4 0"), 5, 7, "header must be alone"),
        (_swap("2\nstraightline", "3\nstraightline", LEGACY_041805_MAP), 9, None, "bad LP section"),
        (_swap("-1 0 -1", "-1 0.5 -1", LEGACY_041805_MAP), 27, 20, "bad InfoCfg field"),
        (_swap("0 0 9 2 1 9.5", "0 0.5 9 2 1 9.5", LEGACY_041805_MAP), 27, 29, "bad local planner"),
        (_swap("#####DMSTOP#####\n", "", LEGACY_041805_MAP), 17, None, "unterminated DM section"),
        ("#####GRAPHSTART#####\n1 0 1\n0 0.5 0.25 x\n#####GRAPHSTOP#####\n", 3, 12, "bad number"),
        ("#####GRAPHSTART#####\n1 0 1\n0.5 1.5\n#####GRAPHSTOP#####\n", 3, 1, "cannot tell"),
        ("#####GRAPHSTART#####\n1 0\n#####GRAPHSTOP#####\n", 3, None, "missing graph header"),
    ],
)
def test_errors_say_where(text: str, line: int, column: int | None, message: str) -> None:
    with pytest.raises(FormatError, match=message) as error:
        roadmap.loads(text, file="m.map")
    assert (error.value.file, error.value.line, error.value.column) == ("m.map", line, column)


def test_error_with_the_environment_points_at_the_bad_vertex() -> None:
    text = _swap("1    0 4.5 -4.5 0.5  2", "1    0 4.5 -4.5  2")
    with pytest.raises(FormatError) as error:
        roadmap.loads(text, environment=planar_environment())
    assert error.value.line == 7
    with pytest.raises(FormatError, match="no such robot"):
        roadmap.loads(MAZE_MAP.replace("\n0    0", "\n0    3"), environment=planar_environment())


def test_huge_counts_do_not_allocate() -> None:
    for header in ("99999999999999999999 0 0", "1e308 0 0", "2000000 0 0", "2 1e300 0"):
        text = f"#####GRAPHSTART#####\n{header}\n0 0 0.5 0\n1 0 0.5 0\n#####GRAPHSTOP#####\n"
        with pytest.raises(
            FormatError, match=r"vertex count too large|bad graph header|out of range"
        ):
            roadmap.loads(text)
    text = "#####GRAPHSTART#####\n1 1 1\n0 0 0.5 1e15 0 0 1\n#####GRAPHSTOP#####\n"
    with pytest.raises(FormatError, match="count too large"):
        roadmap.loads(text, environment=chain_environment(1))


def test_unicode_whitespace_takes_the_careful_path() -> None:
    assert roadmap.loads(MAZE_MAP.replace("9.25  2", "9.25\u00a02")) == roadmap.loads(MAZE_MAP)


VALUES = st.floats(-100, 100, allow_nan=False, allow_infinity=False)


@st.composite
def roadmaps(draw: st.DrawFn, legacy: bool = False) -> Roadmap:
    dofs = draw(st.integers(1, 4))
    nodes = draw(st.integers(0, 10))
    ids = np.array(
        draw(st.lists(st.integers(0, 10**6), min_size=nodes, max_size=nodes, unique=True))
    )
    configs = np.array(
        draw(
            st.lists(st.lists(VALUES, min_size=dofs, max_size=dofs), min_size=nodes, max_size=nodes)
        )
    )
    pairs = st.tuples(st.integers(0, max(nodes - 1, 0)), st.integers(0, max(nodes - 1, 0)))
    edges = sorted(draw(st.lists(pairs, max_size=3 * nodes)), key=lambda e: e[0])
    counts = [0 if legacy else draw(st.integers(0, 2)) for _ in edges]
    inner = draw(
        st.lists(
            st.lists(VALUES, min_size=dofs, max_size=dofs),
            min_size=sum(counts),
            max_size=sum(counts),
        )
    )
    extra: dict[str, object] = {
        "intermediate_offsets": np.concatenate([[0], np.cumsum(counts)]).astype(np.int64),
        "intermediates": np.array(inner).reshape(-1, dofs),
        "env_file": draw(st.none() | st.sampled_from(["a.env", "Envs/2D/b.env"])),
    }
    if legacy:
        extra["node_info"] = np.array(
            draw(
                st.lists(
                    st.lists(st.integers(-1, 5), min_size=3, max_size=3),
                    min_size=nodes,
                    max_size=nodes,
                )
            )
        ).reshape(nodes, 3)
        extra["planner_ids"] = np.array(
            draw(st.lists(st.integers(-1, 3), min_size=len(edges), max_size=len(edges))),
            dtype=np.int64,
        )
    fields: dict[str, object] = {
        "ids": ids,
        "configs": configs.reshape(nodes, dofs),
        "edges": np.array(edges, dtype=np.int64).reshape(-1, 2),
        "weights": np.array(draw(st.lists(VALUES, min_size=len(edges), max_size=len(edges)))),
        "planner_ids": np.full(len(edges), -1, dtype=np.int64),
        **extra,
    }
    return Roadmap.model_validate(fields)


def _settles(graph: Roadmap, variant: roadmap.MapVariant) -> None:
    environment = chain_environment(graph.dof_count)
    once = roadmap.loads(roadmap.dumps(graph, environment, variant), environment=environment)
    text = roadmap.dumps(once, environment, variant)
    again = roadmap.loads(text, environment=environment)
    assert again == once
    assert roadmap.dumps(again, environment, variant) == text
    assert np.allclose(once.configs, graph.configs, rtol=1e-15, atol=1e-12)
    assert once.edges.tolist() == graph.edges.tolist()
    assert np.array_equal(once.weights, graph.weights)


@given(roadmaps())
def test_current_round_trip(graph: Roadmap) -> None:
    _settles(graph, "current")


@given(roadmaps(legacy=True))
def test_legacy_round_trip(graph: Roadmap) -> None:
    _settles(graph, "legacy")
    environment = chain_environment(graph.dof_count)
    once = roadmap.loads(roadmap.dumps(graph, variant="legacy"), environment=environment)
    assert once.legacy == LegacyMapHeader(
        version="041805",
        sections={"PREAMBLE": [], "LP": [], "CD": [], "DM": [], "RNGSEED": []},
    )


def _structures(
    graph: Roadmap, environment: Environment, legacy: bool
) -> tuple[_Structure | None, _Structure]:
    text = roadmap.dumps(graph, environment, "legacy" if legacy else "current")
    body = text.split("#####GRAPHSTART#####\n")[1].split("#####GRAPHSTOP#####")[0]
    section = _Section(body, 1, None)
    values = section.numbers()
    layout = _Layout(graph.dof_count, not legacy, legacy)
    return _walk_simple(values, layout, graph.node_count), _walk(
        values, layout, graph.node_count, section
    )


@given(roadmaps(), st.booleans())
def test_fast_walk_agrees_with_the_careful_walk(graph: Roadmap, legacy: bool) -> None:
    fast, careful = _structures(graph, chain_environment(graph.dof_count), legacy)
    has_intermediates = not legacy and len(graph.intermediates) > 0
    assert (fast is None) == has_intermediates
    if fast is not None:
        for name in ("vertex_starts", "degrees", "edge_starts", "intermediate_counts"):
            assert getattr(fast, name).tolist() == getattr(careful, name).tolist()


def _naive(text: str) -> tuple[list[int], list[list[float]], list[tuple[int, int, float]]]:
    """A plain reader of current maps of a 3-DOF indexed robot without intermediates."""
    lines = (
        text.split("#####GRAPHSTART#####\n")[1]
        .split("#####GRAPHSTOP#####", maxsplit=1)[0]
        .splitlines()
    )
    ids, configs, edges = [], [], []
    for line in lines[1:]:
        words = line.split()
        ids.append(int(words[0]))
        configs.append([float(w) for w in words[2:5]])
        for k in range(int(words[5])):
            target, _, weight = words[6 + 3 * k : 9 + 3 * k]
            edges.append((int(words[0]), int(target), float(weight)))
    return ids, configs, edges


@settings(deadline=None, max_examples=5)
@given(st.integers(0, 2**32 - 1))
def test_generated_prm_against_a_naive_reader(seed: int) -> None:
    rng = np.random.default_rng(seed)
    nodes = 2000
    ids = rng.permutation(10 * nodes)[:nodes]
    pairs = rng.integers(0, nodes, (5000, 2))
    edges = np.concatenate([pairs, pairs[:, ::-1]])
    edges = edges[np.argsort(edges[:, 0], kind="stable")]
    graph = Roadmap.from_arrays(
        ids=ids,
        configs=np.column_stack([rng.uniform(-10, 10, (nodes, 2)), rng.uniform(-1, 1, nodes)]),
        edges=edges,
        weights=rng.uniform(0, 5, len(edges)),
    )
    text = roadmap.dumps(graph)
    read = roadmap.loads(text)
    naive_ids, naive_configs, naive_edges = _naive(text)
    assert read.ids.tolist() == naive_ids
    assert read.configs.tolist() == naive_configs
    assert [(int(read.ids[u]), int(read.ids[v])) for u, v in read.edges] == [
        (u, v) for u, v, _ in naive_edges
    ]
    assert read.weights.tolist() == [w for _, _, w in naive_edges]
    assert read == graph


def test_read_and_write_files(tmp_path: pathlib.Path) -> None:
    graph = roadmap.loads(MAZE_MAP)
    roadmap.write(graph, tmp_path / "out.cfgmap")
    assert roadmap.read(tmp_path / "out.cfgmap") == graph
    (tmp_path / "bad.map").write_text(MAZE_MAP.replace("9.5\n", "x\n", 1))
    with pytest.raises(FormatError) as error:
        roadmap.read(tmp_path / "bad.map")
    assert (error.value.file, error.value.line) == (str(tmp_path / "bad.map"), 6)
