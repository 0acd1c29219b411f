"""Configurations given by an edit, as an (N, D) array of the width they must have."""

from __future__ import annotations

import numpy as np

from vizmo.editing.edits import Rows
from vizmo.editing.errors import EditError


def configuration_rows(rows: Rows, width: int, what: str) -> np.ndarray:
    """``rows`` as an (N, width) float array; an :class:`EditError` naming ``what`` else."""
    array = np.asarray(rows, np.float64)
    if array.ndim != 2 or array.shape[1] != width:
        got = array.shape[-1] if array.ndim == 2 else "a ragged number of"
        raise EditError(f"{what}: a configuration has {width} values, not {got}")
    if not np.isfinite(array).all():
        raise EditError(f"{what}: configurations must be finite numbers")
    return array
