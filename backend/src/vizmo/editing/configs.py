"""Configurations given by an edit, as an (N, D) array of the width they must have."""

from __future__ import annotations

import numpy as np

from vizmo.editing.edits import Rows
from vizmo.editing.errors import EditError


def configuration_rows(rows: Rows, width: int, what: str) -> np.ndarray:
    """``rows`` as an (N, width) float array; an :class:`EditError` naming ``what`` else."""
    misfit = next((len(row) for row in rows if len(row) != width), None)
    if misfit is not None:
        raise EditError(f"{what}: a configuration has {width} values, not {misfit}")
    array = np.asarray(rows, np.float64).reshape(len(rows), width)
    if not np.isfinite(array).all():
        raise EditError(f"{what}: configurations must be finite numbers")
    return array
