"""WCSPH kernels, walls and the fluid run loop: exact properties and clear errors."""

import math

import numba
import numpy as np
import pytest

from lagfsi.core.geometry import Box, Disk, fill
from lagfsi.core.kernels import kernel_w
from lagfsi.core.neighbors import brute_force_csr_periodic, neighbor_csr_periodic
from lagfsi.errors import InputError, SimulationError
from lagfsi.fluid.builder import FluidBuilder
from lagfsi.fluid.liquid import WATER, Fluid, eos_density, eos_pressure
from lagfsi.fluid.model import FluidState
from lagfsi.fluid.options import FluidOptions
from lagfsi.fluid.simulation import FluidSimulation
from lagfsi.fluid.step import VerletList, fluid_rates, time_step_limits
from lagfsi.fluid.walls import find_leaks, lj_factor

G = 9.81
FLUID = Fluid(rho0=1000.0, c0=20.0, nu=1e-6, name="test water")


def _rates(model, x=None, v=None, rho=None):
    """State at the model's start (or the given fluid x, v, rho) with every rate evaluated."""
    s = FluidState.initial(model)
    nf = model.n_fluid
    if x is not None:
        s.x[:nf] = x
    if v is not None:
        s.v[:nf] = v
    if rho is not None:
        s.rho[:nf] = rho
    nl = VerletList(model)
    nl.update(s, force=True)
    fluid_rates(model, s, nl)
    return s


def _block(n=12, dim=2, options=None, walls=False, fluid=FLUID, gravity=None):
    dx = 0.01
    b = FluidBuilder(dim, dx, fluid, gravity=gravity)
    b.add_fluid(Box((0.0,) * dim, (n * dx,) * dim))
    if walls:
        b.add_tank((0.0,) * dim, (n * dx,) * (dim - 1) + (1.5 * n * dx,))
    return b.build(options or FluidOptions())


# --- equation of state ------------------------------------------------------------------------


def test_linear_eos_is_the_real_bulk_modulus():
    assert WATER.c0 == pytest.approx(1466.3, abs=0.1)  # sqrt(2.15e9 / 1000)
    assert WATER.pressure(1000.0) == 0.0
    assert WATER.pressure(1001.0) == pytest.approx(2.15e9 * 1e-3)
    p = np.array([-5e4, 0.0, 101325.0, 1e7])
    assert np.allclose(WATER.pressure(WATER.density(p)), p, rtol=1e-12, atol=1e-6)


def test_tait_eos_and_background():
    f = Fluid(rho0=1000.0, c0=30.0, eos="tait", gamma=7.0, p_background=500.0)
    B = 1000.0 * 30.0**2 / 7.0
    assert f.pressure(1010.0) == pytest.approx(B * (1.01**7 - 1) + 500.0)
    assert f.pressure(1000.0) == pytest.approx(500.0)
    assert f.density(f.pressure(1003.0)) == pytest.approx(1003.0)
    assert f.sound_speed(1010.0) == pytest.approx(30.0 * 1.01**3)
    # the numba scalars agree with the numpy forms
    args = f.eos_params[0], f.K, f.gamma, f.p_background, 1
    assert eos_pressure(1010.0, *args) == pytest.approx(f.pressure(1010.0), rel=1e-14)
    assert eos_density(f.pressure(1010.0), *args) == pytest.approx(1010.0, rel=1e-14)


# --- continuity, momentum, summation ------------------------------------------------------------


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("diffusion", ["antuono", "molteni"])
def test_uniform_translation_and_rotation_do_not_change_density(dim, diffusion):
    model = _block(n=8 if dim == 2 else 5, dim=dim, options=FluidOptions(diffusion=diffusion))
    x = model.x_init
    s = _rates(model, v=np.tile([0.3, -0.2, 0.1][:dim], (model.n_fluid, 1)))
    assert np.max(np.abs(s.drho)) < 1e-9 * 1000.0
    omega = np.zeros((model.n_fluid, dim))
    c = x - x.mean(axis=0)
    omega[:, 0], omega[:, 1] = -2.0 * c[:, 1], 2.0 * c[:, 0]  # rigid rotation about z
    s = _rates(model, v=omega)
    assert np.max(np.abs(s.drho)) < 1e-9 * 1000.0


