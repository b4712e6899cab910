"""The exceptions lagfsi raises, so that callers can tell bad input from a bad run."""

from __future__ import annotations

import math
from typing import Any


class InputError(ValueError):
    """Bad input: names the field, the value given and what is allowed.

    Example: ``InputError("material.nu", 0.5, "a number in (-1, 0.5)")`` reads
    ``material.nu = 0.5 is not allowed: expected a number in (-1, 0.5)``.
    """

    def __init__(self, field: str, value: Any, allowed: str) -> None:
        self.field = field
        self.value = value
        self.allowed = allowed
        super().__init__(f"{field} = {value!r} is not allowed: expected {allowed}")


class SimulationError(RuntimeError):
    """A run that went wrong (instability, non-convergence); the last good state is kept."""


def check_positive(field: str, value: Any) -> float:
    """Return ``value`` as a float if it is a finite number > 0, else raise InputError."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        try:
            value_f = float(value)  # numpy scalars
        except (TypeError, ValueError):
            raise InputError(field, value, "a finite number > 0") from None
    else:
        value_f = float(value)
    if not math.isfinite(value_f) or value_f <= 0.0:
        raise InputError(field, value, "a finite number > 0")
    return value_f


def check_finite(field: str, value: Any) -> float:
    """Return ``value`` as a float if it is a finite number, else raise InputError."""
    try:
        value_f = float(value)
    except (TypeError, ValueError):
        raise InputError(field, value, "a finite number") from None
    if isinstance(value, bool) or not math.isfinite(value_f):
        raise InputError(field, value, "a finite number")
    return value_f
