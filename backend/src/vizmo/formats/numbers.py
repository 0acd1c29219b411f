"""Numbers in text files: exact round trips through unit conversions.

A reader turns a file value ``s`` into ``float(s) * scale`` (degrees to radians, fractions of
pi to radians). :func:`unscale` finds, for each model value, a file value that reads back
to exactly that model value, so read -> write -> read gives an equal model and a second
write is byte-identical.
"""

from __future__ import annotations

import math

import numpy as np

DEGREE = math.pi / 180.0
"""Degrees to radians: ``radians = degrees * DEGREE``."""
PI = math.pi
"""Fractions of pi to radians: ``radians = fraction * PI``."""


def scale(values: np.ndarray | float, factor: float) -> np.ndarray:
    return np.asarray(values, dtype=np.float64) * factor


def unscale(values: np.ndarray, factor: float) -> np.ndarray:
    """File values ``f`` with ``f * factor == values`` exactly wherever such ``f`` exists
    (always, for values that were read as ``f * factor``); the nearest otherwise."""
    values = np.asarray(values, dtype=np.float64)
    if factor == 1.0:
        return values.copy()
    guess = values / factor
    best: np.ndarray = guess.copy()
    done = guess * factor == values
    for direction in (np.inf, -np.inf):
        step = guess.copy()
        for _ in range(4):
            if done.all():
                return best
            step = np.nextafter(step, direction)
            hit = ~done & (step * factor == values)
            best[hit] = step[hit]
            done |= hit
    return best


def unscale_one(value: float, factor: float) -> float:
    return float(unscale(np.array([value]), factor)[0])


def fmt(value: float) -> str:
    """The shortest text that reads back as exactly ``value`` (``-0.0`` written as ``0``)."""
    if value == 0.0:
        return "0"
    text = repr(float(value))
    return text[:-2] if text.endswith(".0") else text


def fmt_all(values: np.ndarray | list[float]) -> str:
    return " ".join(fmt(v) for v in np.asarray(values, dtype=np.float64).ravel().tolist())