def test_linear_density_field_has_no_antuono_diffusion_but_molteni_does():
    """The Antuono term vanishes for a linear (hydrostatic) density even at cut kernels."""
    rho = lambda x: 1000.0 * (1.0 + 0.01 * x[:, 1] / 0.12)  # noqa: E731
    ant = _block(options=FluidOptions(diffusion="antuono", alpha=0.0))
    mol = _block(options=FluidOptions(diffusion="molteni", alpha=0.0))
    # at rest the continuity term is zero: what is left is the diffusion
    s_a = _rates(ant, rho=rho(ant.x_init))
    s_m = _rates(mol, rho=rho(mol.x_init))
    assert np.max(np.abs(s_a.drho)) < 1e-9
    assert np.max(np.abs(s_m.drho)) > 1e-3  # the free surfaces cut the Molteni sum


@pytest.mark.parametrize("viscosity", ["artificial", "laminar", "both"])
def test_pair_forces_conserve_momentum(viscosity):
    rng = np.random.default_rng(3)
    model = _block(n=10, options=FluidOptions(viscosity=viscosity, alpha=0.5))
    nf = model.n_fluid
    x = model.x_init + rng.normal(0, 0.002, (nf, 2))
    v = rng.normal(0, 0.5, (nf, 2))
    rho = 1000.0 * (1 + rng.normal(0, 0.01, nf))
    s = _rates(model, x=x, v=v, rho=rho)
    force = np.sum(model.mass[:nf, None] * s.a, axis=0)
    scale = np.sum(model.mass[:nf, None] * np.abs(s.a), axis=0)
    assert np.all(np.abs(force) < 1e-12 * scale)
    assert scale.min() > 0


@pytest.mark.parametrize(
    "kernel,h_dx,tol", [("wendland_c2", 1.5, 6e-3), ("cubic_spline", 1.3, 3e-3)]
)
@pytest.mark.parametrize("dim", [2, 3])
def test_density_summation_of_a_lattice_is_rho0_in_the_interior(kernel, h_dx, tol, dim):
    """Away from the surface the sum is rho0 times the kernel's lattice quadrature of 1
    (computed here directly from the kernel), which is within ``tol`` of 1."""
    opts = FluidOptions(kernel=kernel, h_dx=h_dx, density="summation")
    n = 10 if dim == 2 else 8
    model = _block(n=n, dim=dim, options=opts)
    s = _rates(model)
    x, dx, h = s.x[: model.n_fluid], model.dx, model.h  # rows are re-sorted by cell
    interior = np.all((x > 3 * dx) & (x < (n - 3) * dx), axis=1)
    r = np.arange(-4, 5)
    grid = np.stack(np.meshgrid(*[r] * dim, indexing="ij"), -1).reshape(-1, dim) * dx
    kind = 0 if kernel == "cubic_spline" else 1
    quad = sum(kernel_w(kind, float(np.linalg.norm(q)), h, dim) for q in grid) * dx**dim
    assert np.allclose(s.rho[: model.n_fluid][interior], 1000.0 * quad, rtol=1e-12)
    assert abs(quad - 1.0) < tol


def test_gather_kernels_do_not_depend_on_thread_count():
    rng = np.random.default_rng(5)
    model = _block(n=14, walls=True, gravity=(0.0, -G))
    nf = model.n_fluid
    x = model.x_init + rng.normal(0, 0.001, (nf, 2))
    v = rng.normal(0, 0.3, (nf, 2))
    n0 = numba.get_num_threads()
    n_many = numba.config.NUMBA_NUM_THREADS  # all numba may use (the session runs one)
    try:
        numba.set_num_threads(1)
        one = _rates(model, x=x, v=v)
        numba.set_num_threads(n_many)
        many = _rates(model, x=x, v=v)
    finally:
        numba.set_num_threads(n0)
    assert np.array_equal(one.a, many.a) and np.array_equal(one.drho, many.drho)


