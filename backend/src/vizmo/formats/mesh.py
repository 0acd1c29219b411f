"""Mesh files of any supported kind: BYU ``.g`` (ours), the rest through trimesh.

Every mesh becomes one triangle :class:`Mesh`: scenes are flattened with their node
transforms applied. Collada files are brought into the frame OMPL.app sees through assimp
(ompl-notes 2.5): scaled by their ``<unit meter>`` and turned Y-up, so that robot and world
line up with the problem's poses. trimesh is imported only when a non-BYU file needs it.
"""

from __future__ import annotations

import math
import os
import struct
from pathlib import Path

import numpy as np

from vizmo.errors import FormatError
from vizmo.formats import byu, opened
from vizmo.formats.textio import write_bytes_atomic
from vizmo.model.arrays import FloatArray, IntArray
from vizmo.model.geometry import Mesh

MESH_EXTENSIONS = frozenset({".g", ".obj", ".stl", ".ply", ".off", ".glb", ".gltf", ".dae"})
"""File name endings (lower case) that :func:`load_mesh` reads and :func:`save_mesh` writes."""

_UP_AXES = {
    # assimp's root-node rotations into Y-up: Z_UP (x, y, z) -> (x, z, -y), X_UP -> (-y, x, z)
    "Z_UP": np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]]),
    "X_UP": np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]),
}


def is_mesh_file(path: str | os.PathLike[str]) -> bool:
    """Whether ``path`` names a mesh format by its extension."""
    return Path(path).suffix.lower() in MESH_EXTENSIONS


def load_mesh(path: str | os.PathLike[str]) -> Mesh:
    """Read a mesh file; any problem with it is a :class:`FormatError` naming the file."""
    name = os.fspath(path)
    if "\0" in name:
        raise FormatError("a file name cannot hold a NUL character", file=name.replace("\0", "?"))
    opened.note(name)
    suffix = Path(name).suffix.lower()
    if suffix == ".g":
        return byu.read(name)
    if suffix not in MESH_EXTENSIONS:
        raise FormatError(
            "unknown mesh format",
            file=name,
            expected=" ".join(sorted(MESH_EXTENSIONS)),
            found=suffix or "no extension",
        )
    if not os.path.isfile(name):
        raise FormatError("no such file" if not os.path.exists(name) else "not a file", file=name)
    if suffix == ".glb":
        _check_glb_chunks(name)
    try:
        import trimesh

        with np.errstate(all="ignore"):  # huge coordinates are checked below, not warned about
            # Unprocessed first: processing drops the triangles of a NaN vertex unsaid.
            scene = trimesh.load_scene(name, file_type=suffix[1:], process=False)
            for part in scene.geometry.values():
                if isinstance(part, trimesh.Trimesh):
                    _check(name, part.vertices, part.faces)
                    part.process()  # what loading does by default: merge equal vertices
            mesh = scene.to_mesh()
        vertices = np.asarray(mesh.vertices, dtype=np.float64).reshape(-1, 3)
        faces = np.asarray(mesh.faces, dtype=np.int64).reshape(-1, 3)
        if suffix == ".dae":
            vertices = _assimp_frame(name, vertices)
    except FormatError:
        raise
    except Exception as error:
        raise FormatError(f"cannot read {suffix[1:].upper()} mesh: {error}", file=name) from None
    if len(faces) == 0:
        raise FormatError("no triangles in the file", file=name)
    _check(name, vertices, faces)
    return Mesh(vertices=vertices, faces=faces)


def _check(name: str, vertices: FloatArray, faces: IntArray) -> None:
    """Refuse a non-finite coordinate (at its line, in a text file) and a triangle naming a
    vertex that does not exist."""
    if not np.isfinite(vertices).all():
        line, found = _first_non_finite(name)
        raise FormatError(
            "vertex coordinate is not a finite number",
            file=name,
            line=line,
            expected=None if found is None else "a finite number",
            found=found,
        )
    if len(faces) and (faces.min() < 0 or faces.max() >= len(vertices)):
        raise FormatError("triangle names a vertex that does not exist", file=name)


def _first_non_finite(name: str) -> tuple[int | None, str | None]:
    """The line and word of a text file's first number that is not finite (nan, inf,
    1e999), read a line at a time; (None, None) in a binary file, which has no lines."""
    with open(name, "rb") as file:
        for number, line in enumerate(file, start=1):
            if b"\0" in line:
                return None, None
            for word in line.decode("utf-8", "replace").split():
                try:
                    value = float(word)
                except ValueError:
                    continue
                if not math.isfinite(value):
                    return number, word
    return None, None


def _check_glb_chunks(path: str) -> None:
    """Refuse a GLB chunk longer than the rest of the file: trimesh reads each chunk with
    ``read(length)``, which allocates the length the chunk's header claims."""
    size = os.path.getsize(path)
    at = 12  # magic, version, total length; then chunks of length, type, data
    with open(path, "rb") as handle:
        while at + 8 <= size:
            handle.seek(at)
            (length,) = struct.unpack("<I", handle.read(4))
            if length > size - at - 8:
                raise FormatError(
                    "a GLB chunk is longer than the rest of the file",
                    file=path,
                    expected=f"at most {size - at - 8} bytes",
                    found=str(length),
                )
            at += 8 + length


def _assimp_frame(path: str, vertices: FloatArray) -> FloatArray:
    """Collada vertices scaled by the file's unit and rotated into Y-up, as assimp does."""
    meter, up_axis = _collada_asset(path)
    vertices = vertices * meter
    rotation = _UP_AXES.get(up_axis)
    return vertices if rotation is None else vertices @ rotation.T


def _collada_asset(path: str) -> tuple[float, str]:
    """The root ``<asset>``'s ``<unit meter>`` (default 1) and ``<up_axis>`` (default Y_UP).

    Only the start of the file is parsed: the asset is the root's first child."""
    from lxml import etree

    meter, up_axis = 1.0, "Y_UP"
    events = etree.iterparse(path, events=("end",), resolve_entities=False, no_network=True)
    for _, element in events:
        parent = element.getparent()
        if parent is None or parent.getparent() is not None:
            continue
        if etree.QName(element).localname == "asset":
            for child in element:
                tag = etree.QName(child).localname if isinstance(child.tag, str) else ""
                if tag == "unit" and child.get("meter") is not None:
                    meter = float(child.get("meter"))
                elif tag == "up_axis" and child.text:
                    up_axis = child.text.strip().upper()
        break
    if not (np.isfinite(meter) and meter > 0):
        raise FormatError("the unit's meter must be a positive number", file=path)
    return meter, up_axis


def save_mesh(mesh: Mesh, path: str | os.PathLike[str]) -> None:
    """Write ``mesh`` in the format its extension names (``.g`` ours, others by trimesh).

    glTF is written with its buffers embedded, so that it stays one file."""
    name = os.fspath(path)
    suffix = Path(name).suffix.lower()
    if suffix == ".g":
        byu.write(mesh, name)
        return
    if suffix not in MESH_EXTENSIONS:
        raise ValueError(f"{name}: cannot write meshes as {suffix or 'a file without extension'}")
    import trimesh

    shape = trimesh.Trimesh(vertices=mesh.vertices, faces=mesh.faces, process=False)
    if suffix == ".gltf":
        data = shape.export(file_type="gltf", embed_buffers=True)
    else:
        data = shape.export(file_type=suffix[1:])
    if isinstance(data, dict):
        (data,) = data.values()
    write_bytes_atomic(name, data.encode("utf-8") if isinstance(data, str) else data)
