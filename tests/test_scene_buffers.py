"""The binary buffers: exact bytes checked with struct, round trips, a reader written here
from the published layouts alone, decode errors and the roadmap's bytes per edge."""

from __future__ import annotations

import struct

import numpy as np
import pytest

from vizmo.demo.scenes import box_mesh
from vizmo.model import Mesh
from vizmo.scene import (
    BUFFER_LAYOUTS,
    BufferLayout,
    decode_mesh,
    decode_path_frames,
    decode_roadmap,
    decode_roadmap_configs,
    decode_with_layout,
    encode_mesh,
    encode_path_frames,
    encode_roadmap,
    encode_roadmap_configs,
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
    configs = RNG.normal(size=(6, 4))
    poses = RNG.normal(size=(3, 2, 7))
    return {
        "mesh": (encode_mesh(mesh), {"positions": mesh.vertices, "indices": mesh.faces}),
        "roadmap": (
            encode_roadmap(positions, edges, components),
            {"positions": positions, "edges": edges, "components": components},
        ),
        "roadmap_configs": (encode_roadmap_configs(configs), {"configs": configs}),
        "path_frames": (encode_path_frames(poses), {"poses": poses}),
    }


def read_by_description(layout: BufferLayout, data: bytes) -> dict[str, np.ndarray]:
    """A reader that knows only the layout's description (struct for the header)."""
    assert data[:4] == layout.magic.encode("ascii")
    values = struct.unpack_from(f"<{1 + len(layout.counts)}I", data, 4)
    assert values[0] == layout.version
    counts = dict(zip(layout.counts, values[1:], strict=True))
    offset = 4 + 4 * len(values)
    out = {}
    for section in layout.sections:
        shape = [int(s) if s.isdigit() else counts[s] for s in section.shape]
        size = int(np.prod(shape))
        code = "f" if section.dtype == "float32" else "I"
        flat = struct.unpack_from(f"<{size}{code}", data, offset)
        out[section.name] = np.array(flat).reshape(shape)
        offset += 4 * size
    assert offset == len(data)
    return out


def test_layouts_are_consistent() -> None:
    assert set(BUFFER_LAYOUTS) == {"mesh", "roadmap", "roadmap_configs", "path_frames"}
    magics = [layout.magic for layout in BUFFER_LAYOUTS.values()]
    assert sorted(magics) == ["VZMS", "VZPF", "VZRC", "VZRM"]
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
    for name, array in arrays.items():
        dtype = np.float32 if array.dtype.kind == "f" else np.uint32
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
    assert np.array_equal(
        decode_roadmap_configs(memoryview(data)), arrays["configs"].astype(np.float32)
    )
    data, arrays = samples["path_frames"]
    assert np.array_equal(decode_path_frames(data), arrays["poses"].astype(np.float32))


def test_empty_buffers_round_trip() -> None:
    positions, edges, components = decode_roadmap(
        encode_roadmap(np.zeros((0, 3)), np.zeros((0, 2), np.int64), np.zeros(0, np.int64))
    )
    assert positions.shape == (0, 3) and edges.shape == (0, 2) and components.shape == (0,)
    assert decode_path_frames(encode_path_frames(np.zeros((0, 4, 7)))).shape == (0, 4, 7)
    assert decode_roadmap_configs(encode_roadmap_configs(np.zeros((3, 0)))).shape == (3, 0)


def test_sections_stay_aligned() -> None:
    data, _ = encoded_samples()["roadmap"]
    arrays = decode_with_layout(BUFFER_LAYOUTS["roadmap"], data)
    base = np.frombuffer(data, np.uint8).ctypes.data
    assert all((a.ctypes.data - base) % 4 == 0 for a in arrays.values())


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
        encode_roadmap_configs(np.zeros(5))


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