def test_rollback_snapshot_leaves_out_the_work_arrays_and_continues_exactly():
    """The snapshot a run rolls back to keeps no work arrays (every step writes them before it
    reads them); restored, it continues bit for bit like the state it was taken from."""
    from lagfsi.fluid.simulation import FluidSimulation

    sim = FluidSimulation(_block(n=10, walls=True, gravity=(0.0, -G)), log=None)
    sim.run(steps=5)
    # a rollback rebuilds (and re-sorts) the neighbour list: so does the run it is compared with
    sim.nlist.update(sim.state, force=True)
    snap = sim.state.snapshot()
    assert all(getattr(snap, k).size == 0 for k in snap.WORK)
    assert snap.a.shape == sim.state.a.shape  # the last rates: needed by the next kick
    sim.run(steps=15)
    ahead = sim.state.copy()
    sim.state = snap.restored()
    sim.nlist.update(sim.state, force=True)
    sim.run(steps=15)
    for k in ("x", "v", "rho", "p", "a", "drho"):
        assert np.array_equal(getattr(sim.state, k), getattr(ahead, k)), k


# --- walls -----------------------------------------------------------------------------------


def test_adami_wall_pressure_extrapolates_hydrostatics():
    """With p_f = rho0 g (H - y_f) and rho_f = rho0, Adami's formula gives p_w = rho0 g (H - y_w)
    exactly at every floor particle that has fluid neighbours."""
    H = 0.12
    b = FluidBuilder(2, 0.01, FLUID, gravity=(0.0, -G))
    b.add_fluid(Box((0.0, 0.0), (0.2, H)))
    b.add_wall("floor", Box((-0.05, -0.04), (0.25, 0.0)))
    model = b.build(FluidOptions(alpha=0.0))
    s = FluidState.initial(model)
    nf = model.n_fluid
    nl = VerletList(model)
    nl.update(s, force=True)
    # a linear EOS with rho = rho0 and the hydrostatic p: set p through a huge K
    f = Fluid(rho0=1000.0, K=1e30)
    model.fluid = f
    s.rho[:nf] = 1000.0
    fluid_rates(model, s, nl)
    s.p[:nf] = 1000.0 * G * (H - s.x[:nf, 1])
    from lagfsi.fluid.walls import adami_wall_state

    rho0, K, gamma, p_b, kind = f.eos_params
    adami_wall_state(nf, s.x, s.v, s.rho, s.p, nl.offsets, nl.indices, model.period,
                     model.options.kernel_kind, model.h, model.gravity, model.wall_a, False,
                     rho0, K, gamma, p_b, kind, s.vt_wall)  # fmt: skip
    yw = s.x[nf:, 1]
    # wall particles well inside the fluid's span, with fluid within their support
    seen = (np.abs(s.x[nf:, 0] - 0.1) < 0.05) & (yw > -2 * model.h + 0.5 * model.dx)
    assert seen.sum() >= 10
    assert np.allclose(s.p[nf:][seen], 1000.0 * G * (H - yw[seen]), rtol=1e-12)


def test_lennard_jones_wall_is_the_papers_eq7():
    D, r0 = 4.0, 0.01
    for r in (0.004, 0.008, 0.0099):
        expect = D * ((r0 / r) ** 12 - (r0 / r) ** 4) / r**2
        assert lj_factor(r * r, r0, D) == pytest.approx(expect, rel=1e-13)
        assert lj_factor(r * r, r0, D) > 0  # repulsive only
    assert lj_factor(r0 * r0, r0, D) == 0.0 and lj_factor((1.5 * r0) ** 2, r0, D) == 0.0


def test_lennard_jones_wall_pushes_an_approaching_particle_back():
    b = FluidBuilder(2, 0.01, FLUID)
    b.add_fluid(Box((0.0, 0.0), (0.01, 0.01)), velocity=(0.0, -1.0))
    b.add_wall("floor", Box((-0.03, -0.03), (0.04, 0.0)))
    model = b.build(FluidOptions(wall="lennard_jones", lj_strength=100.0))
    sim = FluidSimulation(model, log=None)
    sim.run(t_end=0.02)
    assert sim.state.v[0, 1] > 0.0  # bounced
    assert sim.state.x[0, 1] > 0.0


