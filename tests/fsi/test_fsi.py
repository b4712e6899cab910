"""Fluid–structure coupling: momentum, force transfer, multi-rate stepping, leaks, bad input.

References: Newton's third law (total momentum of fluid + solid constant to round-off), the
resultant of a uniform pressure on a circle (p times the chord), mass conservation of the
water in the deformed vessel (docs/validation.md §5), and the paper's vessel against §5.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import lagfsi as lf
from lagfsi.core.geometry import Disk
from lagfsi.errors import InputError, SimulationError
from lagfsi.fluid.builder import FluidBuilder
from lagfsi.fluid.liquid import WATER
from lagfsi.fluid.options import FluidOptions
from lagfsi.fsi.coupling import CouplingOptions
from lagfsi.fsi.simulation import CoupledSimulation
from lagfsi.validation.lame import paper_vessel, ring_builder, vessel_equilibrium
from lagfsi.validation.vessel import ATM, build_vessel, equilibrium_reference, solve_vessel

DX = 0.0234
N_IN, N_WALL = 8, 3


def small_vessel(method="wall", p0=1e6, velocity=None, plane="strain", shift=0.0, **kw):
    disk, ring = paper_vessel(DX, N_IN, N_WALL)
    solid = ring_builder(plane, DX, N_IN, N_WALL, layout="lattice").build()
    fb = FluidBuilder(2, DX, WATER)
    fb.add_fluid(disk, velocity=velocity, pressure=lambda x: np.full(len(x), p0), mass_at="initial")
    fluid = fb.build(
        FluidOptions(wall="adami" if method == "wall" else "lennard_jones", shift=shift),
        coupled=True,
    )
    opts = CouplingOptions(method=method, container=Disk((0, 0), ring.outer), **kw)
    return CoupledSimulation(solid, fluid, opts, log=None)


@pytest.mark.parametrize("method, guard", [("wall", False), ("repulsive", False), ("wall", True)])
def test_total_momentum_is_conserved_to_round_off(method, guard):
    # the water moves at 3 m/s to the right and hits the ring: momentum moves from the fluid
    # to the solid, the total stays (with guard_solid the guard's pushes too)
    kw = {"guard_solid": True} if guard else {}
    sim = small_vessel(method, velocity=(3.0, 0.0), **kw)
    p_start = sim.momentum()
    scale = float(np.sum(sim.fstate.mass[: sim.fluid.n_fluid]) * 3.0)
    sim.run(steps=200)
    nf = sim.fluid.n_fluid
    fluid_p = np.sum(sim.fstate.mass[:nf, None] * sim.fstate.v[:nf], axis=0)
    assert abs(fluid_p[0] - p_start[0]) > 1e-3 * scale  # momentum did move to the solid
    assert np.all(np.abs(sim.momentum() - p_start) < 1e-12 * scale)


def test_particle_shifting_in_a_coupled_run_moves_particles_not_momentum():
    plain = small_vessel("wall", velocity=(3.0, 0.0))
    shifted = small_vessel("wall", velocity=(3.0, 0.0), shift=8.0)
    p_start = shifted.momentum()
    scale = float(np.sum(shifted.fstate.mass[: shifted.fluid.n_fluid]) * 3.0)
    plain.run(steps=100)
    shifted.run(steps=100)
    assert np.all(np.abs(shifted.momentum() - p_start) < 1e-12 * scale)
    moved = shifted.fstate.fluid_fields()["x"] - plain.fstate.fluid_fields()["x"]
    assert np.abs(moved).max() > 1e-6 * DX  # the shift did act
    assert shifted.fstate.work_lam.shape == (shifted.fluid.n_fluid,)


def _right_half_force(n_in: int, p0: float) -> float:
    disk, ring = paper_vessel(DX, n_in, N_WALL)
    solid = ring_builder("strain", DX, n_in, N_WALL, layout="lattice").build()
    fb = FluidBuilder(2, DX, WATER)
    fb.add_fluid(disk, pressure=lambda x: np.full(len(x), p0), mass_at="initial")
    sim = CoupledSimulation(solid, fb.build(coupled=True), log=None)
    right = solid.X[:, 0] > 0
    assert np.all(np.abs(sim.f_solid.sum(axis=0)) < 1e-9 * p0 * n_in * DX)
    return float(np.sum(sim.f_solid[right, 0]))


def test_interface_force_is_the_pressure_resultant():
    # at rest at uniform pressure p, the water pushes the right half of the ring with p times
    # its height 2a (the chord; also the staircase of lattice cells' projected height). The
    # SPH sums over the staircase carry a lattice error that falls like dx/a: measured +3.2 %
    # at a = 8 dx, +1.5 % at the paper's 20 dx
    p0 = 1e6
    err = {n: _right_half_force(n, p0) / (p0 * 2 * n * DX) - 1 for n in (8, 16)}
    assert abs(err[8]) < 0.04
    assert abs(err[16]) < 0.6 * abs(err[8])


def test_substeps_and_the_printed_steps():
    lines = []
    disk, ring = paper_vessel(DX, N_IN, N_WALL)
    solid = ring_builder("strain", DX, N_IN, N_WALL, layout="lattice").build()
    fb = FluidBuilder(2, DX, WATER).add_fluid(disk)
    sim = CoupledSimulation(solid, fb.build(coupled=True), log=lines.append)
    assert sim.substeps == math.ceil(sim.dt / sim.dt_solid_max)
    assert sim.dt / sim.substeps <= sim.dt_solid_max
    assert sim.substeps >= 4  # steel's P-wave is 4x water's sound speed
    text = "\n".join(lines)
    assert "fluid step" in text and "solid step" in text
    assert small_vessel(substeps=9).substeps == 9


def test_held_interface_force_matches_a_fresh_evaluation():
    sim = small_vessel(velocity=(1.0, 0.5))
    sim.run(steps=5)
    st = sim.solid.state
    a_run = st.a.copy()
    sim.solid.forces(st, sim.held)
    assert np.allclose(a_run, st.a, rtol=0, atol=1e-9 * np.abs(st.a).max())


@pytest.fixture(scope="module")
def paper_vessel_10mpa():
    sim = build_vessel("strain", 10e6, layout="lattice")
    out = solve_vessel(sim)
    return out, equilibrium_reference(sim, 10e6, 20 * DX, 25 * DX)


def test_paper_vessel_pressure_at_10_MPa_against_section_5(paper_vessel_10mpa):
    out, ref = paper_vessel_10mpa
    assert out["converged"]
    assert out["p"] == pytest.approx(ref["p"], rel=0.02)
    assert ref["p"] == pytest.approx(
        vessel_equilibrium(20 * DX, 25 * DX, 10e6, WATER.K, 207e9, 0.3, "strain")[0]
    )


@pytest.mark.xfail(
    strict=True,
    reason="the paper's lattice ring is a staircase body, itself ~11 % more compliant than the "
    "circular ring of Lamé (finite elements of the lattice cells, tests/test_lame.py): u(a) "
    "comes out ~9 % high; the body-fitted (polar) vessel below meets the target",
)
def test_paper_vessel_displacement_at_10_MPa_against_section_5(paper_vessel_10mpa):
    out, ref = paper_vessel_10mpa
    assert out["u_inner"] == pytest.approx(ref["u_inner"], rel=0.02)


@pytest.fixture(scope="module")
def polar_vessel_10mpa():
    sim = build_vessel("strain", 10e6, layout="polar")
    out = solve_vessel(sim)
    return out, equilibrium_reference(sim, 10e6, 20 * DX, 25 * DX)


@pytest.mark.parametrize("quantity", ["p", "u_inner"])
def test_body_fitted_vessel_at_10_MPa_against_section_5(polar_vessel_10mpa, quantity):
    out, ref = polar_vessel_10mpa
    assert out["converged"]
    assert out[quantity] == pytest.approx(ref[quantity], rel=0.02)


@pytest.fixture(scope="module")
def polar_vessel_1atm():
    sim = build_vessel("strain", ATM, layout="polar")
    out = solve_vessel(sim)
    return out, equilibrium_reference(sim, ATM, 20 * DX, 25 * DX)


@pytest.mark.parametrize("quantity", ["p", "u_inner"])
def test_body_fitted_vessel_at_1_atm_against_section_5(polar_vessel_1atm, quantity):
    """The issue's 1-atm target (5 %) on the body-fitted vessel, its water packed (measured:
    p +0.40 %, u +0.05 %; unpacked, the polar water's pressure creeps 22 % low)."""
    out, ref = polar_vessel_1atm
    assert out["converged"]
    assert out[quantity] == pytest.approx(ref[quantity], rel=0.05)


