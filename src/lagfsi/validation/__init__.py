"""Built-in validation cases, each checked against its analytical reference.

``CASES`` maps a case name to a function returning a :class:`~.report.CaseResult`.
"""

from __future__ import annotations

from collections.abc import Callable

from .bar import compression, shear, tension
from .patch import patch
from .report import CaseResult, format_table

CASES: dict[str, Callable[[], CaseResult]] = {
    "tension": tension,
    "compression": compression,
    "shear": shear,
    "patch": patch,
}

__all__ = ["CASES", "CaseResult", "format_table", "run_case"]


def run_case(name: str) -> CaseResult:
    """Run one built-in case by name."""
    from ..errors import InputError

    if name not in CASES:
        raise InputError("case", name, f"one of {sorted(CASES)}")
    return CASES[name]()
