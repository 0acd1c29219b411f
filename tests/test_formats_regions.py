"""``.regions`` files: the four shapes, region types, validation, round trips."""

from __future__ import annotations

import pathlib

import pytest
from hypothesis import given
from hypothesis import strategies as st

from tests.samples_vizmo import REGIONS
from tests.strategies_vizmo import regions as region_strategy
from vizmo.errors import FormatError
from vizmo.formats import regions
from vizmo.model import Region, RegionSet, RegionShape, RegionType


def test_sample_shapes_and_types() -> None:
    found = regions.loads(REGIONS).regions
    assert [r.shape for r in found] == list(RegionShape)
    assert [r.type for r in found] == [
        RegionType.NON_COMMIT,
        RegionType.ATTRACT,
        RegionType.AVOID,
        RegionType.ATTRACT,
    ]
    box, box2d, sphere, sphere2d = found
    assert (box.minimum, box.maximum, box.center) == ((-1, -1, -1), (1, 1, 1), (0, 0, 0))
    assert (box2d.minimum, box2d.maximum) == ((-5, -5), (-3, -2.5))
    assert (sphere.center, sphere.radius) == ((0, 0, 4), 1.5)
    assert (sphere2d.center, sphere2d.radius) == ((2, 3, 0), 0.75)
    assert regions.loads(REGIONS).count(RegionType.ATTRACT) == 2


def test_writes_the_sample_back_exactly() -> None:
    assert regions.dumps(regions.loads(REGIONS)) == REGIONS


def test_header_is_case_insensitive_and_lines_carry_no_meaning() -> None:
    text = "#####regionfile#####\n0 box 0 0\n0 1 1 1 # one box over two lines\n"
    (box,) = regions.loads(text).regions
    assert box.values == (0, 0, 0, 1, 1, 1)
    assert regions.loads("#####RegionFile#####\n") == RegionSet(regions=[])


@pytest.mark.parametrize(
    ("text", "line", "column", "message"),
    [
        ("0 BOX 0 0 0 1 1 1\n", 1, 1, "not a region file"),
        ("", 1, None, "not a region file"),
        ("#####RegionFile#####\n3 BOX 0 0 0 1 1 1\n", 2, 1, "out of range"),
        ("#####RegionFile#####\n0 CONE 0 0 0 1\n", 2, 3, "unexpected token"),
        ("#####RegionFile#####\n0 BOX 0 0 2 1 1 1\n", 2, 1, "minimum exceeds its maximum"),
        ("#####RegionFile#####\n1 SPHERE 0 0 0 -1\n", 2, 1, "radius is negative"),
        ("#####RegionFile#####\n1 SPHERE 0 0 inf 1\n", 2, 14, "bad number"),
        ("#####RegionFile#####\n1 SPHERE2D 0 0 1\n", 2, None, "unexpected end of file"),
    ],
)
def test_errors_say_where(text: str, line: int, column: int | None, message: str) -> None:
    with pytest.raises(FormatError, match=message) as error:
        regions.loads(text, file="x.regions")
    assert (error.value.file, error.value.line, error.value.column) == ("x.regions", line, column)


def test_model_refuses_bad_regions() -> None:
    with pytest.raises(ValueError, match="minimum"):
        Region(shape=RegionShape.BOX2D, values=(1, 0, 0, 1))
    with pytest.raises(ValueError, match="4 values"):
        Region(shape=RegionShape.SPHERE, values=(1, 0, 0))


def test_read_and_write_files(tmp_path: pathlib.Path) -> None:
    source = tmp_path / "a.regions"
    source.write_text(REGIONS)
    target = tmp_path / "out" / "b.regions"
    regions.write(regions.read(source), target)
    assert target.read_text() == REGIONS
    with pytest.raises(FormatError, match="no such file"):
        regions.read(tmp_path / "missing.regions")


@given(st.lists(region_strategy(), max_size=6))
def test_round_trip(found: list[Region]) -> None:
    model = RegionSet(regions=found)
    text = regions.dumps(model)
    once = regions.loads(text)
    assert once == model
    assert regions.dumps(once) == text
