"""GraphML roadmaps: OMPL's output, full round trips of our own, hostile XML refused."""

from __future__ import annotations

import pathlib

import numpy as np
import pytest
from hypothesis import given

from tests.samples_cfg import LEGACY_041805_MAP, MAZE_MAP, ROADMAP_GRAPHML
from tests.test_formats_roadmap import roadmaps
from vizmo.errors import FormatError
from vizmo.formats import graphml, roadmap
from vizmo.model import Roadmap


def test_ompl_roadmap_is_undirected() -> None:
    graph = graphml.loads(ROADMAP_GRAPHML)
    assert graph.ids.tolist() == [0, 1, 2]
    assert graph.configs.tolist() == [[0, 0, 0], [1, 0.5, 0.785], [2, 1, 1.57]]
    assert graph.edges.tolist() == [[0, 1], [1, 0], [1, 2], [2, 1]]
    assert graph.weights.tolist() == [1.118] * 4
    assert graph.edge_count == 2


def test_directed_edges_and_other_node_names() -> None:
    text = """<graphml><graph edgedefault="directed">
      <node id="a"/><node id="b"/>
      <edge source="a" target="b"/><edge source="b" target="a" directed="false"/>
    </graph></graphml>"""
    graph = graphml.loads(text)
    assert graph.ids.tolist() == [0, 1]
    assert graph.configs.shape == (2, 0)
    assert graph.edges.tolist() == [[0, 1], [1, 0], [0, 1]]
    assert graph.weights.tolist() == [1, 1, 1]


@pytest.mark.parametrize("source", [MAZE_MAP, LEGACY_041805_MAP])
def test_pmpl_roadmaps_round_trip(source: str) -> None:
    graph = roadmap.loads(source)
    text = graphml.dumps(graph)
    again = graphml.loads(text)
    assert again == graph
    assert graphml.dumps(again) == text
    assert graphml.loads(text.encode("utf-8")) == graph


@given(roadmaps())
def test_generated_roadmaps_round_trip(graph: Roadmap) -> None:
    text = graphml.dumps(graph)
    again = graphml.loads(text)
    assert again == graph
    assert graphml.dumps(again) == text


def test_env_file_is_escaped() -> None:
    graph = roadmap.loads(MAZE_MAP)
    graph.env_file = "a<b>&c.env"
    assert graphml.loads(graphml.dumps(graph)).env_file == "a<b>&c.env"


@pytest.mark.parametrize(
    ("text", "message", "line"),
    [
        (
            '<?xml version="1.0"?>\n<!DOCTYPE g [<!ENTITY x SYSTEM "file:///etc/passwd">]>'
            "<graphml>&x;</graphml>",
            "DTDs and entities are not allowed",
            2,
        ),
        (
            '<!DOCTYPE l [<!ENTITY a "aaaaaaaaaa"><!ENTITY b "&a;&a;&a;&a;&a;&a;">]>'
            "<graphml>&b;</graphml>",
            "DTDs and entities are not allowed",
            1,
        ),
        ('<graphml><graph>\n<node id="a">\n</graph>', "bad XML", 3),
        ("<graph/>", "not GraphML", 1),
        ("<graphml/>", "no graph", 1),
        ("<graphml><graph>\n<node/></graph></graphml>", "node without id", 2),
        (
            '<graphml><graph><node id="n1"/>\n<node id="n1"/></graph></graphml>',
            "duplicate node id",
            2,
        ),
        (ROADMAP_GRAPHML.replace('target="n2"', 'target="n9"'), "edge target is not a node", 10),
        (ROADMAP_GRAPHML.replace("1,0.5,0.785", "1,0.5,nan"), "bad number", 7),
        (ROADMAP_GRAPHML.replace("1,0.5,0.785", "1,0.5"), "wrong cfg width", 7),
        (ROADMAP_GRAPHML.replace(">1.118<", ">1 2<", 1), "bad weight", 9),
        ("\x00", "bad XML", 1),
    ],
)
def test_errors(text: str, message: str, line: int | None) -> None:
    with pytest.raises(FormatError, match=message) as error:
        graphml.loads(text, file="g.graphml")
    assert error.value.file == "g.graphml"
    assert error.value.line == line


def test_read_and_write_files(tmp_path: pathlib.Path) -> None:
    graph = roadmap.loads(MAZE_MAP)
    graphml.write(graph, tmp_path / "maze.graphml")
    assert graphml.read(tmp_path / "maze.graphml") == graph
    (tmp_path / "bad.graphml").write_bytes(b"<graphml><graph><node/></graph></graphml>")
    with pytest.raises(FormatError) as error:
        graphml.read(tmp_path / "bad.graphml")
    assert error.value.file == str(tmp_path / "bad.graphml")
    with pytest.raises(FormatError, match="no such file"):
        graphml.read(tmp_path / "missing.graphml")


def test_intermediates_survive() -> None:
    graph = graphml.loads(graphml.dumps(roadmap.loads(MAZE_MAP)))
    assert np.array_equal(graph.edge_intermediates(3), [[4.5, -1.5, 0.5], [4.5, 1.5, 0.75]])