def test_the_papers_repulsive_coupling_loses_the_pressure():
    # the paper's repulsion only acts inside r0 = dx, where the water starts: the water expands
    # into the gap until the repulsion holds it, and with K = 2.15 GPa a gap of 5e-4 dx already
    # costs ~1 atm. Shown side by side in `lagfsi validate vessel`; here: it is far below §5
    sim = small_vessel("repulsive", p0=ATM)
    solve_vessel(sim, max_steps=3000)
    a, b = N_IN * DX, (N_IN + N_WALL) * DX
    ref = equilibrium_reference(sim, ATM, a, b)
    p = float(np.mean(sim.fstate.p[: sim.fluid.n_fluid]))
    assert p < 0.5 * ref["p"]


def test_fluid_inside_the_solid_stops_the_run_and_rolls_back():
    sim = small_vessel()
    sim.run(steps=20)
    t_good = sim.t
    j = int(sim.solid.model.region("inner")[0])
    sim.fstate.x[0] = sim.solid.state.positions(sim.solid.model.X)[j] + 0.1 * DX
    sim.nlist.x_built = None  # force the rebuild that checks
    with pytest.raises(SimulationError, match="crossed into the solid") as exc:
        sim.run(steps=5)
    assert "rolled back" in str(exc.value)
    assert sim.t == t_good
    assert np.all(np.isfinite(sim.fstate.x))


