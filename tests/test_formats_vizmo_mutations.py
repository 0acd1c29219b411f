"""Mutated samples of the Vizmo-specific formats: each reader raises FormatError or reads."""

from __future__ import annotations

from collections.abc import Callable

import pytest

from tests.mutations import assert_only_format_errors
from tests.samples_cfg import planar_environment
from tests.samples_vizmo import SAMPLES
from vizmo.errors import FormatError
from vizmo.formats import camera, regions, replay, skeleton, sketches
from vizmo.formats.textio import decode
from vizmo.model import Environment

READERS: dict[str, Callable[..., object]] = {
    ".vd": replay.loads,
    ".regions": regions.loads,
    ".pathmap": sketches.loads,
    ".userpath": sketches.loads,
    ".camera": camera.loads,
    ".graph": skeleton.loads,
}


def _read(name: str, data: bytes, environment: Environment | None) -> object:
    suffix = "." + name.rsplit(".", 1)[1]
    extra = {"environment": environment} if suffix == ".vd" else {}
    return READERS[suffix](decode(data, name), file=name, **extra)


CASES = [(name, False) for name in sorted(SAMPLES)] + [
    (name, True) for name in sorted(SAMPLES) if name.endswith(".vd")
]
"""Every sample bare, and the replays also with an environment (which fixes cfg widths)."""


@pytest.mark.parametrize(
    ("name", "with_environment"), CASES, ids=[f"{n}-{'env' if e else 'bare'}" for n, e in CASES]
)
def test_mutants_raise_only_format_errors(name: str, with_environment: bool) -> None:
    environment = planar_environment(robots=2) if with_environment else None
    _read(name, SAMPLES[name].encode(), environment)

    assert_only_format_errors(
        lambda data: _read(name, data, environment), SAMPLES[name].encode(), name, 300
    )


@pytest.mark.parametrize(
    ("name", "text"),
    [
        ("h.graph", "99999999999999999999 1\n"),
        ("h.graph", "1 1\n0 0 0 0\n0 0 2147483648\n"),
        ("h.graph", "1 0\n0 1e308 1e309 0\n"),
        ("h.pathmap", "#####PathsFile#####\nNumPaths 1\nType Mouse\nValidity 1\nNumPoints 1e9\n"),
        ("h.userpath", "Workspace Path 1 99999999999999999999\n"),
        ("h.vd", "AddEdge " + "1 " * 5001 + "\n"),
        ("h.vd", "AddTempCfg 0 1e309 1\n"),
        ("h.vd", "AddRegion 0 BOX 0 0 0 1 1\nRemoveRegion\n"),
        ("h.regions", "#####RegionFile#####\n0 SPHERE 0 0 0 -0\n"),
        ("h.camera", "Camera Configuration: Eye, At, Up 0 0 0 -0 -0 -0 1 0 0"),
    ],
)
def test_hostile_inputs(name: str, text: str) -> None:
    for environment in (None, planar_environment()):
        try:
            _read(name, text.encode(), environment)
        except FormatError as error:
            assert error.file == name
