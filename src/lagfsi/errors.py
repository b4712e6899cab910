"""The exceptions lagfsi raises, so that callers can tell bad input from a bad run."""

from __future__ import annotations

import math
from typing import Any

import numpy as np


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


def as_number(field: str, value: Any, allowed: str) -> float:
    """``value`` as a float if it is a real number (not a bool or a string), else InputError."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise InputError(field, value, allowed)
    return float(value)


def check_positive(field: str, value: Any) -> float:
    """Return ``value`` as a float if it is a finite number > 0, else raise InputError."""
    value_f = as_number(field, value, "a finite number > 0")
    if not math.isfinite(value_f) or value_f <= 0.0:
        raise InputError(field, value, "a finite number > 0")
    return value_f


def check_finite(field: str, value: Any) -> float:
    """Return ``value`` as a float if it is a finite number, else raise InputError."""
    value_f = as_number(field, value, "a finite number")
    if not math.isfinite(value_f):
        raise InputError(field, value, "a finite number")
    return value_f
