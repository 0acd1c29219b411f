"""numpy arrays inside pydantic models: validation, JSON form and equality."""

from __future__ import annotations

from typing import Annotated, Any, ClassVar

import numpy as np
import numpy.typing as npt
from pydantic import BaseModel, ConfigDict, PlainSerializer, PlainValidator

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]


def _float_array(value: Any) -> FloatArray:
    return np.ascontiguousarray(value, dtype=np.float64)


def _int_array(value: Any) -> IntArray:
    return np.ascontiguousarray(value, dtype=np.int64)


def _to_list(array: np.ndarray) -> Any:
    return array.tolist()


Floats = Annotated[FloatArray, PlainValidator(_float_array), PlainSerializer(_to_list)]
"""A float64 array field (any shape), serialized to JSON as nested lists."""

Ints = Annotated[IntArray, PlainValidator(_int_array), PlainSerializer(_to_list)]
"""An int64 array field (any shape), serialized to JSON as nested lists."""


def values_equal(a: Any, b: Any) -> bool:
    """Deep equality that treats numpy arrays by shape and value (NaN equal to NaN)."""
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        if not (isinstance(a, np.ndarray) and isinstance(b, np.ndarray)):
            return False
        return a.shape == b.shape and bool(np.array_equal(a, b, equal_nan=a.dtype.kind == "f"))
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(values_equal(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return len(a) == len(b) and all(values_equal(x, y) for x, y in zip(a, b, strict=True))
    return bool(a == b)


class DomainModel(BaseModel):
    """Base of the domain types: frozen-free pydantic models that may hold numpy arrays.

    Equality compares every field but those named in ``compare_exclude`` (provenance such as
    the folder a file was read from, or loaded geometry that the file only names).
    """

    model_config = ConfigDict(arbitrary_types_allowed=True, validate_assignment=False)
    compare_exclude: ClassVar[frozenset[str]] = frozenset()

    def __eq__(self, other: object) -> bool:
        if type(other) is not type(self):
            return NotImplemented
        assert isinstance(other, DomainModel)
        names = type(self).model_fields.keys() - self.compare_exclude
        return all(values_equal(getattr(self, n), getattr(other, n)) for n in names)

    __hash__ = None  # type: ignore[assignment]
