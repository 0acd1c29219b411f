"""The binary buffers: exact bytes checked with struct, round trips, a reader written here
from the published layouts alone, decode errors, the roadmap's bytes per edge, and the
roadmap validity buffer of a roadmap with an invalid node and an edge through an obstacle."""

from __future__ import annotations

import struct

import numpy as np
import pytest

from vizmo.collision import CollisionWorld, check_edges
from vizmo.demo.scenes import box_mesh, narrow
from vizmo.model import Mesh, Roadmap
from vizmo.scene import (
    BUFFER_LAYOUTS,
    BufferLayout,
    BufferSection,
    decode_mesh,
    decode_path_frames,
    decode_roadmap,
    decode_roadmap_configs,
    decode_roadmap_intermediates,
    decode_roadmap_validity,
    decode_with_layout,
    encode_mesh,
    encode_path_frames,
    encode_roadmap,
    encode_roadmap_configs,
    encode_roadmap_intermediates,
    encode_roadmap_validity,
    encode_with_layout,
    roadmap_buffer,
    roadmap_validity,
    roadmap_validity_buffer,
)

RNG = np.random.default_rng(7)


def sample_roadmap(n: int, e: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    positions = RNG.normal(size=(n, 3))
    edges = RNG.integers(0, n, size=(e, 2))
    components = RNG.integers(0, 5, size=n)
    return positions, edges, components


def encoded_samples() -> dict[str, tuple[bytes, dict[str, np.ndarray]]]:
    """Per kind: a buffer and the arrays that went into it."""
    mesh = box_mesh(1.0, 2.0, 3.0)
    positions, edges, components = sample_roadmap(6, 9)
    configs, node_ids = RNG.normal(size=(6, 4)), RNG.permutation(6) * 10
    poses = RNG.normal(size=(3, 2, 7))
    node_valid, edge_valid = RNG.integers(0, 2, size=6), RNG.integers(0, 2, size=9)
    points, segments, segment_edges = RNG.normal(size=(4, 3)), edges[:5] + 4, edges[:5, 0]
    return {
        "mesh": (encode_mesh(mesh), {"positions": mesh.vertices, "indices": mesh.faces}),
        "roadmap": (
            encode_roadmap(positions, edges, components),
            {"positions": positions, "edges": edges, "components": components},
        ),
        "roadmap_configs": (
            encode_roadmap_configs(configs, node_ids),
            {"configs": configs, "ids": node_ids},
        ),
        "path_frames": (encode_path_frames(poses), {"poses": poses}),
        "roadmap_validity": (
            encode_roadmap_validity(node_valid, edge_valid),
            {"node_valid": node_valid, "edge_valid": edge_valid},
        ),
        "roadmap_intermediates": (
            encode_roadmap_intermediates(points, segments, segment_edges, nodes=6),
            {"positions": points, "segments": segments, "edges": segment_edges},
        ),
    }


def read_by_description(layout: BufferLayout, data: bytes) -> dict[str, np.ndarray]:
    """A reader that knows only the layout's description (struct for the header)."""
    assert data[:4] == layout.magic.encode("ascii")
    values = struct.unpack_from(f"<{1 + len(layout.counts)}I", data, 4)
    assert values[0] == layout.version
    counts = dict(zip(layout.counts, values[1:], strict=True))
    offset = 4 + 4 * len(values)
    out = {}
    codes = {"float32": "f", "uint32": "I", "uint8": "B"}
    for section in layout.sections:
        shape = [int(s) if s.isdigit() else counts[s] for s in section.shape]
        size = int(np.prod(shape))
        code = codes[section.dtype]
        flat = struct.unpack_from(f"<{size}{code}", data, offset)
        out[section.name] = np.array(flat).reshape(shape)
        offset += struct.calcsize(f"<{size}{code}")
    assert offset == len(data)
    return out


def test_layouts_are_consistent() -> None:
    assert set(BUFFER_LAYOUTS) == {
        "mesh",
        "roadmap",
        "roadmap_configs",
        "path_frames",
        "roadmap_validity",
        "roadmap_intermediates",
    }
    magics = [layout.magic for layout in BUFFER_LAYOUTS.values()]
    assert sorted(magics) == ["VZMS", "VZPF", "VZRC", "VZRI", "VZRM", "VZRV"]
    for kind, layout in BUFFER_LAYOUTS.items():
        assert layout.kind == kind
        assert layout.version == 1
        assert len(layout.magic.encode("ascii")) == 4
        used = {s for section in layout.sections for s in section.shape if not s.isdigit()}
        assert used == set(layout.counts)
        assert BufferLayout.model_validate_json(layout.model_dump_json()) == layout


def test_mesh_bytes_exactly() -> None:
    mesh = Mesh(
        vertices=np.array([[0, 0, 0], [1, 0, 0], [0, 1.5, 0], [0, 0, -2]]),
        faces=np.array([[0, 1, 2], [0, 2, 3]]),
    )
    data = encode_mesh(mesh)
    expected = b"VZMS" + struct.pack("<3I", 1, 4, 2)
    expected += struct.pack("<12f", 0, 0, 0, 1, 0, 0, 0, 1.5, 0, 0, 0, -2)
    expected += struct.pack("<6I", 0, 1, 2, 0, 2, 3)
    assert data == expected


def test_roadmap_bytes_exactly() -> None:
    data = encode_roadmap([[1, 2, 3], [4, 5, 6]], [[0, 1]], [0, 0])
    expected = b"VZRM" + struct.pack("<3I", 1, 2, 1) + struct.pack("<6f", 1, 2, 3, 4, 5, 6)
    expected += struct.pack("<2I", 0, 1) + struct.pack("<2I", 0, 0)
    assert data == expected


@pytest.mark.parametrize("kind", list(BUFFER_LAYOUTS))
def test_layout_description_matches_encoder(kind: str) -> None:
    data, arrays = encoded_samples()[kind]
    layout = BUFFER_LAYOUTS[kind]
    described = read_by_description(layout, data)
    generic = decode_with_layout(layout, data)
    assert list(described) == list(generic) == [s.name for s in layout.sections]
    dtypes = {s.name: np.dtype(s.dtype) for s in layout.sections}
    for name, array in arrays.items():
        dtype = dtypes[name]
        assert np.array_equal(described[name], array.astype(dtype))
        assert np.array_equal(generic[name], array.astype(dtype))
        assert generic[name].dtype == dtype


def test_typed_round_trips() -> None:
    samples = encoded_samples()
    data, arrays = samples["mesh"]
    positions, indices = decode_mesh(data)
    assert np.array_equal(positions, arrays["positions"].astype(np.float32))
    assert np.array_equal(indices, arrays["indices"])
    data, arrays = samples["roadmap"]
    points, edges, components = decode_roadmap(bytearray(data))
    assert np.array_equal(points, arrays["positions"].astype(np.float32))
    assert np.array_equal(edges, arrays["edges"])
    assert np.array_equal(components, arrays["components"])
    data, arrays = samples["roadmap_configs"]
    configs, ids = decode_roadmap_configs(memoryview(data))
    assert np.array_equal(configs, arrays["configs"].astype(np.float32))
    assert np.array_equal(ids, arrays["ids"])
    data, arrays = samples["path_frames"]
    assert np.array_equal(decode_path_frames(data), arrays["poses"].astype(np.float32))
    data, arrays = samples["roadmap_validity"]
    node_valid, edge_valid = decode_roadmap_validity(data)
    assert node_valid.dtype == edge_valid.dtype == np.bool_
    assert np.array_equal(node_valid, arrays["node_valid"] == 1)
    assert np.array_equal(edge_valid, arrays["edge_valid"] == 1)
    data, arrays = samples["roadmap_intermediates"]
    points, segments, segment_edges = decode_roadmap_intermediates(data)
    assert np.array_equal(points, arrays["positions"].astype(np.float32))
    assert np.array_equal(segments, arrays["segments"])
    assert np.array_equal(segment_edges, arrays["edges"])


def test_empty_buffers_round_trip() -> None:
    positions, edges, components = decode_roadmap(
        encode_roadmap(np.zeros((0, 3)), np.zeros((0, 2), np.int64), np.zeros(0, np.int64))
    )
    assert positions.shape == (0, 3) and edges.shape == (0, 2) and components.shape == (0,)
    assert decode_path_frames(encode_path_frames(np.zeros((0, 4, 7)))).shape == (0, 4, 7)
    configs, ids = decode_roadmap_configs(encode_roadmap_configs(np.zeros((3, 0)), [0, 1, 2]))
    assert configs.shape == (3, 0) and ids.tolist() == [0, 1, 2]
    node_valid, edge_valid = decode_roadmap_validity(encode_roadmap_validity([], []))
    assert node_valid.shape == edge_valid.shape == (0,)
    empty = encode_roadmap_intermediates(
        np.zeros((0, 3)), np.zeros((0, 2), np.int64), np.zeros(0, np.int64), nodes=3
    )
    assert [a.shape for a in decode_roadmap_intermediates(empty)] == [(0, 3), (0, 2), (0,)]


@pytest.mark.parametrize("kind", list(BUFFER_LAYOUTS))
def test_sections_stay_aligned(kind: str) -> None:
    data, _ = encoded_samples()[kind]
    arrays = decode_with_layout(BUFFER_LAYOUTS[kind], data)
    base = np.frombuffer(data, np.uint8).ctypes.data
    assert all((a.ctypes.data - base) % a.itemsize == 0 for a in arrays.values())


def test_larger_elements_must_come_first() -> None:
    small = BufferSection(name="flags", dtype="uint8", shape=["N"])
    large = BufferSection(name="values", dtype="float32", shape=["N"])
    fields = {"kind": "k", "magic": "VZKK", "version": 1, "counts": ["N"], "description": "d"}
    assert BufferLayout(**fields, sections=[large, small]).sections == [large, small]
    with pytest.raises(ValueError, match=r"values \(float32\) follows smaller elements"):
        BufferLayout(**fields, sections=[small, large])


def test_roadmap_intermediates_bytes_exactly() -> None:
    data = encode_roadmap_intermediates([[1, 2, 3]], [[0, 2], [2, 1]], [4, 4], nodes=2)
    expected = b"VZRI" + struct.pack("<3I", 1, 1, 2) + struct.pack("<3f", 1, 2, 3)
    expected += struct.pack("<4I", 0, 2, 2, 1) + struct.pack("<2I", 4, 4)
    assert data == expected


def test_roadmap_validity_bytes_exactly() -> None:
    data = encode_roadmap_validity([True, False, True], [False, True])
    assert data == b"VZRV" + struct.pack("<3I", 1, 3, 2) + bytes([1, 0, 1, 0, 1])
    assert len(encode_roadmap_validity(np.ones(5), np.ones(7))) == 16 + 5 + 7


@pytest.mark.parametrize("kind", list(BUFFER_LAYOUTS))
def test_decode_errors(kind: str) -> None:
    data, _ = encoded_samples()[kind]
    layout = BUFFER_LAYOUTS[kind]
    with pytest.raises(ValueError, match="magic"):
        decode_with_layout(layout, b"ZZZZ" + data[4:])
    with pytest.raises(ValueError, match="version 2"):
        decode_with_layout(layout, data[:4] + struct.pack("<I", 2) + data[8:])
    with pytest.raises(ValueError, match="truncated"):
        decode_with_layout(layout, data[:-4])
    with pytest.raises(ValueError, match="truncated"):
        decode_with_layout(layout, data[:6])
    with pytest.raises(ValueError, match="truncated"):
        decode_with_layout(layout, b"")
    with pytest.raises(ValueError, match="trailing"):
        decode_with_layout(layout, data + b"\0\0\0\0")
    other = next(k for k in BUFFER_LAYOUTS if k != kind)
    with pytest.raises(ValueError, match=f"not a {other} buffer"):
        decode_with_layout(BUFFER_LAYOUTS[other], data)


def test_typed_decoders_check_the_kind() -> None:
    samples = encoded_samples()
    with pytest.raises(ValueError, match="not a mesh buffer"):
        decode_mesh(samples["roadmap"][0])
    with pytest.raises(ValueError, match="not a roadmap buffer"):
        decode_roadmap(samples["mesh"][0])
    with pytest.raises(ValueError, match="not a roadmap_configs buffer"):
        decode_roadmap_configs(samples["path_frames"][0])
    with pytest.raises(ValueError, match="not a path_frames buffer"):
        decode_path_frames(samples["roadmap_configs"][0])
    with pytest.raises(ValueError, match="not a roadmap_validity buffer"):
        decode_roadmap_validity(samples["roadmap"][0])
    with pytest.raises(ValueError, match="not a roadmap_intermediates buffer"):
        decode_roadmap_intermediates(samples["roadmap"][0])


def test_encode_errors() -> None:
    positions, edges, components = sample_roadmap(4, 3)
    with pytest.raises(ValueError, match="N = 4"):
        encode_roadmap(positions, edges, components[:3])
    with pytest.raises(ValueError, match=r"must be \(N, 3\)"):
        encode_roadmap(positions[:, :2], edges, components)
    with pytest.raises(ValueError, match=r"edges must be in \[0, 4\)"):
        encode_roadmap(positions, [[0, 4]], components)
    with pytest.raises(ValueError, match="components must fit in uint32"):
        encode_roadmap(positions, edges, [0, -1, 0, 0])
    with pytest.raises(ValueError, match="must hold integers"):
        encode_roadmap(positions, edges.astype(float), components)
    with pytest.raises(ValueError, match=r"indices must be in \[0, 3\)"):
        encode_mesh(Mesh(vertices=np.zeros((3, 3)), faces=np.array([[0, 1, 3]])))
    with pytest.raises(ValueError, match=r"\(T, B, 7\)"):
        encode_path_frames(np.zeros((2, 3, 6)))
    with pytest.raises(ValueError, match=r"\(N, D\)"):
        encode_roadmap_configs(np.zeros(5), np.arange(5))
    with pytest.raises(ValueError, match="must fit in uint32"):
        encode_roadmap_configs(np.zeros((1, 2)), [-1])
    with pytest.raises(ValueError, match=r"segments must be in \[0, 3\)"):
        encode_roadmap_intermediates([[0, 0, 0]], [[0, 3]], [0], nodes=2)
    with pytest.raises(ValueError, match="S = 1"):
        encode_roadmap_intermediates([[0, 0, 0]], [[0, 2]], [0, 0], nodes=2)
    layout = BUFFER_LAYOUTS["roadmap_validity"]
    with pytest.raises(ValueError, match="node_valid must fit in uint8"):
        encode_with_layout(layout, {"node_valid": [0, 256], "edge_valid": [1]})
    with pytest.raises(ValueError, match="edge_valid must hold integers"):
        encode_with_layout(layout, {"node_valid": [1], "edge_valid": [0.5]})


def test_roadmap_length_formula() -> None:
    for n, e in [(0, 0), (10, 0), (50, 400)]:
        data = encode_roadmap(*sample_roadmap(n, e))
        assert len(data) == 4 + 4 + 8 + 12 * n + 4 * n + 8 * e


def test_bytes_per_edge_of_a_large_roadmap() -> None:
    n, e = 100_000, 1_000_000
    positions, edges, components = sample_roadmap(n, e)
    data = encode_roadmap(positions, edges, components)
    per_edge = len(data) / e
    assert per_edge == pytest.approx(9.6, abs=1e-3)
    assert per_edge <= 16


NARROW_NODES = np.array(
    [
        [0.0, 0.0, 0.0, 0, 0, 0],  # 0: in the slot between the plates
        [0.0, 2.5, 0.0, 0, 0, 0],  # 1: above the upper plate
        [0.0, 0.75, 0.0, 0, 0, 0],  # 2: inside the upper plate
        [6.5, 2.5, 6.5, 0, 0, 0],  # 3: beside the plates
        [6.5, -2.5, 6.5, 0, 0, 0],  # 4: beside them, below
    ]
)
NARROW_EDGES = np.array([[1, 0], [0, 1], [2, 1], [4, 3], [1, 3]])
"""Given unsorted, one twice: the buffer's order is the roadmap buffer's, (0 1) (1 2) (1 3)
(3 4). (0 1) crosses the upper plate, (1 2) ends inside it, (1 3) and (3 4) pass beside."""


def test_roadmap_validity_marks_a_node_in_an_obstacle_and_an_edge_through_one() -> None:
    environment = narrow().environment
    world = CollisionWorld(environment)
    roadmap = Roadmap.from_arrays(np.arange(5), NARROW_NODES, NARROW_EDGES)
    nodes, edges = roadmap_validity(world, roadmap)
    assert nodes.tolist() == [True, True, False, True, True]
    _positions, pairs, _components = decode_roadmap(roadmap_buffer(environment, roadmap))
    assert pairs.tolist() == [[0, 1], [1, 2], [1, 3], [3, 4]]
    assert edges.tolist() == [False, False, True, True]
    direct = check_edges(
        world, {0: NARROW_NODES[pairs[:, 0]]}, {0: NARROW_NODES[pairs[:, 1]]}
    ).valid
    assert direct.tolist() == edges.tolist(), "the local planner agrees edge by edge"
    data = roadmap_validity_buffer(world, roadmap)
    decoded = decode_roadmap_validity(data)
    assert decoded[0].tolist() == nodes.tolist() and decoded[1].tolist() == edges.tolist()
    empty = Roadmap.from_arrays(np.zeros(0, int), np.zeros((0, 6)), np.zeros((0, 2), int))
    assert [a.shape for a in roadmap_validity(world, empty)] == [(0,), (0,)]
