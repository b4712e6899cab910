"""Built-in validation cases, each checked against its analytical reference.

``CASES`` maps a case name to a function returning a :class:`~.report.CaseResult`; ``QUICK``
are the cases of the quick start (``lagfsi validate``: under 2 minutes on 2 cores, compile
included), ``lagfsi validate --full`` runs them all but the ``LONG`` ones, which run by name.
The references are in ``docs/validation.md``; the built-in case files in
:mod:`lagfsi.validation.cases`.
"""

from __future__ import annotations

from collections.abc import Callable

from . import cases
from .bar import compression, shear, tension
from .bending import bending
from .branching import branching
from .burst import vessel_burst
from .channel import poiseuille_open
from .cylinder import cylinder, cylinder_shedding
from .dambreak import dambreak
from .fluid import hydrostatic, poiseuille
from .fracture import fracture
from .gate import gate
from .gate_brittle import gate_brittle
from .hertz import hertz, hertz3d
from .hertz_study import hertz_study
from .kalthoff import kalthoff
from .patch import patch
from .plots import summary_figure
from .report import CaseResult, format_table, write_json_atomic
from .report_md import write_report, write_results
from .sneddon import sneddon
from .taylor_green import taylor_green
from .turek_hron import csm
from .turek_hron_fsi import turek_hron_fsi1, turek_hron_fsi2, turek_hron_fsi3
from .vessel import vessel

CASES: dict[str, Callable[[], CaseResult]] = {
    "tension": tension,
    "compression": compression,
    "shear": shear,
    "patch": patch,
    "hertz": hertz,
    "hertz3d": hertz3d,
    "hertz_study": hertz_study,
    "hydrostatic": hydrostatic,
    "dambreak": dambreak,
    "poiseuille": poiseuille,
    "poiseuille_open": poiseuille_open,
    "taylor_green": taylor_green,
    "cylinder": cylinder,
    "cylinder_shedding": cylinder_shedding,
    "vessel": vessel,
    "gate": gate,
    "bending": bending,
    "csm": csm,
    "turek_hron_fsi1": turek_hron_fsi1,
    "turek_hron_fsi2": turek_hron_fsi2,
    "turek_hron_fsi3": turek_hron_fsi3,
    "fracture": fracture,
    "branching": branching,
    "kalthoff": kalthoff,
    "sneddon": sneddon,
    "vessel_burst": vessel_burst,
    "gate_brittle": gate_brittle,
}

#: The quick start: one solid case of each kind (tension, shear, the patch test) and the
#: hydrostatic tank, a few seconds each once compiled.
QUICK = ("tension", "shear", "patch", "hydrostatic")
#: Cases of more than an hour on 2 cores, run by name only (not by ``--full``): Turek &
#: Hron's FSI2 (87 min measured) and FSI3 (2 h or more, estimated).
LONG = ("turek_hron_fsi2", "turek_hron_fsi3")

__all__ = [
    "CASES",
    "LONG",
    "QUICK",
    "CaseResult",
    "cases",
    "format_table",
    "run_case",
    "summary_figure",
    "write_json_atomic",
    "write_report",
    "write_results",
]


def run_case(name: str, out_dir: str | None = None) -> CaseResult:
    """Run one built-in case by name; cases that draw figures write them into ``out_dir``."""
    import inspect

    from ..errors import InputError

    if name not in CASES:
        raise InputError("case", name, f"one of {sorted(CASES)}")
    fn = CASES[name]
    if out_dir is not None and "out_dir" in inspect.signature(fn).parameters:
        return fn(out_dir=out_dir)
    return fn()
