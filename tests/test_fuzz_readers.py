"""Every reader meets mutated files with a FormatError and nothing else, and a header that
claims a huge count never makes a reader allocate for it.

The formats come from the registry (and the campus maps), so a new format without a sample
fails :func:`test_every_format_has_a_sample`. This is the short run; bench/fuzz_readers.py
(``make fuzz``) is the long one, 100,000 inputs per format.
"""

from __future__ import annotations

import atexit
import json
import shutil
import struct
import tempfile
import tracemalloc
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest

from tests.mutations import Target, assert_only_format_errors, reader_targets
from tests.samples_env import ZUP_DAE
from vizmo.errors import FormatError
from vizmo.formats.mesh import load_mesh
from vizmo.navigator.importing import read_map

# Written at collection, once per test process (xdist workers each get their own copy).
SAMPLES = Path(tempfile.mkdtemp(prefix="vizmo-fuzz-"))
atexit.register(shutil.rmtree, SAMPLES, ignore_errors=True)
TARGETS = {target.format: target for target in reader_targets(SAMPLES)}
EXAMPLES = 900
"""Mutants per format, shared among its samples."""
BILLION = 10**9
BOUND = 16 * 1024**2
"""Bytes a lying header may make a reader allocate: nothing near its claimed count."""


def _sample_cases() -> list[tuple[Target, Path]]:
    return [(target, sample) for target in TARGETS.values() for sample in target.samples]


def _name(case: tuple[Target, Path]) -> str:
    return str(case[1].relative_to(SAMPLES))


@contextmanager
def allocation() -> Iterator[list[int]]:
    """The most memory (Python's and numpy's) held at once inside the block, above what was
    held before it: the list's one item, set on leaving."""
    peak = [0]
    tracemalloc.start()
    try:
        held = tracemalloc.get_traced_memory()[0]
        yield peak
    finally:
        peak[0] = tracemalloc.get_traced_memory()[1] - held
        tracemalloc.stop()


def test_every_format_has_a_sample() -> None:
    assert [name for name, target in TARGETS.items() if not target.samples] == []


@pytest.mark.parametrize("case", _sample_cases(), ids=_name)
def test_sample_reads(case: tuple[Target, Path]) -> None:
    target, sample = case
    target.read(sample)


@pytest.mark.parametrize("case", _sample_cases(), ids=_name)
def test_mutated_sample_raises_only_format_error(case: tuple[Target, Path]) -> None:
    target, sample = case
    mutant = sample.with_name("mutant-" + sample.name)

    def read_mutant(data: bytes) -> object:
        mutant.write_bytes(data)
        return target.read(mutant)

    examples = EXAMPLES // len(target.samples)
    assert_only_format_errors(read_mutant, sample.read_bytes(), None, examples)


def _glb(document: dict[str, object], binary: bytes) -> bytes:
    """A GLB file: the header, the JSON chunk and the binary chunk."""
    text = json.dumps(document).encode()
    text += b" " * (-len(text) % 4)
    binary += b"\0" * (-len(binary) % 4)
    chunks = struct.pack("<I4s", len(text), b"JSON") + text
    chunks += struct.pack("<I4s", len(binary), b"BIN\0") + binary
    return struct.pack("<4sII", b"glTF", 2, 12 + len(chunks)) + chunks


def _box_glb(count: int | None = None, json_length: int | None = None) -> bytes:
    """The sample box as GLB, its accessors' counts or its JSON chunk's length a lie."""
    data = TARGETS[".glb"].samples[0].read_bytes()
    (length,) = struct.unpack("<I", data[12:16])
    document = json.loads(data[20 : 20 + length])
    for accessor in document["accessors"]:
        accessor["count"] = accessor["count"] if count is None else count
    glb = _glb(document, data[28 + length :])
    return glb if json_length is None else glb[:12] + struct.pack("<I", json_length) + glb[16:]


def _box_gltf(count: int) -> bytes:
    document = json.loads(TARGETS[".gltf"].samples[0].read_bytes())
    for accessor in document["accessors"]:
        accessor["count"] = count
    return json.dumps(document).encode()


