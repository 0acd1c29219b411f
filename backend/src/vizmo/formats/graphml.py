"""Roadmaps as GraphML: nodes with a ``cfg`` attribute, edges with a ``weight``.

Written: node ids ``n<VID>``, ``cfg`` as model values (radians) separated by spaces, edges
directed as in the roadmap, and the rest of the roadmap where it has any (``info`` for the
InfoCfg fields, ``lp`` for local-planner ids, ``intermediates`` for intermediate cfgs, graph
attributes ``robot``, ``dofs`` and ``env_file``), so a roadmap reads back equal.

Read: also OMPL's ``printGraphML`` roadmaps (``coords`` values separated by commas, vertex
ids ``n0``...). Node ids of the form ``n<int>`` or ``<int>`` give the VIDs; otherwise nodes
are numbered in file order. Edges of an undirected graph (or with ``directed="false"``)
become one edge each way, as PRM maps list them. Documents with a DOCTYPE are refused, so no
entity (external or internal) is ever expanded.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass
from typing import Any
from xml.sax.saxutils import escape

import numpy as np

from vizmo.errors import FormatError
from vizmo.formats.textio import decode, read_text, write_text_atomic
from vizmo.formats.tokens import is_number
from vizmo.formats.xmltext import local_name, parse_xml
from vizmo.model import Roadmap
from vizmo.model.arrays import FloatArray

NAMESPACE = "http://graphml.graphdrawing.org/xmlns"
_NODE_ID = re.compile(r"n?(\d{1,15})")
_CFG_NAMES = ("cfg", "coords")


@dataclass
class _Reader:
    file: str | None

    def error(self, element: Any, message: str, expected: str, found: str) -> FormatError:
        return FormatError(
            message, file=self.file, line=element.sourceline, expected=expected, found=found
        )

    def values(self, element: Any, text: str, what: str) -> list[float]:
        result: list[float] = []
        for word in text.replace(",", " ").split():
            if not is_number(word) or not np.isfinite(float(word)):
                raise self.error(element, "bad number", f"{what}: finite decimal numbers", word)
            result.append(float(word))
        return result

    def integer(self, element: Any, text: str, what: str) -> int:
        words = text.split()
        if len(words) != 1 or not re.fullmatch(r"[+-]?\d{1,15}", words[0]):
            raise self.error(element, "bad integer", what, text)
        return int(words[0])


def _data(element: Any, keys: dict[str, str]) -> dict[str, tuple[Any, str]]:
    """The ``<data>`` children by attribute name: name -> (element, text)."""
    found: dict[str, tuple[Any, str]] = {}
    for child in element:
        if local_name(child) == "data":
            name = keys.get(child.get("key", ""), child.get("key", ""))
            found[name] = (child, "".join(child.itertext()))
    return found


def _root(data: bytes | str, file: str | None) -> Any:
    text = data if isinstance(data, str) else decode(data, file)
    root = parse_xml(text, file)
    if local_name(root) != "graphml":
        raise FormatError(
            "not GraphML",
            file=file,
            line=root.sourceline,
            expected="<graphml>",
            found=local_name(root),
        )
    return root


def loads(data: bytes | str, file: str | None = None) -> Roadmap:
    reader = _Reader(file)
    root = _root(data, file)
    keys = {
        k.get("id", ""): k.get("attr.name", k.get("id", "")) for k in root if local_name(k) == "key"
    }
    graph = next((g for g in root if local_name(g) == "graph"), None)
    if graph is None:
        raise reader.error(root, "no graph", "<graph>", "end of document")
    undirected = graph.get("edgedefault", "directed") == "undirected"
    attributes = _data(graph, keys)
    nodes = [e for e in graph if local_name(e) == "node"]
    names = [n.get("id") for n in nodes]
    row_of: dict[str, int] = {}
    for row, (node, name) in enumerate(zip(nodes, names, strict=True)):
        if name is None:
            raise reader.error(node, "node without id", 'an id="..." attribute', "none")
        if name in row_of:
            raise reader.error(node, "duplicate node id", "an id no other node has", name)
        row_of[name] = row
    matches = [_NODE_ID.fullmatch(n or "") for n in names]
    ids = [int(m.group(1)) if m else -1 for m in matches]
    if not all(matches) or len(set(ids)) != len(ids):
        ids = list(range(len(nodes)))
    configs, info = _nodes(reader, nodes, keys)
    if not nodes and "dofs" in attributes:
        element, text = attributes["dofs"]
        configs = np.zeros((0, max(reader.integer(element, text, "a DOF count"), 0)))
    edges, weights, planners, counts, inner = _edges(
        reader, graph, keys, row_of, undirected=undirected, width=configs.shape[1]
    )
    robot = 0
    if "robot" in attributes:
        element, text = attributes["robot"]
        robot = reader.integer(element, text, "a robot index")
        if robot < 0:
            raise reader.error(element, "bad robot index", "a non-negative integer", text)
    env_file = attributes["env_file"][1].strip() if "env_file" in attributes else None
    offsets = np.zeros(len(counts) + 1, dtype=np.int64)
    np.cumsum(counts, out=offsets[1:])
    return Roadmap(
        robot=robot,
        ids=np.array(ids, dtype=np.int64),
        configs=configs,
        edges=edges,
        weights=weights,
        planner_ids=planners,
        intermediate_offsets=offsets,
        intermediates=inner,
        node_info=info,
        env_file=env_file or None,
    )


def _nodes(
    reader: _Reader, nodes: list[Any], keys: dict[str, str]
) -> tuple[FloatArray, np.ndarray | None]:
    rows: list[list[float]] = []
    infos: list[list[float]] = []
    for node in nodes:
        data = _data(node, keys)
        name = next((n for n in _CFG_NAMES if n in data), None)
        row = [] if name is None else reader.values(data[name][0], data[name][1], "a cfg")
        if rows and len(row) != len(rows[0]):
            raise reader.error(node, "wrong cfg width", f"{len(rows[0])} values", str(len(row)))
        rows.append(row)
        if "info" in data:
            values = reader.values(data["info"][0], data["info"][1], "three InfoCfg integers")
            if len(values) != 3 or any(v != int(v) for v in values):
                raise reader.error(node, "bad info", "three integers", data["info"][1])
            infos.append(values)
        elif infos:
            raise reader.error(node, "missing info", "an info attribute on every node", "none")
    if infos and len(infos) != len(nodes):
        raise reader.error(nodes[0], "missing info", "an info attribute on every node", "none")
    width = len(rows[0]) if rows else 0
    configs = np.array(rows, dtype=np.float64).reshape(len(rows), width)
    return configs, np.array(infos, dtype=np.int64) if infos else None


def _edges(
    reader: _Reader,
    graph: Any,
    keys: dict[str, str],
    row_of: dict[str, int],
    *,
    undirected: bool,
    width: int,
) -> tuple[np.ndarray, FloatArray, np.ndarray, np.ndarray, FloatArray]:
    pairs: list[tuple[int, int]] = []
    weights: list[float] = []
    planners: list[int] = []
    counts: list[int] = []
    inner: list[float] = []
    for edge in (e for e in graph if local_name(e) == "edge"):
        ends = []
        for end in ("source", "target"):
            name = edge.get(end)
            if name not in row_of:
                raise reader.error(edge, f"edge {end} is not a node", "a node id", str(name))
            ends.append(row_of[name])
        data = _data(edge, keys)
        weight = 1.0
        if "weight" in data:
            values = reader.values(data["weight"][0], data["weight"][1], "one weight")
            if len(values) != 1:
                raise reader.error(edge, "bad weight", "one number", data["weight"][1])
            weight = values[0]
        planner = -1
        if "lp" in data:
            planner = reader.integer(data["lp"][0], data["lp"][1], "a local planner index")
        values = []
        if "intermediates" in data:
            element, text = data["intermediates"]
            values = reader.values(element, text, "intermediate cfgs")
            if width == 0 or len(values) % width:
                raise reader.error(element, "bad intermediates", f"cfgs of {width} values", text)
        directions = [(ends[0], ends[1])]
        if (undirected or edge.get("directed") == "false") and ends[0] != ends[1]:
            directions.append((ends[1], ends[0]))
        for pair in directions:
            pairs.append(pair)
            weights.append(weight)
            planners.append(planner)
            counts.append(len(values) // width if width else 0)
            inner += values
    return (
        np.array(pairs, dtype=np.int64).reshape(-1, 2),
        np.array(weights, dtype=np.float64),
        np.array(planners, dtype=np.int64),
        np.array(counts, dtype=np.int64),
        np.array(inner, dtype=np.float64).reshape(sum(counts), width),
    )


def read(path: str | os.PathLike[str]) -> Roadmap:
    name = os.fspath(path)
    try:
        return loads(read_text(name), file=name)
    except FormatError as error:
        raise error.located(name) from None


def _numbers(values: np.ndarray) -> str:
    return " ".join(repr(v) for v in np.asarray(values, dtype=np.float64).ravel().tolist())


def dumps(roadmap: Roadmap) -> str:
    planners = bool((roadmap.planner_ids != -1).any())
    has_inner = len(roadmap.intermediates) > 0
    keys = [("cfg", "node", "string")]
    keys += [("info", "node", "string")] if roadmap.node_info is not None else []
    keys += [("weight", "edge", "double")]
    keys += [("lp", "edge", "int")] if planners else []
    keys += [("intermediates", "edge", "string")] if has_inner else []
    keys += [("robot", "graph", "int"), ("dofs", "graph", "int")]
    keys += [("env_file", "graph", "string")] if roadmap.env_file is not None else []
    lines = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f'<graphml xmlns="{NAMESPACE}">',
        *(f'  <key id="{k}" for="{f}" attr.name="{k}" attr.type="{t}"/>' for k, f, t in keys),
        '  <graph id="roadmap" edgedefault="directed">',
        f'    <data key="robot">{roadmap.robot}</data>',
        f'    <data key="dofs">{roadmap.dof_count}</data>',
    ]
    if roadmap.env_file is not None:
        lines.append(f'    <data key="env_file">{escape(roadmap.env_file)}</data>')
    ids = roadmap.ids.tolist()
    info = roadmap.node_info.tolist() if roadmap.node_info is not None else None
    for row, (vid, cfg) in enumerate(zip(ids, roadmap.configs, strict=True)):
        extra = f'<data key="info">{" ".join(map(str, info[row]))}</data>' if info else ""
        lines.append(f'    <node id="n{vid}"><data key="cfg">{_numbers(cfg)}</data>{extra}</node>')
    offsets = roadmap.intermediate_offsets.tolist()
    for e, ((u, v), weight) in enumerate(
        zip(roadmap.edges.tolist(), roadmap.weights.tolist(), strict=True)
    ):
        data = [f'<data key="weight">{weight!r}</data>']
        if planners:
            data.append(f'<data key="lp">{roadmap.planner_ids[e]}</data>')
        if offsets[e + 1] > offsets[e]:
            text = _numbers(roadmap.intermediates[offsets[e] : offsets[e + 1]])
            data.append(f'<data key="intermediates">{text}</data>')
        lines.append(
            f'    <edge source="n{ids[u]}" target="n{ids[v]}">' + "".join(data) + "</edge>"
        )
    lines += ["  </graph>", "</graphml>"]
    return "".join(line + "\n" for line in lines)


def write(roadmap: Roadmap, path: str | os.PathLike[str]) -> None:
    write_text_atomic(path, dumps(roadmap))
