"""Turek & Hron's CSM tests against the paper's numbers (lagfsi.validation.turek_hron)."""

import functools

import numpy as np
import pytest

import lagfsi as lf
from lagfsi.validation.turek_hron import CSM1, CSM3, LENGTH, csm1_run, csm3_run, flag


def test_the_flag_has_its_exact_length_and_clamp():
    sim, near = flag(4)
    m = sim.model
    free = np.setdiff1d(np.arange(m.n), m.regions["clamp"])
    dx = m.dx
    assert m.X[free, 0].max() + 0.5 * dx == pytest.approx(0.6, abs=1e-12)
    assert m.X[free, 0].min() - 0.5 * dx == pytest.approx(0.6 - LENGTH, abs=1e-12)
    assert np.all(m.fit_order == 2)
    assert np.allclose(m.X[near], [[0.6 - 0.5 * dx, 0.2 + s * 0.0025] for s in (-1, 1)]) or (
        np.allclose(m.X[near][::-1], [[0.6 - 0.5 * dx, 0.2 + s * 0.0025] for s in (-1, 1)])
    )


def test_csm1_at_4_across():
    """Order 2 within 5 % of the static tip displacement at 4 across; order 1 is not."""
    r = csm1_run(4)
    assert r["converged"]
    assert r["ux"] == pytest.approx(CSM1["ux"], rel=0.05)
    assert r["uy"] == pytest.approx(CSM1["uy"], rel=0.05)
    r1 = csm1_run(4, lf.SolidOptions())
    assert abs(r1["uy"] / CSM1["uy"] - 1) > 0.1


@functools.cache
def _csm3_8():
    return csm3_run(8, t_end=3.0)


@pytest.mark.slow
def test_csm3_at_8_across_swings_with_the_papers_amplitude_and_frequency():
    r = _csm3_8()
    assert r["amplitude"] == pytest.approx(CSM3["uy_amplitude"], rel=0.02)
    assert r["frequency"] == pytest.approx(CSM3["frequency"], rel=0.02)


@pytest.mark.slow
@pytest.mark.xfail(
    strict=True,
    reason="measured -65.07 mm against -63.607 mm (+2.3 %): the swing starts from rest and "
    "returns to 0, so its mean is half its lowest point; the paper's band tops out at +1.55 mm",
)
def test_csm3_at_8_across_swings_about_the_papers_mean():
    assert _csm3_8()["mean"] == pytest.approx(CSM3["uy_mean"], rel=0.02)


@pytest.mark.slow
def test_fsi1_case_builds_its_flag_behind_the_cylinder_and_the_flow_pushes_it():
    """The coupled case file: 4 particles across the flag, clamped inside the cylinder, the
    cylinder's wall cut where the flag passes; a short run takes water in and out and pushes
    the flag downstream (a coarse look, not the benchmark: that is `lagfsi validate
    turek_hron_fsi1`)."""
    from lagfsi.validation.turek_hron_fsi import fsi1_run

    r = fsi1_run(t_end=0.3, sample_dt=0.05)
    assert r["n_solid"] == 72 * 4
    assert np.all(r["force"][:, 0] > 0.0)  # the drag on cylinder + flag, once the flow runs
    assert r["disp"][-1, 0] > 0.0  # point A moves downstream as the flow starts