def test_fluid_outside_the_vessel_is_a_leak():
    sim = small_vessel("repulsive")
    sim.fstate.x[3] = (2.0, 2.0)
    sim.nlist.x_built = None
    with pytest.raises(SimulationError, match="left the container"):
        sim.run(steps=2)


def test_bad_input_is_refused_with_the_field_named():
    disk, ring = paper_vessel(DX, N_IN, N_WALL)
    solid = ring_builder("strain", DX, N_IN, N_WALL, layout="lattice").build()
    fluid = FluidBuilder(2, DX, WATER).add_fluid(disk).build(coupled=True)
    with pytest.raises(InputError, match="coupling.method"):
        CouplingOptions(method="glue")
    with pytest.raises(InputError, match="coupling.substeps"):
        CouplingOptions(substeps=0)
    with pytest.raises(InputError, match="solid.dx"):
        CoupledSimulation(solid, FluidBuilder(2, 2 * DX, WATER).add_fluid(disk).build(), log=None)
    with pytest.raises(InputError, match="dt"):
        CoupledSimulation(solid, fluid, dt=1.0, log=None)
    walled = FluidBuilder(2, DX, WATER).add_fluid(disk).add_wall("box", lf.Box((1, 1), (2, 2)))
    with pytest.raises(InputError, match="coupling.method"):
        CoupledSimulation(solid, walled.build(coupled=True), CouplingOptions(method="repulsive"),
                          log=None)  # fmt: skip
    overlapping = FluidBuilder(2, DX, WATER).add_fluid(Disk((0, 0), ring.outer)).build(coupled=True)
    with pytest.raises(InputError, match="fluid"):
        CoupledSimulation(solid, overlapping, log=None)
    # a 2-D fluid built with the fluid-only default h (2 dx) is not coupled unasked
    with pytest.raises(InputError, match="fluid.h_dx.*coupled=True"):
        CoupledSimulation(solid, FluidBuilder(2, DX, WATER).add_fluid(disk).build(), log=None)
    explicit = FluidBuilder(2, DX, WATER).add_fluid(disk).build(FluidOptions(h_dx=2.0))
    assert CoupledSimulation(solid, explicit, log=None).fluid.h == pytest.approx(2.0 * DX)