def test_leak_detection_fires_and_names_where_and_when():
    """A particle shot at a wall far too fast for it crosses it: the run stops, says where and
    when, and rolls back to a state with no leak."""
    b = FluidBuilder(2, 0.01, Fluid(rho0=1000.0, c0=500.0))
    # one particle at x = 0, between two columns of wall particles
    b.add_fluid(Box((-0.005, 0.0), (0.005, 0.01)), velocity=(0.0, -50.0))
    b.add_wall("floor", Box((-0.03, -0.03), (0.04, 0.0)))
    model = b.build(FluidOptions(wall="lennard_jones", lj_strength=1e-6))
    sim = FluidSimulation(model, log=None)
    with pytest.raises(SimulationError, match=r"crossed a wall.*'floor' at t = [0-9.e-]+ s") as e:
        sim.run(t_end=0.01)
    assert "rolled back" in str(e.value)
    idx, _ = find_leaks(sim.state.x[:1], model.wall_shapes, 0.5 * model.dx)
    assert idx.size == 0


def test_find_leaks_depth():
    shapes = [Box((-0.03, -0.03), (0.1, 0.0)), Box((-0.03, 0.0), (0.0, 0.1))]
    pts = np.array([[0.05, 0.01], [0.05, -0.001], [0.05, -0.02], [-0.02, 0.002], [0.2, 0.2]])
    idx, which = find_leaks(pts, shapes, 0.005)
    assert idx.tolist() == [2, 3] and which.tolist() == [0, 1]  # the corner counts too
    idx, _ = find_leaks(pts, shapes)
    assert idx.tolist() == [1, 2, 3]


def _disk_wall(dx: float, centre) -> object:
    """A fluid model with a wall disk of radius 0.05 m at ``centre`` on the lattice."""
    b = FluidBuilder(2, dx, FLUID)
    b.add_fluid(Box((0.0, 0.0), (0.1, 0.1)))
    b.add_wall("cylinder", Disk(tuple(centre), 0.05))
    return b.build(FluidOptions(), coupled=False)


def test_a_notch_of_a_staircase_wall_is_not_a_leak():
    """A disk of wall particles on the lattice is a staircase: a particle pressed into one of
    its notches is inside the disk by 0.45 dx but in no wall particle's cell, 0.71 dx from the
    nearest ones (the 2D-2 cylinder at h = 2 dx); one that has passed a wall particle's centre
    is a leak. Brute force: a point is in a cell when it is within dx/2 of its centre in every
    axis."""
    dx, c = 0.01, np.array([0.2, 0.2])
    model = _disk_wall(dx, c)
    W = model.wall_x
    notch = np.array([0.179439, 0.159434])  # where the 2D-2 run stopped: 0.45 dx inside
    assert np.linalg.norm(notch - c) < 0.05 - 0.4 * dx
    assert np.min(np.linalg.norm(W - notch, axis=1)) > 0.7 * dx
    deep = W[np.argmin(np.linalg.norm(W - c - [0.0, -0.03], axis=1))]  # a wall particle
    pts = np.array([notch, deep, deep + [0.3 * dx, 0.0]])
    shapes = model.wall_shapes
    # the shape alone: the notch is 0.45 dx inside, short of dx/2 along the diagonal out
    assert find_leaks(pts, shapes, 0.5 * dx)[0].tolist() == [1, 2]
    assert find_leaks(pts, shapes, 0.5 * dx, W, dx)[0].tolist() == [1, 2]
    in_cells = [np.any(np.all(np.abs(W - q) <= 0.5 * dx, axis=1)) for q in pts]
    assert in_cells == [False, True, True]


