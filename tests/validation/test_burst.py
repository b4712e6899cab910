"""The paper's vessel bursts (lagfsi.validation.burst, docs/validation.md §15): the Lamé
burst pressure, the initial pressure that leads to it and the pumped run's quasi-static
reference, from the formulas; the whole case (the sweep, and the pumped run on past the
burst) in the slow tier."""

import numpy as np
import pytest

from lagfsi.fluid import WATER
from lagfsi.validation.burst import BREAKABLE_STEEL, A, B, initial_for, lame_burst, vessel_burst
from lagfsi.validation.burst_run import QuasiStatic
from lagfsi.validation.lame import vessel_equilibrium


def test_lames_burst_pressure_puts_the_hoop_strain_at_the_inner_wall_on_the_criterion():
    s0 = 1.5e-3
    p = lame_burst(s0)
    E, nu = BREAKABLE_STEEL.E, BREAKABLE_STEEL.nu
    # plane strain: eps_theta = ((1 - nu^2) sigma_theta - nu (1 + nu) sigma_r) / E at r = a
    s_t, s_r = p * (B**2 + A**2) / (B**2 - A**2), -p
    eps = ((1 - nu**2) * s_t - nu * (1 + nu) * s_r) / E
    assert eps == pytest.approx(s0, rel=1e-12)


def test_the_initial_pressure_relaxes_to_the_wanted_equilibrium():
    # the water expands as the ring does: from initial_for(p) the coupled equilibrium is p
    for p_eq in (1e6, 5e7):
        p0 = initial_for(p_eq)
        assert p0 > p_eq
        p = vessel_equilibrium(A, B, p0, WATER.K, BREAKABLE_STEEL.E, BREAKABLE_STEEL.nu)[0]
        assert p == pytest.approx(p_eq, rel=1e-10)


def test_the_pumped_reference_is_the_coupled_equilibrium_of_the_mass_pumped_in():
    qs = QuasiStatic(A, B, BREAKABLE_STEEL.E, BREAKABLE_STEEL.nu)
    # the same relation as §5's: the water of a vessel filled at p0 relaxes to p
    p0 = 3e7
    p = vessel_equilibrium(A, B, p0, WATER.K, BREAKABLE_STEEL.E, BREAKABLE_STEEL.nu)[0]
    m0 = WATER.rho0 * (1 + p0 / WATER.K) * np.pi * A**2
    assert qs.pressure(m0) == pytest.approx(p, rel=1e-8)
    assert qs.mass(qs.pressure(1.01 * m0)) == pytest.approx(1.01 * m0, rel=1e-12)


@pytest.mark.slow
def test_the_vessel_bursts_where_lame_meets_the_criterion():
    res = vessel_burst()
    q = res.quantities
    assert q["criterion.polar"].passed and q["sweep.burst_pressure"].passed
    # pumped past the burst: on the quasi-static curve before it, bursting at p*, the water out
    assert q["pumped.follows_equilibrium"].passed and q["pumped.burst_pressure"].passed
    assert q["pumped.water_escaped"].value > 0.02
    assert q["pumped.water_mass"].value == pytest.approx(q["pumped.water_mass"].reference, rel=1e-9)
    assert np.isfinite(q["criterion.lattice"].value)