@pytest.mark.parametrize("method", ["wall", "repulsive"])
def test_3d_coupling_conserves_momentum(method):
    # a water ball moving at 2 m/s inside a steel spherical shell (3-D kernels and pair terms)
    from lagfsi.core.geometry import Annulus
    from lagfsi.solid.material import STEEL
    from lagfsi.solid.model import ModelBuilder

    dx, a, b = 0.02, 4 * 0.02, 6 * 0.02
    sb = ModelBuilder(3, dx)
    sb.add_body("shell", Annulus((0, 0, 0), a, b), STEEL)
    fb = FluidBuilder(3, dx, WATER)
    fb.add_fluid(Disk((0, 0, 0), a), velocity=(2.0, 0.0, 0.0))
    fluid = fb.build(FluidOptions(wall="adami" if method == "wall" else "lennard_jones"))
    sim = CoupledSimulation(sb.build(), fluid, CouplingOptions(method=method), log=None)
    p0 = sim.momentum()
    scale = float(np.sum(sim.fstate.mass[: sim.fluid.n_fluid]) * 2.0)
    sim.run(steps=60)
    nf = sim.fluid.n_fluid
    fluid_px = float(np.sum(sim.fstate.mass[:nf] * sim.fstate.v[:nf, 0]))
    assert abs(fluid_px - p0[0]) > 1e-3 * scale  # the shell took some of it
    assert np.all(np.abs(sim.momentum() - p0) < 1e-12 * scale)


def test_explicit_points_with_bad_volumes_are_refused():
    import lagfsi as lf

    pts = np.array([[0.0, 0.0], [DX, 0.0]])
    b = lf.ModelBuilder(2, DX)
    with pytest.raises(InputError, match=r"body\[ring\].volume"):
        b.add_points("ring", pts, lf.STEEL, volume=[DX * DX])
    with pytest.raises(InputError, match=r"body\[ring\].volume"):
        b.add_points("ring", pts, lf.STEEL, volume=[DX * DX, 5 * DX * DX])
    fb = FluidBuilder(2, DX, WATER)
    with pytest.raises(InputError, match="fluid.volume"):
        fb.add_fluid_points(pts, volume=[DX * DX, 0.1 * DX * DX])
    with pytest.raises(InputError, match="fluid.mass_at"):
        fb.add_fluid_points(pts, mass_at="later")


def test_the_solid_guard_pushes_a_fluid_particle_off_the_solid_and_back_on_it():
    sim = small_vessel("wall", guard_solid=True)
    fs = sim.fstate
    nf, first = fs.n_fluid, sim.first_solid
    # put fluid particle 0 a quarter spacing from solid particle 0, moving at it
    fs.x[0] = fs.x[first] + np.array([0.25 * DX, 0.0])
    fs.v[0] = np.array([-1.0, 0.0])
    sim.nlist.update(fs, force=True)
    base = small_vessel("wall")
    base.fstate = fs.copy()
    base.nlist.update(base.fstate, force=True)
    sim._rates(sim.dt)
    base._rates(base.dt)
    i = int(np.flatnonzero(sim.fstate.ids == 0)[0])
    j = int(np.flatnonzero(base.fstate.ids == 0)[0])
    push = sim.fstate.a[i] - base.fstate.a[j]
    assert push[0] > 0.0  # away from the solid particle, along +x
    gained = np.sum(sim.f_solid - base.f_solid, axis=0)
    assert gained == pytest.approx(-sim.fstate.mass[i] * push, rel=1e-9, abs=1e-9)
    assert nf == sim.fstate.n_fluid
