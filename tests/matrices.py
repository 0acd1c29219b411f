"""Homogeneous transforms built by hand, the independent reference the kinematics tests
compare against."""

from __future__ import annotations

import math

import numpy as np


def rot(axis: int, a: float) -> np.ndarray:
    """A rotation by ``a`` radians about axis 0 (x), 1 (y) or 2 (z)."""
    c, s = math.cos(a), math.sin(a)
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    m = np.eye(4)
    m[i, i], m[i, j], m[j, i], m[j, j] = c, -s, s, c
    return m


def trans(x: float, y: float, z: float) -> np.ndarray:
    m = np.eye(4)
    m[:3, 3] = (x, y, z)
    return m
