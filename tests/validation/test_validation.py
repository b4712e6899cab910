"""The paper's solid cases against their analytical references (docs/validation.md §1–2).

Each judged quantity of each case is its own test, failing when its target is missed.
"""

import functools

import pytest

from lagfsi.solid.model import SolidOptions
from lagfsi.validation import CASES
from lagfsi.validation.bar import bar_run
from lagfsi.validation.patch import patch_run

TARGETS = {
    "tension": [
        "sigma_axial",
        "reaction",
        "nu_eff",
        "refined_10x22x10.sigma_axial",
        "refined_10x22x10.nu_eff",
        "pair_bond.nu_extrapolated",
        "pair_bond.sigma_extrapolated",
    ],
    "compression": ["sigma_axial", "reaction", "nu_eff", "pair_bond.nu_extrapolated"],
    "shear": ["tau"],
    "patch": [
        f"{p}.nu={nu}.{s}"
        for p in ("3d", "strain", "stress")
        for nu in (0.0, 0.25, 0.3, 0.45)
        for s in ("linear", "svk")
    ],
}


@functools.cache
def _result(case):
    return CASES[case]()


@pytest.mark.parametrize("case,quantity", [(c, q) for c, qs in TARGETS.items() for q in qs])
def test_target_met(case, quantity):
    q = _result(case).quantities[quantity]
    assert q.tolerance is not None
    assert q.rel_error <= q.tolerance, f"{case}.{quantity}: {q.value} vs {q.reference} ({q.note})"


def test_tension_targets_are_the_issues():
    qs = _result("tension").quantities
    assert qs["sigma_axial"].tolerance == 0.005 and qs["nu_eff"].tolerance == 0.01
    assert qs["sigma_axial"].reference == pytest.approx(207e9 * 0.8566e-6 / (11 * 0.0234))


def test_pair_bond_cannot_reach_the_materials_poisson_ratio():
    """The paper-literal springs stay pinned at 1/4: far from nu = 0.3 however fine."""
    qs = _result("tension").quantities
    nu_inf = qs["pair_bond.nu_extrapolated"].value
    assert abs(nu_inf - 0.3) > 0.04
    assert qs["nu_eff"].rel_error < 0.01  # while the default model gets it


def test_pair_bond_fails_the_patch_test():
    """The patch test can fail: pair springs cannot carry Hooke's stress for nu = 0.3."""
    r = patch_run("3d", 0.3, options=SolidOptions(model="pair_bond", strain="linear"), tol=1e-9)
    assert r["error"] > 1e-2


def test_thin_grips_show_a_surface_error_that_shrinks_with_refinement():
    coarse = bar_run(grip_layers=1)
    fine = bar_run((10, 22, 10), 0.0117, grip_layers=1)
    e = lambda r: abs(r["nu_eff"] - 0.3)  # noqa: E731
    assert e(coarse) > 0.01 and e(fine) < 0.75 * e(coarse)


def test_every_case_reports_the_json_form():
    d = _result("shear").to_dict()
    assert set(d) >= {"case", "parameters", "quantities", "wall_time_s"}
    for q in d["quantities"].values():
        assert set(q) >= {"value", "reference", "rel_error", "tolerance", "pass"}