def test_the_inner_corner_of_an_l_shaped_notch_is_not_a_leak():
    """Where the staircase of a disk misses one cell of a 2 x 2 block, a particle at the
    notch's inner corner touches the three cells around it (0.71 dx from their particles:
    where the wall guard lets go) and each point dx/2 from it along an axis lands in one of
    them; it has not passed a wall particle (the 2D-2 cylinder's wake at t = 3.80 s stopped on
    one). A particle dx/2 past a flat wall's face is still a leak."""
    dx, c = 0.01, np.array([0.2, 0.2])
    model = _disk_wall(dx, c)
    W = model.wall_x
    corner = np.array([0.21997623, 0.16000563])  # where that run stopped
    near = np.sort(np.linalg.norm(W - corner, axis=1))[:4]
    assert near[:3] == pytest.approx(np.sqrt(0.5) * dx, rel=1e-2) and near[3] > 1.5 * dx
    assert np.linalg.norm(corner - c) < 0.05 - 0.5 * dx  # past the shape's face by dx/2
    assert find_leaks(corner[None], model.wall_shapes, 0.5 * dx)[0].size == 1  # the shape's
    assert find_leaks(corner[None], model.wall_shapes, 0.5 * dx, W, dx)[0].size == 0
    floor = [Box((0.0, -0.03), (0.1, 0.0))]
    Wf = fill(floor[0], dx)
    past = np.array([[0.05, -0.0051], [0.0451, -0.0051], [0.05, -0.0049]])
    assert find_leaks(past, floor, 0.5 * dx, Wf, dx)[0].tolist() == [0, 1]


def test_leak_cells_wrap_across_a_periodic_axis():
    shapes = [Box((-0.1, -0.03), (1.1, 0.0))]
    W = np.array([[0.005, -0.005], [0.995, -0.005]])  # the floor's two end cells, period 1 m
    period = np.array([1.0, 0.0])
    pts = np.array([[0.0002, -0.005], [0.9998, -0.005]])
    got = find_leaks(pts, shapes, 0.004, W, 0.01, period)[0]
    assert got.tolist() == [0, 1]
    assert find_leaks(pts, shapes, 0.004, W, 0.01)[0].tolist() == []  # no wrap: outside


# --- periodic neighbours ------------------------------------------------------------------------


@pytest.mark.parametrize("dim", [2, 3])
def test_periodic_neighbours_match_brute_force(dim):
    rng = np.random.default_rng(dim)
    period = np.array([1.0, 0.0, 0.7][:dim])
    x = rng.random((800, dim)) * np.where(period > 0, period, 0.8)
    x[:20, 0] += 1.0  # outside the box: wrapped for the search
    for radius in (0.05, 0.2):
        got = neighbor_csr_periodic(x, radius, np.zeros(dim), period)
        ref = brute_force_csr_periodic(x, radius, period)
        assert np.array_equal(got[0], ref[0]) and np.array_equal(got[1], ref[1])


def test_periodic_box_too_short_is_refused():
    with pytest.raises(InputError, match="3 search radii"):
        neighbor_csr_periodic(np.zeros((3, 2)), 0.4, [0, 0], [1.0, 0])


# --- time step, run loop ---------------------------------------------------------------------


def test_time_step_limits():
    model = _block(options=FluidOptions(viscosity="laminar"), gravity=(0.0, -G))
    s = _rates(model)
    lim = time_step_limits(model, s)
    h = model.h
    assert lim["acoustic"] == pytest.approx(0.25 * h / 20.0)
    assert lim["viscous"] == pytest.approx(0.125 * h * h / 1e-6)
    amax = float(np.max(np.linalg.norm(s.a, axis=1)))
    assert lim["force"] == pytest.approx(0.25 * math.sqrt(h / amax))
    assert lim["dt"] == min(lim["acoustic"], lim["viscous"], lim["force"])


def test_results_come_back_in_builder_order_with_pressure():
    model = _block(n=6, walls=True, gravity=(0.0, -G))
    sim = FluidSimulation(model, log=None)
    sim.run(steps=30)
    f = sim.fields()
    assert f["x"].shape == (36, 2) and f["p"].shape == (36,) and f["v"].shape == (36, 2)
    assert np.max(np.abs(f["x"] - model.x_init)) < 0.3 * model.dx  # same particle, same slot
    assert np.allclose(f["p"], FLUID.pressure(f["rho"]))
    assert f["wall_p"].shape == (model.n_wall,)


