"""Small shared checks that turn bad numbers into InputError with plain messages."""

import datetime
import math
import re
from collections.abc import Sequence
from typing import Any

import numpy as np

from core._types import FloatArray
from core.errors import InputError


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


ISO_DATE_TIME = re.compile(
    r"(?P<year>\d{4})-(?P<month>\d{2})-(?P<day>\d{2})"
    r"(?:[T ](?P<hour>\d{2})(?::(?P<minute>\d{2})(?::(?P<second>\d{2})(?:[.,]\d+)?)?)?"
    r"(?P<zone>Z|[+-]\d{2}(?::?\d{2})?)?)?",
    re.ASCII,
)
"""ISO 8601 calendar date, optionally with a time (hours, minutes, seconds, a fraction) and a zone
(Z or +-HH[:MM]); what utc_datetime64 reads."""


def utc_datetime64(value: Any, name: str | None, example: str) -> np.datetime64:
    """value (an ISO 8601 date-time string or a numpy.datetime64) as a UTC datetime64 to the second.

    A zone (Z, +-HH:MM) is applied here, in Python, and the naive UTC time handed to numpy: numpy
    itself parses zones with a warning per call. Fractions of a second are dropped (numpy's "s" unit).
    "now", "today", "NaT", a bare year and other forms numpy reads but that name no fixed time are
    refused, so an answer is reproducible. Raises InputError naming `name` (or, without one, starting
    with "expected"), with `example`.
    """
    expected = f"an ISO 8601 date-time such as {example!r} (UTC, or with a zone: Z, +HH:MM)"
    refusal = f"{name} must be {expected}, found {value!r}" if name else f"expected {expected}, found {value!r}"
    if isinstance(value, np.datetime64):
        if np.isnat(value):
            raise InputError(refusal)
        return value.astype("datetime64[s]")
    match = ISO_DATE_TIME.fullmatch(value) if isinstance(value, str) else None
    if match is None:
        raise InputError(refusal)
    year, month, day, hour, minute, second = (int(match[k] or 0)
                                              for k in ("year", "month", "day", "hour", "minute", "second"))
    zone = match["zone"]
    offset = datetime.timedelta(0)
    if zone and zone != "Z":
        digits = zone[1:].replace(":", "")
        hours, minutes = int(digits[:2]), int(digits[2:] or 0)
        if hours > 23 or minutes > 59:
            raise InputError(f"{refusal} (zone offset out of range)")
        offset = (1 if zone[0] == "+" else -1) * datetime.timedelta(hours=hours, minutes=minutes)
    try:
        when = datetime.datetime(year, month, day, hour, minute, second) - offset  # local time minus its offset is UTC
    except (ValueError, OverflowError) as exc:  # a month 13, February 30, hour 24, year 0, ...
        raise InputError(f"{refusal} ({exc})") from None
    return np.datetime64(when, "s")
