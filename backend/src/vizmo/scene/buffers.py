"""Encoders and decoders of the binary buffers described in :mod:`vizmo.scene.layouts`.

The typed functions go through :func:`encode_with_layout` and :func:`decode_with_layout`, so
the bytes always follow the published layout (magic, version, counts, sections).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np
import numpy.typing as npt

from vizmo.model.geometry import Mesh
from vizmo.scene.layouts import BUFFER_LAYOUTS, ITEMSIZE, BufferLayout

Buffer = bytes | bytearray | memoryview

_DTYPES: dict[str, np.dtype[Any]] = {
    "float32": np.dtype("<f4"),
    "uint32": np.dtype("<u4"),
    "uint8": np.dtype("u1"),
}
_UINT32_MAX = 2**32 - 1

MESH = BUFFER_LAYOUTS["mesh"]
ROADMAP = BUFFER_LAYOUTS["roadmap"]
ROADMAP_CONFIGS = BUFFER_LAYOUTS["roadmap_configs"]
PATH_FRAMES = BUFFER_LAYOUTS["path_frames"]
ROADMAP_VALIDITY = BUFFER_LAYOUTS["roadmap_validity"]
ROADMAP_INTERMEDIATES = BUFFER_LAYOUTS["roadmap_intermediates"]


def _shape_text(shape: list[str]) -> str:
    return "(" + ", ".join(shape) + ")"


def encode_with_layout(layout: BufferLayout, arrays: Mapping[str, npt.ArrayLike]) -> bytes:
    """The buffer of ``arrays`` (one per section, by name): the counts are read off the array
    shapes, which must agree wherever a section names the same count."""
    names = [section.name for section in layout.sections]
    if sorted(arrays) != sorted(names):
        raise ValueError(f"a {layout.kind} buffer takes the arrays {names}, got {sorted(arrays)}")
    counts: dict[str, int] = {}
    parts: list[bytes] = []
    for section in layout.sections:
        array = np.asarray(arrays[section.name])
        expected = _shape_text(section.shape)
        if array.ndim != len(section.shape):
            raise ValueError(f"{layout.kind} {section.name} must be {expected}, got {array.shape}")
        for symbol, size in zip(section.shape, array.shape, strict=True):
            bound = int(symbol) if symbol.isdigit() else counts.setdefault(symbol, size)
            if bound != size:
                raise ValueError(
                    f"{layout.kind} {section.name} must be {expected} with {symbol} = {bound}, "
                    f"got {array.shape}"
                )
        dtype = _DTYPES[section.dtype]
        if dtype.kind == "u" and array.size:
            if array.dtype.kind not in "iub":
                raise ValueError(f"{layout.kind} {section.name} must hold integers")
            if array.min() < 0 or array.max() > np.iinfo(dtype).max:
                raise ValueError(f"{layout.kind} {section.name} must fit in {section.dtype}")
        parts.append(np.ascontiguousarray(array, dtype=dtype).tobytes())
    too_big = [name for name in layout.counts if counts[name] > _UINT32_MAX]
    if too_big:
        raise ValueError(f"{layout.kind} counts {too_big} do not fit in uint32")
    header = np.array([layout.version, *(counts[name] for name in layout.counts)], "<u4")
    return b"".join([layout.magic.encode("ascii"), header.tobytes(), *parts])


def decode_with_layout(layout: BufferLayout, data: Buffer) -> dict[str, np.ndarray]:
    """The sections of a buffer by name, as read-only little-endian views of ``data``."""
    raw = memoryview(data).cast("B")
    size = len(raw)
    if size < layout.header_size:
        raise ValueError(
            f"{layout.kind} buffer truncated: {size} bytes, the header alone is "
            f"{layout.header_size}"
        )
    magic = bytes(raw[:4])
    if magic != layout.magic.encode("ascii"):
        raise ValueError(f"not a {layout.kind} buffer: magic {magic!r}, expected {layout.magic!r}")
    header = np.frombuffer(raw, "<u4", count=1 + len(layout.counts), offset=4)
    version = int(header[0])
    if version != layout.version:
        raise ValueError(
            f"unsupported {layout.kind} buffer version {version}, expected {layout.version}"
        )
    counts = dict(zip(layout.counts, (int(c) for c in header[1:]), strict=True))
    shapes = [
        tuple(int(s) if s.isdigit() else counts[s] for s in section.shape)
        for section in layout.sections
    ]
    sizes = [
        ITEMSIZE[section.dtype] * math.prod(shape)
        for section, shape in zip(layout.sections, shapes, strict=True)
    ]
    expected = layout.header_size + sum(sizes)
    if size != expected:
        problem = "truncated" if size < expected else "has trailing bytes"
        raise ValueError(
            f"{layout.kind} buffer {problem}: {size} bytes, its counts {counts} need {expected}"
        )
    out: dict[str, np.ndarray] = {}
    offset = layout.header_size
    for section, shape, nbytes in zip(layout.sections, shapes, sizes, strict=True):
        array = np.frombuffer(raw, _DTYPES[section.dtype], count=math.prod(shape), offset=offset)
        out[section.name] = array.reshape(shape)
        offset += nbytes
    return out


def _check_rows(kind: str, what: str, rows: np.ndarray, count: int) -> None:
    if rows.size and (rows.min() < 0 or rows.max() >= count):
        raise ValueError(f"{kind} {what} must be in [0, {count})")


def encode_mesh(mesh: Mesh) -> bytes:
    _check_rows("mesh", "indices", mesh.faces, len(mesh.vertices))
    return encode_with_layout(MESH, {"positions": mesh.vertices, "indices": mesh.faces})


def decode_mesh(data: Buffer) -> tuple[npt.NDArray[np.float32], npt.NDArray[np.uint32]]:
    """(positions (V, 3), indices (F, 3))."""
    sections = decode_with_layout(MESH, data)
    return sections["positions"], sections["indices"]


def encode_roadmap(
    positions: npt.ArrayLike, edges: npt.ArrayLike, components: npt.ArrayLike
) -> bytes:
    """Node positions (N, 3), node-row pairs (E, 2) and component numbers (N,)."""
    points = np.asarray(positions)
    pairs = np.asarray(edges)
    _check_rows("roadmap", "edges", pairs, len(points))
    return encode_with_layout(
        ROADMAP, {"positions": points, "edges": pairs, "components": components}
    )


def decode_roadmap(
    data: Buffer,
) -> tuple[npt.NDArray[np.float32], npt.NDArray[np.uint32], npt.NDArray[np.uint32]]:
    """(positions (N, 3), edges (E, 2), components (N,))."""
    sections = decode_with_layout(ROADMAP, data)
    return sections["positions"], sections["edges"], sections["components"]


def encode_roadmap_configs(configs: npt.ArrayLike, ids: npt.ArrayLike) -> bytes:
    """(N, D) configurations and (N,) node ids (which must fit in uint32)."""
    return encode_with_layout(ROADMAP_CONFIGS, {"configs": configs, "ids": ids})


def decode_roadmap_configs(
    data: Buffer,
) -> tuple[npt.NDArray[np.float32], npt.NDArray[np.uint32]]:
    """(N, D) configurations, (N,) node ids."""
    sections = decode_with_layout(ROADMAP_CONFIGS, data)
    return sections["configs"], sections["ids"]


def encode_path_frames(poses: npt.ArrayLike) -> bytes:
    """(T, B, 7) poses: position x y z, quaternion x y z w."""
    return encode_with_layout(PATH_FRAMES, {"poses": poses})


def decode_path_frames(data: Buffer) -> npt.NDArray[np.float32]:
    """(T, B, 7) poses."""
    return decode_with_layout(PATH_FRAMES, data)["poses"]


def encode_roadmap_validity(node_valid: npt.ArrayLike, edge_valid: npt.ArrayLike) -> bytes:
    """(N,) node and (E,) edge validity (booleans) as 1 (valid) and 0."""
    return encode_with_layout(
        ROADMAP_VALIDITY,
        {"node_valid": np.asarray(node_valid, bool), "edge_valid": np.asarray(edge_valid, bool)},
    )


def decode_roadmap_validity(data: Buffer) -> tuple[npt.NDArray[np.bool_], npt.NDArray[np.bool_]]:
    """(node_valid (N,), edge_valid (E,)) as booleans: a byte other than 0 counts as valid."""
    sections = decode_with_layout(ROADMAP_VALIDITY, data)
    return sections["node_valid"] != 0, sections["edge_valid"] != 0


def encode_roadmap_intermediates(
    positions: npt.ArrayLike, segments: npt.ArrayLike, edges: npt.ArrayLike, *, nodes: int
) -> bytes:
    """(K, 3) intermediate positions, (S, 2) segments as rows of the ``nodes`` roadmap node
    positions followed by these K, and the (S,) edge row of each segment."""
    points = np.asarray(positions)
    pairs = np.asarray(segments)
    _check_rows("roadmap_intermediates", "segments", pairs, nodes + len(points))
    return encode_with_layout(
        ROADMAP_INTERMEDIATES, {"positions": points, "segments": pairs, "edges": edges}
    )


def decode_roadmap_intermediates(
    data: Buffer,
) -> tuple[npt.NDArray[np.float32], npt.NDArray[np.uint32], npt.NDArray[np.uint32]]:
    """(positions (K, 3), segments (S, 2), edges (S,))."""
    sections = decode_with_layout(ROADMAP_INTERMEDIATES, data)
    return sections["positions"], sections["segments"], sections["edges"]
