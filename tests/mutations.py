"""Mutations of valid files for the readers' fuzz tests (hypothesis strategies).

A mutation keeps most of a valid file and breaks a little of it, so that readers get deep
into their parsing before they meet the damage: truncation, token deletion, duplication and
swaps, hostile numbers (huge counts, NaN, infinities, negative indices) and binary junk.
"""

from __future__ import annotations

import re
from collections.abc import Callable

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from vizmo.errors import FormatError

HOSTILE_TOKENS = [
    "",
    "0",
    "-1",
    "1",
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


def _spans(data: bytes) -> list[tuple[int, int]]:
    return [m.span() for m in _TOKEN.finditer(data)]


@st.composite
def mutated(draw: st.DrawFn, data: bytes) -> bytes:
    """One to three mutations of ``data``."""
    for _ in range(draw(st.integers(1, 3))):
        data = draw(_one_mutation(data))
    return data


@st.composite
def _one_mutation(draw: st.DrawFn, data: bytes) -> bytes:
    spans = _spans(data)
    kind = draw(st.sampled_from(["truncate", "delete", "duplicate", "swap", "replace", "junk"]))
    if kind == "truncate" or not spans:
        return data[: draw(st.integers(0, max(len(data) - 1, 0)))]
    start, end = spans[draw(st.integers(0, len(spans) - 1))]
    if kind == "delete":
        return data[:start] + data[end:]
    if kind == "duplicate":
        return data[:end] + b" " + data[start:end] + data[end:]
    if kind == "swap":
        other_start, other_end = spans[draw(st.integers(0, len(spans) - 1))]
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
        token = draw(st.sampled_from(HOSTILE_TOKENS)).encode("latin-1")
        return data[:start] + token + data[end:]
    junk = draw(st.binary(min_size=1, max_size=16))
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
