"""Mutated samples of the configuration formats: each reader raises FormatError or reads."""

from __future__ import annotations

from collections.abc import Callable

import pytest

from tests.mutations import assert_only_format_errors
from tests.samples_cfg import SAMPLES, planar_environment
from vizmo.errors import FormatError
from vizmo.formats import graphml, ompl_path, ompl_problem, path, query, roadmap
from vizmo.formats.textio import decode
from vizmo.model import Environment

Reader = Callable[[bytes, str, Environment | None], object]


def _text_reader(loads: Callable[..., object], environment: bool = True) -> Reader:
    def read(data: bytes, name: str, env: Environment | None) -> object:
        extra = {"environment": env} if environment else {}
        return loads(decode(data, name), file=name, **extra)

    return read


def _reader(name: str) -> Reader:
    if name.startswith("ompl-"):
        return _text_reader(ompl_path.loads, environment=False)
    if name.endswith(".query"):
        return _text_reader(query.loads)
    if name.endswith(".path"):
        return _text_reader(path.loads)
    if name.endswith(("map", "cfgmap")):
        return _text_reader(roadmap.loads)
    if name.endswith(".cfg"):
        return _text_reader(ompl_problem.loads, environment=False)
    return lambda data, file, _: graphml.loads(data, file=file)


@pytest.mark.parametrize("name", sorted(SAMPLES))
@pytest.mark.parametrize("with_environment", [False, True], ids=["bare", "env"])
def test_mutants_raise_only_format_errors(name: str, with_environment: bool) -> None:
    reader = _reader(name)
    environment = planar_environment(robots=2) if with_environment else None
    reader(SAMPLES[name].encode(), name, None)

    assert_only_format_errors(
        lambda data: reader(data, name, environment), SAMPLES[name].encode(), name, 150
    )


@pytest.mark.parametrize(
    "text",
    [
        "#####GRAPHSTART#####\n3 3 3\n" + "0 0 1e308 " * 3 + "\n#####GRAPHSTOP#####\n",
        "#####GRAPHSTART#####\n1 1 1\n0 0 0.5 99999999999999999999 1 0 1\n#####GRAPHSTOP#####\n",
        "#####GRAPHSTART#####\n1 0 1\n0 0 NaN 0\n#####GRAPHSTOP#####\n",
        "#####GRAPHSTART#####\n1 0 1\n-0 -0 -0 -0\n#####GRAPHSTOP#####\n",
        "#####GRAPHSTART#####\n" + "1 " * 5000 + "\n#####GRAPHSTOP#####\n",
        "#####GRAPHSTART#####\n#####GRAPHSTOP#####\n",
        "#####GRAPHSTART#####\n \n#####GRAPHSTOP#####\n",
        "Roadmap Version Number 041805\n#####LPSTART#####\n",
    ],
)
def test_hostile_maps(text: str) -> None:
    for environment in (None, planar_environment()):
        try:
            roadmap.loads(text, file="h.map", environment=environment)
        except FormatError as error:
            assert error.file == "h.map"
