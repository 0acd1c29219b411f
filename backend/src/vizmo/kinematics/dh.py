"""Denavit-Hartenberg link transforms in Craig's (modified) convention, thesis eq. 2.1.

T = RotX(alpha) TransX(a) RotZ(theta) TransZ(d): frame i in frame i-1, where alpha and a
belong to the previous axis and theta and d to this one.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from vizmo.model.arrays import FloatArray


def dh_matrix(
    alpha: npt.ArrayLike, a: npt.ArrayLike, d: npt.ArrayLike, theta: npt.ArrayLike
) -> FloatArray:
    """(..., 4, 4) transforms of eq. 2.1; the four parameters broadcast against each other."""
    alpha_, a_, d_, theta_ = np.broadcast_arrays(
        *(np.asarray(v, dtype=np.float64) for v in (alpha, a, d, theta))
    )
    ca, sa = np.cos(alpha_), np.sin(alpha_)
    ct, st = np.cos(theta_), np.sin(theta_)
    m = np.zeros(alpha_.shape + (4, 4))
    m[..., 0, 0] = ct
    m[..., 0, 1] = -st
    m[..., 0, 3] = a_
    m[..., 1, 0] = st * ca
    m[..., 1, 1] = ct * ca
    m[..., 1, 2] = -sa
    m[..., 1, 3] = -sa * d_
    m[..., 2, 0] = st * sa
    m[..., 2, 1] = ct * sa
    m[..., 2, 2] = ca
    m[..., 2, 3] = ca * d_
    m[..., 3, 3] = 1.0
    return m
