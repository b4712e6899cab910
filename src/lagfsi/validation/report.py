"""Validation results: quantities compared with their analytical references, as JSON.

A case returns a :class:`CaseResult`; its JSON form is
``{"case", "parameters", "quantities": {NAME: {"value", "reference", "rel_error", "tolerance",
"pass", "note"}}, "wall_time_s"}``. A quantity with ``tolerance`` None is informative (it is
reported, not judged; its note says what the reference is).
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from dataclasses import dataclass, field
from typing import Any


@dataclass
class Quantity:
    value: float
    reference: float
    tolerance: float | None = None
    note: str = ""

    @property
    def rel_error(self) -> float:
        if self.reference == 0:
            return abs(self.value)
        return abs(self.value - self.reference) / abs(self.reference)

    @property
    def passed(self) -> bool | None:
        if self.tolerance is None:
            return None
        return bool(math.isfinite(self.value) and self.rel_error <= self.tolerance)

    def to_dict(self) -> dict[str, Any]:
        return {
            "value": float(self.value),
            "reference": float(self.reference),
            "rel_error": float(self.rel_error),
            "tolerance": self.tolerance,
            "pass": self.passed,
            "note": self.note,
        }


@dataclass
class CaseResult:
    case: str
    parameters: dict[str, Any] = field(default_factory=dict)
    quantities: dict[str, Quantity] = field(default_factory=dict)
    wall_time_s: float = 0.0
    figures: list[str] = field(default_factory=list)  # PNG files the case wrote (paths)

    def add(
        self,
        name: str,
        value: float,
        reference: float,
        tolerance: float | None = None,
        note: str = "",
    ) -> Quantity:
        q = Quantity(float(value), float(reference), tolerance, note)
        self.quantities[name] = q
        return q

    @property
    def passed(self) -> bool:
        """True if every judged quantity passed."""
        return all(q.passed is not False for q in self.quantities.values())

    def to_dict(self) -> dict[str, Any]:
        return {
            "case": self.case,
            "parameters": self.parameters,
            "quantities": {k: q.to_dict() for k, q in self.quantities.items()},
            "wall_time_s": self.wall_time_s,
            "pass": self.passed,
        }

    def write_json(self, path: str) -> None:
        write_json_atomic(path, self.to_dict())


def write_json_atomic(path: str, data: Any) -> None:
    """Write JSON via a temporary file in the same folder and an atomic rename."""
    folder = os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=".tmp-", suffix=".json")
    try:
        with os.fdopen(fd, "w") as fh:
            json.dump(data, fh, indent=2)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def format_table(results: list[CaseResult]) -> str:
    """A Markdown table: case, quantity, model, reference, error, target, pass."""
    rows = [
        "| case | quantity | model | reference | error | target | pass |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in results:
        for name, q in r.quantities.items():
            target = "info" if q.tolerance is None else _fraction(q.tolerance)
            verdict = {None: "–", True: "yes", False: "**NO**"}[q.passed]
            rows.append(
                f"| {r.case} | {name} | {q.value:.6g} | {q.reference:.6g} | "
                f"{_fraction(q.rel_error)} | {target} | {verdict} |"
            )
    return "\n".join(rows)


def _fraction(x: float) -> str:
    """A relative error or tolerance: as a percentage, or in e-notation when tiny."""
    return f"{x:.3%}" if x >= 1e-4 else f"{x:.1e}"
