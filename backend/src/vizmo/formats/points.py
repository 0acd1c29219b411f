"""Blocks of decimal numbers from a token stream, converted in one numpy call: workspace
points of sketches and skeletons can run to hundreds of thousands of values."""

from __future__ import annotations

import numpy as np

from vizmo.formats.tokens import TokenStream, is_number
from vizmo.model.arrays import FloatArray


def number_block(stream: TokenStream, count: int, what: str = "a number") -> FloatArray:
    """The next ``count`` tokens as finite numbers; :class:`FormatError` at the first token
    that is missing or no finite decimal number."""
    start = stream.position
    texts = [t.text for t in stream.tokens[start : start + count]]
    if len(texts) == count and all(map(is_number, texts)):
        values = np.array(texts, dtype=np.float64)
        if np.isfinite(values).all():
            stream.position += count
            return values
    # The slow path, token by token, raises at the first bad one.
    return np.array(stream.numbers(count, what), dtype=np.float64)


def point_rows(stream: TokenStream, count: int, what: str = "a coordinate") -> FloatArray:
    """The next ``count`` points ``x y z`` as a (count, 3) array."""
    return number_block(stream, 3 * count, what).reshape(count, 3)
