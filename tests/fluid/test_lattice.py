"""The lattice instability under pressure (lagfsi.fluid.lattice): the linear analysis against
runs of the SPH equations, and the default h / dx stable where the old 1.5 dx was not."""

import math

import numpy as np
import pytest

from lagfsi.core import Box
from lagfsi.fluid import Fluid, FluidBuilder, FluidOptions, FluidSimulation
from lagfsi.fluid.lattice import growth_rate, lattice_lambda
from lagfsi.fluid.options import DEFAULT_H_DX

P0 = 1000.0  # Pa, a 10 cm water column's floor
C0 = 10.0  # m/s


def _box_kinetic_energy(h_dx, dim=2, n=20, t_end=0.8, **options):
    """A periodic box of n^dim particles (dx = 1 cm) at uniform pressure P0, nudged by random
    velocities of 1e-5 m/s: its kinetic energy [J] every 0.1 s."""
    dx = 0.01
    b = FluidBuilder(dim, dx, Fluid(rho0=1000.0, c0=C0))
    b.add_fluid(Box((0.0,) * dim, (n * dx,) * dim), pressure=lambda X: np.full(len(X), P0))
    for a in range(dim):
        b.set_periodic(a, 0.0, n * dx)
    model = b.build(FluidOptions(h_dx=h_dx, **options))
    sim = FluidSimulation(model, log=None)
    nf = model.n_fluid
    sim.state.v[:nf] += 1e-5 * np.random.default_rng(0).standard_normal((nf, dim))
    out = []
    for k in range(round(t_end / 0.1)):
        sim.run(t_end=0.1 * (k + 1))
        out.append(0.5 * np.sum(sim.state.mass[:nf, None] * sim.state.v[:nf] ** 2))
    return np.array(out)


@pytest.mark.parametrize("dim", [2, 3])
def test_the_default_h_is_stable_and_1p5_dx_is_not(dim):
    assert lattice_lambda("wendland_c2", DEFAULT_H_DX[dim], dim)[0] >= 0.0
    assert lattice_lambda("wendland_c2", 1.5, dim)[0] < -1e-3


def test_an_unstable_lattice_grows_at_the_analysed_rate():
    # no viscosity and no diffusion: the mode's growth is the analysis' sigma alone
    # (the box's own wave vectors; fitted over 0.6-1 s, once the fastest modes lead: measured
    # 7 % below the analysis, the next modes' share)
    ke = _box_kinetic_energy(1.5, t_end=1.0, alpha=0.0, delta=0.0)
    sigma = growth_rate("wendland_c2", 1.5, 2, P0 / 1000.0, 0.01, box=20)
    measured = 0.5 * np.polyfit(0.1 * np.arange(6, 11), np.log(ke[5:10]), 1)[0]  # amplitude rate
    assert ke[-1] > 1e3 * ke[0]
    assert measured == pytest.approx(sigma, rel=0.1)


def test_a_stable_lattice_under_the_same_pressure_settles_where_the_old_default_grows():
    # default dissipation (undamped WCSPH has slow growing noise of its own, 10x in 0.8 s)
    settles, grows = _box_kinetic_energy(None), _box_kinetic_energy(1.5)
    assert settles[-1] < settles[0]
    assert grows[-1] > 1e3 * grows[0]


@pytest.mark.slow  # 43 s; the fast tier keeps the 3-D lambda check of the defaults
def test_the_3d_default_is_stable_where_1p5_dx_grows():
    grows = _box_kinetic_energy(1.5, dim=3, n=12, t_end=0.6)
    settles = _box_kinetic_energy(None, dim=3, n=12, t_end=0.6)
    assert grows[-1] > 30 * grows[0]
    assert settles[-1] < settles[0]


def _still_tank_energy(h_dx):
    """A shallow tank (1 m x 10 cm, dx = 1 cm) at rest from a hydrostatic start: the fluid's
    kinetic energy over rho g H^2 L at 0.2 s and at 1 s."""
    L, H, dx, g = 1.0, 0.1, 0.01, 9.81
    b = FluidBuilder(2, dx, Fluid(rho0=1000.0, c0=10 * math.sqrt(g * H)), gravity=[0.0, -g])
    b.add_fluid(Box((0.0, 0.0), (L, H)), pressure=lambda X: 1000.0 * g * (H - X[:, 1]))
    b.add_tank((0.0, 0.0), (L, H + 0.05))
    model = b.build(FluidOptions(h_dx=h_dx))
    sim = FluidSimulation(model, log=None)
    nf, out = model.n_fluid, []
    for t in (0.2, 1.0):
        sim.run(t_end=t)
        out.append(0.5 * np.sum(sim.state.mass[:nf, None] * sim.state.v[:nf] ** 2))
    return np.array(out) / (1000.0 * g * H * H * L)


def test_a_shallow_still_tank_settles_at_the_default_h():
    # the defect this guards: at h = 1.5 dx the bottom rows slid along the floor and the
    # kinetic energy grew tenfold between 0.2 and 1 s (seeded at the side walls)
    early, late = _still_tank_energy(None)
    assert late < early


def test_the_still_tank_check_sees_the_old_default():
    early, late = _still_tank_energy(1.5)
    assert late > 3 * early


def _standing_wave_energy(h_dx):
    """The independent check that found the defect: a linear standing wave (amplitude 2 mm,
    one wavelength in the same shallow tank, kH = 0.63) started at its velocity peak; its
    kinetic energy over the start's at half a period and at one period."""
    L, H, dx, g, A = 1.0, 0.1, 0.01, 9.81, 0.002
    k = 2 * math.pi / L
    om = math.sqrt(g * k * math.tanh(k * H))
    T = 2 * math.pi / om

    def velocity(X):
        fac = A * om / math.sinh(k * H)
        u = fac * np.sin(k * X[:, 0]) * np.cosh(k * X[:, 1])
        return np.stack([u, -fac * np.cos(k * X[:, 0]) * np.sinh(k * X[:, 1])], 1)

    b = FluidBuilder(2, dx, Fluid(rho0=1000.0, c0=10 * math.sqrt(g * H)), gravity=[0.0, -g])
    b.add_fluid(Box((0.0, 0.0), (L, H)), velocity=velocity,
                pressure=lambda X: 1000.0 * g * (H - X[:, 1]))  # fmt: skip
    b.add_tank((0.0, 0.0), (L, H + 0.05))
    model = b.build(FluidOptions(h_dx=h_dx))
    sim = FluidSimulation(model, log=None)
    nf = model.n_fluid

    def energy():
        return 0.5 * np.sum(sim.state.mass[:nf, None] * sim.state.v[:nf] ** 2)

    e0, out = energy(), []
    for t in (0.5 * T, T):
        sim.run(t_end=t)
        out.append(energy() / e0)
    return out


def test_a_small_standing_wave_only_loses_energy_at_the_default_h():
    # measured 0.96 and 0.92 (artificial viscosity); at 1.5 dx 1.20 at half a period
    half, one = _standing_wave_energy(None)
    assert half < 1.0 and one < half


def test_the_wave_check_sees_the_old_default():
    assert _standing_wave_energy(1.5)[0] > 1.05