def test_blow_up_is_caught_and_rolled_back():
    model = _block(n=6, walls=True, gravity=(0.0, -G))
    sim = FluidSimulation(model, log=None, check_every=5)
    sim.run(steps=10)
    t_good = sim.state.t
    sim.state.v[3, 0] = np.nan
    with pytest.raises(SimulationError, match="non-finite") as e:
        sim.run(steps=10)
    assert "rolled back" in str(e.value) and sim.state.t == pytest.approx(t_good)
    assert np.all(np.isfinite(sim.state.v))


# --- bad input -------------------------------------------------------------------------------


def test_bad_input_is_a_clear_error():
    with pytest.raises(InputError, match="exactly one of K"):
        Fluid(rho0=1000.0)
    with pytest.raises(InputError, match="c0"):
        Fluid(c0=-1.0)
    with pytest.raises(InputError, match="nu"):
        Fluid(c0=10.0, nu=-1e-6)
    with pytest.raises(InputError, match="eos"):
        Fluid(c0=10.0, eos="ideal")
    with pytest.raises(InputError, match="kernel"):
        FluidOptions(kernel="gaussian")
    with pytest.raises(InputError, match="wall"):
        FluidOptions(wall="mirror")
    with pytest.raises(InputError, match="h_dx"):
        FluidOptions(h_dx=5.0)
    with pytest.raises(InputError, match="cfl"):
        FluidOptions(cfl=0.9)
    with pytest.raises(InputError, match="dx"):
        FluidBuilder(2, -0.01, FLUID)
    with pytest.raises(InputError, match="gravity"):
        FluidBuilder(2, 0.01, FLUID, gravity=(0.0, -9.81, 0.0))
    with pytest.raises(InputError, match="at least one add_fluid"):
        FluidBuilder(2, 0.01, FLUID).build()
    b = FluidBuilder(2, 0.01, FLUID)
    b.add_fluid(Box((0.0, 0.0), (0.1, 0.1)))
    b.add_wall("w", Box((0.05, -0.03), (0.2, 0.05)))  # through the fluid
    with pytest.raises(InputError, match="overlap|outside the walls"):
        b.build()
    b = FluidBuilder(2, 0.01, FLUID)
    b.add_fluid(Box((0.0, 0.0), (0.1, 0.1)))
    b.add_wall("floor", Box((-0.03, -0.015), (0.13, 0.0)))  # 1.5 dx: a row on its face
    with pytest.warns(
        UserWarning, match=r"wall\[floor\].shape is 0.015 m thick.*1.5 dx.*\+0.50 dx"
    ):
        model = b.build()
    assert np.max(model.wall_x[:, 1]) == pytest.approx(0.0, abs=1e-12)  # what it warns of
    b = FluidBuilder(2, 0.01, FLUID)
    b.add_fluid(Disk((0.0, 0.0), 0.05))
    with pytest.raises(InputError, match="dt"):
        FluidSimulation(b.build(), dt=1.0, log=None)
    sim = FluidSimulation(b.build(), log=None)
    with pytest.raises(InputError, match="exactly one"):
        sim.run()
    with pytest.raises(InputError, match="damping"):
        sim.run(steps=1, damping=-1.0)


# --- options and 3-D, end to end -------------------------------------------------------------


def _small_dambreak(options, dim=2, n=8):
    a = n * 0.01
    b = FluidBuilder(dim, 0.01, Fluid(rho0=1000.0, c0=10 * math.sqrt(2 * G * 2 * a)),
                     gravity=(0.0,) * (dim - 1) + (-G,))  # fmt: skip
    lo = (0.0,) * dim
    b.add_fluid(Box(lo, (a,) * (dim - 1) + (2 * a,)))
    b.add_tank(lo, (2 * a,) * (dim - 1) + (3 * a,))
    return b.build(options)


@pytest.mark.parametrize(
    "opts",
    [
        dict(density="summation", clamp_pressure=True),
        dict(kernel="cubic_spline", h_dx=1.3),
        dict(diffusion="molteni"),
        dict(viscosity="both", wall_viscosity="no_slip"),
        dict(wall="lennard_jones"),
    ],
    ids=lambda d: ",".join(f"{k}={v}" for k, v in d.items()),
)
def test_every_option_runs_a_small_dam_break(opts):
    model = _small_dambreak(FluidOptions(**opts))
    sim = FluidSimulation(model, log=None)
    sim.run(t_end=0.05)
    f = sim.fields()
    assert np.all(np.isfinite(f["x"])) and np.all(np.isfinite(f["p"]))
    assert f["x"][:, 0].max() > 0.09  # the front has left the column (x = 0.08 m at t = 0)
    assert find_leaks(f["x"], model.wall_shapes, 0.5 * model.dx)[0].size == 0


