"""Small shared checks that turn bad numbers into InputError with plain messages."""

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from ._types import FloatArray
from .errors import InputError


def finite_float(value: Any, name: str, error: type[Exception] = InputError) -> float:
    """Return value as a float; raise `error` naming `name` if it is not a finite number."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise error(f"{name} must be a number, found {value!r}") from None
    if not math.isfinite(x):
        raise error(f"{name} must be finite, found {x}")
    return x


def positive_float(value: Any, name: str, error: type[Exception] = InputError) -> float:
    x = finite_float(value, name, error)
    if x <= 0.0:
        raise error(f"{name} must be positive, found {x:g}")
    return x


def finite_array(value: Any, name: str, shape: Sequence[int] | None = None,
                 error: type[Exception] = InputError) -> FloatArray:
    """Return value as a float64 array of the given shape, all finite."""
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise error(f"{name} must be an array of numbers, found {value!r}") from None
    if shape is not None and a.shape != tuple(shape):
        raise error(f"{name} must have shape {tuple(shape)}, found shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise error(f"{name} must contain only finite numbers, found {a.tolist()}")
    return a