_TRIANGLE = struct.pack("<12f", 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0) + b"\0\0"
_PLY_HEADER = (
    "ply\nformat {} 1.0\nelement vertex {}\nproperty float x\nproperty float y\n"
    "property float z\nelement face {}\nproperty list uchar int vertex_indices\nend_header\n"
)
LYING: dict[str, str | bytes] = {
    "vertices.map": f"#####GRAPHSTART#####\n{BILLION} {BILLION} {BILLION}\n0 0 0 0 0\n"
    "#####GRAPHSTOP#####\n",
    "edges.map": f"#####GRAPHSTART#####\n1 1 1\n0 0 0 0 {BILLION} 1 0 9\n#####GRAPHSTOP#####\n",
    "vertices.cfgmap": f"#####GRAPHSTART#####\n{BILLION} 0 {BILLION}\n10 0 0.0 0.0 0\n"
    "#####GRAPHSTOP#####\n",
    "counts.g": f"1 {BILLION} {BILLION} {3 * BILLION}\n1 {BILLION}\n0 0 0\n1 0 0\n0 1 0\n1 2 -3\n",
    "vertices.graph": f"{BILLION} {BILLION}\n10 0 0 0\n",
    "points.graph": f"1 1\n10 0 0 0\n10 10 {BILLION} 0 0 0\n",
    "frames.path": f"VIZMO_PATH_FILE   Path Version 2012\n1\n{BILLION}\n 0 0 0 0\n",
    "links.path": f"VIZMO_PATH_FILE   Path Version 20001022\n{BILLION}\n1\n0 0 0 0 0 0\n",
    "paths.pathmap": f"#####PathsFile#####\nNumPaths {BILLION}\nType Mouse\nValidity 1\n"
    f"NumPoints {BILLION}\n0 0 0\n",
    "points.userpath": f"Workspace Path\n1\n{BILLION}\n0 0 0\n",
    "multibodies.env": f"Multibodies\n{BILLION}\n",
    "counts.off": f"OFF\n{BILLION} {BILLION} 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
    "ascii.ply": _PLY_HEADER.format("ascii", BILLION, BILLION) + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
    "binary.ply": _PLY_HEADER.format("binary_little_endian", BILLION, BILLION).encode()
    + struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0)
    + b"\x03"
    + struct.pack("<3i", 0, 1, 2),
    "triangles.stl": b"\0" * 80 + struct.pack("<I", BILLION) + _TRIANGLE,
    "all-ones.stl": b"\0" * 80 + struct.pack("<I", 0xFFFFFFFF) + _TRIANGLE,
    "accessors.glb": _box_glb(count=BILLION),
    "json-chunk.glb": _box_glb(json_length=BILLION),
    "accessors.gltf": _box_gltf(BILLION),
}
"""Files whose header claims about a billion of something they do not hold, by format."""


@pytest.mark.parametrize("name", sorted(LYING))
def test_lying_header_is_refused_without_allocating_for_it(name: str, tmp_path: Path) -> None:
    path = tmp_path / name
    content = LYING[name]
    path.write_bytes(content.encode() if isinstance(content, str) else content)
    target = TARGETS[path.suffix]
    target.read(target.samples[0])  # the reader's modules imported, its caches warm
    with allocation() as peak, pytest.raises(FormatError) as caught:
        target.read(path)
    assert caught.value.file == str(path)
    assert peak[0] < BOUND


def test_collada_counts_are_not_trusted(tmp_path: Path) -> None:
    """Collada's counts are a lie here; the reader reads what the arrays hold."""
    lying = ZUP_DAE.replace('count="12"', f'count="{BILLION}"')
    lying = lying.replace('count="4"', f'count="{BILLION}"')
    assert lying.count(str(BILLION)) == 3
    path = tmp_path / "counts.dae"
    path.write_text(lying)
    load_mesh(TARGETS[".dae"].samples[0])
    with allocation() as peak:
        mesh = load_mesh(path)
    assert peak[0] < BOUND
    assert mesh.faces.shape == (4, 3)


@pytest.mark.parametrize("form", [".osm", ".geojson"])
def test_campus_file_is_read_without_taking_its_size_limit(form: str) -> None:
    """The importer refuses files over 128 MB; reading a small one takes little more than
    the file (``read(128 MB)`` would take 128 MB whatever the file's size)."""
    (sample,) = TARGETS[form].samples
    with allocation() as peak:
        read_map(sample)
    assert peak[0] < BOUND
