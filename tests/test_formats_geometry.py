"""BYU ``.g`` meshes and the other mesh formats (through trimesh), Collada's Y-up frame."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from tests.samples_env import BOX, THESIS_CUBE, TRIMESH_FORMATS, ZUP_DAE
from vizmo.errors import FormatError
from vizmo.formats import byu
from vizmo.formats.mesh import MESH_EXTENSIONS, is_mesh_file, load_mesh, save_mesh
from vizmo.model import Mesh


def byu_error(text: str) -> FormatError:
    with pytest.raises(FormatError) as caught:
        byu.loads(text, file="m.g")
    assert caught.value.file == "m.g"
    return caught.value


def test_thesis_cube() -> None:
    cube = byu.loads(THESIS_CUBE)
    assert cube.vertices.shape == (8, 3) and cube.faces.shape == (12, 3)
    assert cube.vertices[0].tolist() == [0.95, 0.95, 0.95]
    assert cube.vertices[7].tolist() == [-0.95, -0.95, -0.95]
    assert cube.faces[0].tolist() == [0, 4, 6]
    assert cube.faces[-1].tolist() == [7, 7, 3]  # the figure's odd last line, kept
    assert np.array_equal(cube.bounds, [[-0.95] * 3, [0.95] * 3])


def test_thesis_cube_without_annotations_is_the_same() -> None:
    plain = "\n".join(line.split("//")[0] for line in THESIS_CUBE.splitlines())
    assert byu.loads(plain) == byu.loads(THESIS_CUBE)


def test_polygons_are_split_into_fans() -> None:
    text = "2 6 2 9\n1 1\n2 2\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 2 0\n1 2 0\n1 2 3 -4\n4 3 6 5 -1\n"
    mesh = byu.loads(text)
    assert mesh.faces.tolist() == [[0, 1, 2], [0, 2, 3], [3, 2, 5], [3, 5, 4], [3, 4, 0]]


def test_byu_writes_what_it_reads() -> None:
    cube = byu.loads(THESIS_CUBE)
    text = byu.dumps(cube)
    assert text.splitlines()[:3] == ["1 8 12 36", "1 12", "0.95 0.95 0.95"]
    assert text.splitlines()[-1] == "8 8 -4"
    assert byu.loads(text) == cube
    assert byu.dumps(byu.loads(text)) == text


def test_empty_mesh() -> None:
    empty = byu.loads("0 0 0 0")
    assert empty.vertices.shape == (0, 3) and empty.faces.shape == (0, 3)
    assert byu.dumps(empty) == "0 0 0 0\n"


@settings(max_examples=200, deadline=None)
@given(
    hnp.arrays(
        np.float64,
        st.tuples(st.integers(1, 30), st.just(3)),
        elements=st.floats(allow_nan=False, allow_infinity=False),
    ),
    st.data(),
)
def test_byu_round_trip_is_exact(vertices: np.ndarray, data: st.DataObject) -> None:
    count = data.draw(st.integers(0, 40))
    faces = data.draw(hnp.arrays(np.int64, (count, 3), elements=st.integers(0, len(vertices) - 1)))
    mesh = Mesh(vertices=vertices, faces=faces)
    text = byu.dumps(mesh)
    assert byu.loads(text) == mesh
    assert byu.dumps(byu.loads(text)) == text


@pytest.mark.parametrize(
    ("text", "line", "found"),
    [
        ("1 3 1 3\n1 1\n0 0 0\n1 0 x\n0 1 0\n1 2 -3\n", 4, "x"),
        ("1 3 1 3\n1 1\n0 0 0\n1 0 nan\n0 1 0\n1 2 -3\n", 4, "nan"),
        ("1 3 1 3\n1 1\n0 0 0\n1 0 0\n0 1 0\n1 2 -4\n", 6, "-4"),
        ("1 3 1 3\n1 1\n0 0 0\n1 0 0\n0 1 0\n1 0 -3\n", 6, "0"),
        ("1 3 1 2\n1 1\n0 0 0\n1 0 0\n0 1 0\n1 -2\n", 6, "1"),
        ("1 3 2 6\n1 2\n0 0 0\n1 0 0\n0 1 0\n1 2 -3\n", 6, "end of file"),
        ("1 3 1 3\n1 1\n0 0 0\n1 0 0\n0 1 0\n1 2 -3 4\n", 6, "4"),
        ("1 3 1 3\n1 1\n0 0 0\n1 0", 4, "end of file"),
        ("1 -3 1 3\n", 1, "-3"),
        ("1 99999999999999999999 1 3\n", 1, "99999999999999999999"),
        ("1 1_0 1 3\n", 1, "1_0"),
    ],
)
def test_byu_errors_name_the_line(text: str, line: int, found: str) -> None:
    error = byu_error(text)
    assert (error.line, error.found) == (line, found)


def test_huge_header_counts_do_not_allocate() -> None:
    assert byu_error("1 2000000000 2000000000 0\n1 1\n0 0 0\n").found == "end of file"


@pytest.mark.parametrize("suffix", (*TRIMESH_FORMATS, ".obj", ".dae", ".g"))
def test_save_and_load_every_format(tmp_path: Path, suffix: str) -> None:
    path = tmp_path / f"box{suffix}"
    save_mesh(BOX, path)
    loaded = load_mesh(path)
    assert len(loaded.faces) == len(BOX.faces)
    assert np.array_equal(np.unique(loaded.vertices, axis=0), np.unique(BOX.vertices, axis=0))
    assert is_mesh_file(path) and path.suffix in MESH_EXTENSIONS


def test_obj_quads_are_triangulated(tmp_path: Path) -> None:
    path = tmp_path / "quad.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1 4//1\n")
    mesh = load_mesh(path)
    assert mesh.faces.shape == (2, 3) and len(mesh.vertices) == 4


def test_collada_is_scaled_and_turned_y_up_like_assimp(tmp_path: Path) -> None:
    path = tmp_path / "zup.dae"
    path.write_text(ZUP_DAE)
    mesh = load_mesh(path)
    corners = np.array([[0, 0, 0], [100, 0, 0], [0, 100, 0], [0, 0, 100]]) + [10, 20, 30]
    x, y, z = (corners * 0.01).T
    expected = np.stack([x, z, -y], axis=1)
    assert len(mesh.faces) == 4
    assert np.allclose(np.sort(mesh.vertices, axis=0), np.sort(expected, axis=0))
    assert np.allclose(mesh.vertex_mean, expected.mean(axis=0))


def test_collada_y_up_without_unit_is_unchanged(tmp_path: Path) -> None:
    path = tmp_path / "yup.dae"
    path.write_text(
        ZUP_DAE.replace("<up_axis>Z_UP</up_axis>", "").replace(
            '<unit name="centimeter" meter="0.01"/>', ""
        )
    )
    assert np.allclose(load_mesh(path).bounds, [[10, 20, 30], [110, 120, 130]])


@pytest.mark.parametrize("suffix", sorted(MESH_EXTENSIONS))
@pytest.mark.parametrize("content", [b"", b"junk\n", b"\x00\xff" * 40, b"<COLLADA><"])
def test_junk_is_a_format_error_naming_the_file(
    tmp_path: Path, suffix: str, content: bytes
) -> None:
    path = tmp_path / f"junk{suffix}"
    path.write_bytes(content)
    with pytest.raises(FormatError) as caught:
        load_mesh(path)
    assert caught.value.file == str(path)


def test_missing_and_unknown_files(tmp_path: Path) -> None:
    with pytest.raises(FormatError, match="no such file"):
        load_mesh(tmp_path / "none.stl")
    with pytest.raises(FormatError, match="unknown mesh format"):
        load_mesh(tmp_path / "mesh.xyz")
    with pytest.raises(ValueError, match="cannot write"):
        save_mesh(BOX, tmp_path / "mesh.xyz")
    assert not is_mesh_file("scene.env")