def test_summation_density_is_the_kernel_sum_at_the_particles_after_each_step():
    # the state's density is what the step summed at its new positions (not the half-step
    # value the corrector restores for the continuity equation), and its pressure the EOS's;
    # Lennard-Jones walls are outside the sum, so the oracle is the fluid's own dense sum
    opts = FluidOptions(density="summation", clamp_pressure=True, wall="lennard_jones")
    model = _small_dambreak(opts)
    sim = FluidSimulation(model, log=None)
    sim.run(t_end=0.05)
    st = sim.state
    nf = st.n_fluid
    x, m = st.x[:nf], st.mass[:nf]
    r = np.linalg.norm(x[:, None, :] - x[None, :, :], axis=2)
    w = np.vectorize(lambda q: kernel_w(opts.kernel_kind, q, model.h, 2))(r)
    oracle = w @ m
    assert np.abs(oracle / 1000.0 - 1.0).max() > 0.01  # the column has moved off its lattice
    assert np.allclose(st.rho[:nf], oracle, rtol=1e-12)
    f = model.fluid
    assert np.allclose(st.p[:nf], f.pressure(np.maximum(oracle, f.rho0)), rtol=1e-12, atol=1e-9)


def test_tait_eos_runs():
    f = Fluid(rho0=1000.0, c0=15.0, eos="tait")
    b = FluidBuilder(2, 0.01, f, gravity=(0.0, -G))
    b.add_fluid(Box((0.0, 0.0), (0.08, 0.16)))
    b.add_tank((0.0, 0.0), (0.16, 0.24))
    sim = FluidSimulation(b.build(), log=None)
    sim.run(t_end=0.05)
    assert np.allclose(
        sim.state.p[: sim.model.n_fluid], f.pressure(sim.state.rho[: sim.model.n_fluid])
    )


def test_3d_tank_walls_tile_the_shell_and_a_column_collapses():
    model = _small_dambreak(FluidOptions(), dim=3, n=4)  # 4 x 4 x 8 column, 8 x 8 x 12 tank
    layers = 3  # ceil(2 h / dx) at h = 1.5 dx
    nx, nz = 8, 12
    shell = (nx + 2 * layers) ** 2 * layers + ((nx + 2 * layers) ** 2 - nx * nx) * nz
    assert model.n_wall == shell and model.n_fluid == 4 * 4 * 8
    sim = FluidSimulation(model, log=None)
    sim.run(t_end=0.06)  # T = t sqrt(2 g / a) = 1.3: Z ~ 1.5
    x = sim.fields()["x"]
    assert np.all(np.isfinite(x)) and x[:, 0].max() > 0.05  # from 0.035
    assert find_leaks(x, model.wall_shapes, 0.5 * model.dx)[0].size == 0


def test_extremes_by_blocks_are_the_serial_maxima():
    """The parallel (row-block) maxima equal NumPy's, argmax the first of equal maxima."""
    from lagfsi.fluid.step import _extremes

    rng = np.random.default_rng(8)
    for n in (1, 7, 1000, 20001):
        v, a, rho = rng.normal(size=(n + 3, 2)), rng.normal(size=(n, 2)), rng.random(n + 3)
        a[n // 2] = a[n // 3] = [9.0, 9.0]  # a tie: the lower row is the answer
        a2 = np.sum(a * a, axis=1)
        want = (np.max(np.sum(v[:n] ** 2, axis=1)), a2.max(), int(np.argmax(a2)), rho[:n].max())
        assert _extremes(v, a, rho, n) == want
    assert _extremes(np.zeros((2, 2)), np.zeros((0, 2)), np.ones(2), 0) == (0.0, 0.0, 0, 0.0)
