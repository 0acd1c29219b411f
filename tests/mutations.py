"""Mutations of valid files for the readers' fuzz tests, and the readers they are for.

A mutation keeps most of a valid file and breaks a little of it, so that readers get deep
into their parsing before they meet the damage: truncation, token deletion, duplication and
swaps, hostile numbers (huge counts, NaN, infinities, negative indices), binary junk and
hostile binary counts. The choices come from hypothesis (:func:`mutated`, for the tests) or
from :class:`random.Random` (:func:`mutate`, for bench/fuzz_readers.py).

:func:`reader_targets` lists every reader with its valid samples: each format of
:data:`vizmo.formats.registry.EXTENSIONS`, and the campus maps.
"""

from __future__ import annotations

import os
import re
import struct
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol, TypeVar

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tests.samples_campus import write_campus
from tests.samples_cfg import write_samples as write_cfg_samples
from tests.samples_env import write_samples as write_env_samples
from tests.samples_vizmo import write_samples as write_vizmo_samples
from tests.samples_xml import write_samples as write_xml_samples
from vizmo.errors import FormatError
from vizmo.formats import registry
from vizmo.navigator.importing import load_campus

T = TypeVar("T")

HOSTILE_TOKENS = [
    "",
    "0",
    "-1",
    "1",
    "65536",
    "1000000000",
    "2147483648",
    "99999999999999999999",
    "1e308",
    "1e309",
    "-1e309",
    "nan",
    "NaN",
    "inf",
    "-inf",
    "0x10",
    "1_000",
    "1.5.5",
    "[",
    "]",
    ";",
    ":",
    "-c(",
    "#",
    "\x00",
    "\xff\xfe",
    "Active",
    "Passive",
    "Connections",
    "GRAPHSTART",
    "#####GRAPHSTOP#####",
    "<",
    "&",
    "=",
]

_TOKEN = re.compile(rb"\S+")

HOSTILE_WORDS = [struct.pack("<I", value) for value in (0, 1, 0x7FFFFFFF, 0xFFFFFFFF, 10**9, 65536)]
"""Little-endian counts for binary headers (a binary STL's triangle count, a GLB's lengths)."""

KINDS = ("truncate", "delete", "duplicate", "swap", "replace", "junk", "overwrite")


class Chooser(Protocol):
    """Where a mutation's choices come from: :class:`random.Random` for the long run,
    hypothesis's draws (:class:`_Drawn`) for the tests, which can then shrink."""

    def randint(self, a: int, b: int) -> int: ...

    def randbytes(self, n: int) -> bytes: ...


@dataclass(frozen=True)
class _Drawn:
    draw: st.DrawFn

    def randint(self, a: int, b: int) -> int:
        return self.draw(st.integers(a, b))

    def randbytes(self, n: int) -> bytes:
        return self.draw(st.binary(min_size=n, max_size=n))


def _spans(data: bytes) -> list[tuple[int, int]]:
    return [m.span() for m in _TOKEN.finditer(data)]


def _pick(chooser: Chooser, items: Sequence[T]) -> T:
    return items[chooser.randint(0, len(items) - 1)]


def mutate(data: bytes, chooser: Chooser) -> bytes:
    """One to three mutations of ``data``."""
    for _ in range(chooser.randint(1, 3)):
        data = mutate_once(data, chooser)
    return data


@st.composite
def mutated(draw: st.DrawFn, data: bytes) -> bytes:
    """One to three mutations of ``data`` (a hypothesis strategy)."""
    return mutate(data, _Drawn(draw))


def mutate_once(data: bytes, chooser: Chooser) -> bytes:
    """One mutation: truncation, a token deleted, duplicated, swapped or replaced by a hostile
    one, junk bytes inserted, or four bytes overwritten by a hostile binary count."""
    spans = _spans(data)
    kind = _pick(chooser, KINDS)
    if kind == "truncate" or not spans:
        return data[: chooser.randint(0, max(len(data) - 1, 0))]
    if kind == "overwrite":
        at = chooser.randint(0, len(data) - 1)
        return data[:at] + _pick(chooser, HOSTILE_WORDS) + data[at + 4 :]
    start, end = _pick(chooser, spans)
    if kind == "delete":
        return data[:start] + data[end:]
    if kind == "duplicate":
        return data[:end] + b" " + data[start:end] + data[end:]
    if kind == "swap":
        other_start, other_end = _pick(chooser, spans)
        if other_start < start:
            (start, end), (other_start, other_end) = (other_start, other_end), (start, end)
        if other_start < end:
            return data
        return (
            data[:start]
            + data[other_start:other_end]
            + data[end:other_start]
            + data[start:end]
            + data[other_end:]
        )
    if kind == "replace":
        token = _pick(chooser, HOSTILE_TOKENS).encode("latin-1")
        return data[:start] + token + data[end:]
    junk = chooser.randbytes(chooser.randint(1, 16))
    return data[:start] + junk + data[start:]


def assert_only_format_errors(
    read: Callable[[bytes], object], sample: bytes, name: str | None, examples: int
) -> None:
    """Mutate ``sample`` ``examples`` times: ``read`` must read each mutant or raise a
    FormatError that names a file (``name``, when given)."""

    @settings(
        max_examples=examples,
        deadline=None,
        database=None,
        suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
    )
    @given(mutated(sample))
    def check(data: bytes) -> None:
        try:
            read(data)
        except FormatError as error:
            assert error.file is not None and str(error).startswith(error.file)
            assert name is None or error.file == name

    check()


CAMPUS_FORMATS = (".osm", ".geojson")
"""The map files a campus is imported from (:func:`vizmo.navigator.importing.load_campus`)."""


@dataclass(frozen=True)
class Target:
    """One format: its reader and its valid samples (each beside the files it names)."""

    format: str
    read: Callable[[str | os.PathLike[str]], object]
    samples: list[Path]


def reader_targets(folder: Path) -> list[Target]:
    """Every format read, with the samples written into ``folder``; a format without a sample
    has an empty list (a test fails on it)."""
    samples = [
        *write_env_samples(folder / "env"),
        *write_cfg_samples(folder / "cfg"),
        *write_xml_samples(folder / "xml"),
        *write_vizmo_samples(folder / "vizmo"),
        *write_campus(folder / "campus"),
    ]
    formats: dict[str, Callable[[str | os.PathLike[str]], object]]
    formats = {name: registry.read for name in sorted(registry.EXTENSIONS)}
    formats.update(dict.fromkeys(CAMPUS_FORMATS, load_campus))
    unread = {sample.name for sample in samples if registry.extension(sample) not in formats}
    assert not unread, f"samples of no known format: {unread}"
    return [
        Target(name, read, [s for s in samples if registry.extension(s) == name])
        for name, read in formats.items()
    ]
