"""Open boundaries (lagfsi.fluid.open_boundary): zones by position against a hand-made oracle,
the mirror-point fit exact for linear fields, a plug flow through a channel carrying exactly
rho U H, no particle doubled or lost at the buffers, the mass balance exact, restarts bit for
bit while the row count changes, clear errors for bad buffers, case files."""

import numpy as np
import pytest

from lagfsi.case import Case
from lagfsi.core import WENDLAND_C2, Box
from lagfsi.errors import InputError
from lagfsi.fluid import Fluid, FluidBuilder, FluidOptions, FluidSimulation
from lagfsi.fluid.open_boundary import LEAVING, _classify, kernel_fit
from lagfsi.validation.cases import data as case_data

DX, H, LX, U = 0.01, 0.1, 0.3, 0.5
DEPTH = 5 * DX  # 2h + skin h / 2 = 4.25 dx at h = 2 dx


def _channel(u=U, viscosity="artificial", velocity=None, shift=0.0, quiet=False, lx=LX,
             c0=None, initial=None, pressure=None, density="continuity") -> FluidSimulation:  # fmt: skip
    """A free-slip channel lx x 0.1 m (default 0.3 m) with an inflow (x < 0) and an outflow
    (x > lx); ``initial``/``pressure`` fields of the points, else a plug at u."""
    fl = Fluid(rho0=1000.0, c0=c0 or 20 * abs(u), nu=1e-4)
    b = FluidBuilder(2, DX, fl)
    b.add_fluid(Box((0, 0), (lx, H)), velocity=initial or [u, 0.0], pressure=pressure)
    b.add_inflow("in", (-DEPTH, 0), (0, H), "+x", velocity if velocity else [u, 0.0])
    b.add_outflow("out", (lx, 0), (lx + DEPTH, H), "+x", non_reflecting=quiet)
    t = 3 * DX
    b.add_wall("bottom", Box((-DEPTH - t, -t), (lx + DEPTH + t, 0)))
    b.add_wall("top", Box((-DEPTH - t, H), (lx + DEPTH + t, H + t)))
    opts = FluidOptions(viscosity=viscosity, shift=shift, density=density)
    return FluidSimulation(b.build(opts), log=None)


def test_zones_follow_the_positions_as_a_hand_made_oracle_says():
    # one inflow (buffer x in [-0.04, 0), flow +x) and one outflow (x in [1, 1.04), flow +x)
    axis, sign = np.array([0, 0]), np.array([1.0, 1.0])
    plane, depth = np.array([0.0, 1.0]), np.array([0.04, 0.04])
    inflow = np.array([True, False])
    lower, upper = np.array([[-0.04, 0.0], [1.0, 0.0]]), np.array([[0.0, 0.1], [1.04, 0.1]])
    x = np.array([
        [0.001, 0.05],   # inflow buffer particle that crossed: joins, owes one
        [-0.01, 0.05],   # inflow buffer particle still inside
        [1.002, 0.05],   # domain particle into the outflow buffer
        [1.041, 0.05],   # outflow buffer particle past its end: leaving
        [0.999, 0.05],   # outflow buffer particle back upstream: rejoins
        [-0.002, 0.05],  # domain particle back through the inflow: leaves
        [-0.002, 0.2],   # domain particle beside the inflow box (y outside): stays
        [0.5, 0.05],     # domain particle in the middle: stays
    ])  # fmt: skip
    zone = np.array([1, 1, 0, 2, 2, 0, 0, 0], np.int8)
    spawn = np.zeros(8, np.int8)
    crossed = np.empty(8, np.int8)
    _classify(8, x, zone, spawn, axis, sign, plane, depth, inflow, lower, upper, crossed)
    assert zone.tolist() == [0, 1, 2, LEAVING, 0, LEAVING, 0, 0]
    assert spawn.tolist() == [1, 0, 0, 0, 0, 0, 0, 0]
    assert crossed.tolist() == [1, 0, -2, 0, 2, -1, 0, 0]


def test_thekernel_fit_is_exact_for_a_linear_field_and_shepard_for_a_constant():
    rng = np.random.default_rng(3)
    g = np.array(np.meshgrid(np.arange(0, 8), np.arange(0, 8))).reshape(2, -1).T * DX
    xs = np.ascontiguousarray(g + rng.uniform(-0.2, 0.2, g.shape) * DX)
    vals = np.stack([3.0 + 40.0 * xs[:, 0] - 7.0 * xs[:, 1], np.full(len(xs), 2.5)], 1)
    vols = np.full(len(xs), DX * DX)
    xb = np.array([[-0.015, 0.035], [-0.005, 0.041]])  # buffer points left of the plane x = 0
    xm = xb * np.array([-1.0, 1.0])  # their mirror points
    out = np.zeros((2, 2))
    kernel_fit(xb, xm, xs, vals, vols, 1.5 * DX, WENDLAND_C2, 1, out)
    exact = 3.0 + 40.0 * xb[:, 0] - 7.0 * xb[:, 1]  # the linear field continued to xb
    assert out[:, 0] == pytest.approx(exact, rel=1e-10)
    assert out[:, 1] == pytest.approx(2.5, rel=1e-12)
    out0 = np.zeros((2, 2))
    kernel_fit(xb, xm, xs, vals, vols, 1.5 * DX, WENDLAND_C2, 0, out0)
    assert out0[:, 1] == pytest.approx(2.5, rel=1e-12)  # order 0: a weighted mean at xm
    lone = np.full((1, 2), 9.0)  # a point with no source keeps its value
    kernel_fit(np.array([[5.0, 5.0]]), np.array([[-5.0, 5.0]]), xs, vals, vols, 0.015,
               WENDLAND_C2, 1, lone)  # fmt: skip
    assert lone.tolist() == [[9.0, 9.0]]


@pytest.mark.parametrize("quiet", [False, True])  # prescribed pressure, non-reflecting
def test_a_plug_flow_carries_rho_u_h_through_and_no_particle_is_doubled_or_lost(quiet):
    sim = _channel(quiet=quiet)
    m0 = sim.fluid_mass()
    n0 = int(np.sum(sim.state.zone == 0))
    t_end = 0.3  # the fluid moves 0.15 m: half the channel, 15 layers in and out
    sim.run(t_end=t_end)
    st = sim.state
    rate = 1000.0 * U * H  # kg/s per m
    # whole particles cross, each row at its own time: within one layer (H / dx particles)
    layer = (H / DX) * 1000.0 * DX * DX
    assert st.open_mass[0] == pytest.approx(rate * t_end, abs=layer)
    assert -st.open_mass[1] == pytest.approx(rate * t_end, abs=layer)
    assert abs(sim.fluid_mass() - m0 - st.open_mass.sum()) < 1e-12 * m0  # exact bookkeeping
    assert abs(int(np.sum(st.zone == 0)) - n0) <= H / DX
    f = sim.fields()
    x, z = f["x"], f["zone"]
    dom = z == 0
    assert np.all((x[dom, 0] > -0.5 * DX) & (x[dom, 0] < LX + 0.5 * DX))
    u = f["v"][dom, 0]
    assert np.abs(u - U).max() < 0.02 * U  # the plug stays a plug
    # no two fluid particles closer than half a spacing (a doubled one would sit on top)
    from scipy.spatial import cKDTree

    assert cKDTree(x).query(x, k=2)[0][:, 1].min() > 0.5 * DX
    # ids stay unique; the newest came from the inflow
    assert np.unique(f["id"]).size == f["id"].size and st.next_id > sim.model.n_fluid


def test_a_reversed_flow_leaves_through_the_inflow_and_enters_through_the_outflow():
    # everything moves in -x: domain particles cross the inflow plane backwards and leave,
    # the inflow's own particles are carried out of its far end, the outflow buffer's
    # particles (velocity extrapolated from the domain) come back in, and the books balance
    sim = _channel(u=-U, velocity=[-U, 0.0])
    m0 = sim.fluid_mass()
    t_end = 0.05  # 2.5 layers: the outflow buffer (5 layers) does not run dry
    sim.run(t_end=t_end)
    st = sim.state
    layer = (H / DX) * 1000.0 * DX * DX
    assert st.open_mass[0] == pytest.approx(-1000.0 * U * H * t_end, abs=layer)
    assert st.open_mass[1] == pytest.approx(1000.0 * U * H * t_end, abs=layer)
    assert abs(sim.fluid_mass() - m0 - st.open_mass.sum()) < 1e-12 * m0
    assert not st.spawn.any()  # nothing owed
    sim.nlist.update(st, force=True)  # the next rebuild deletes the rows that left
    assert np.all(sim.state.zone >= 0)
    assert np.sum(st.zone == 1) < 4 * H / DX  # the inflow buffer is emptying


def test_buffer_rows_keep_their_imposed_velocity_with_shifting_and_viscosity():
    sim = _channel(viscosity="both", shift=4.0)
    sim.run(steps=30)
    st = sim.state
    buf = st.zone[: st.n_fluid] == 1
    assert np.array_equal(st.v[: st.n_fluid][buf], np.tile([U, 0.0], (buf.sum(), 1)))


def test_summation_density_keeps_the_density_imposed_on_the_buffer_rows():
    # the kernel sum is cut at a buffer's far end: the rates must see an outflow's rows at the
    # density of its prescribed pressure (p = 0: rho0), not at a sum over half a kernel
    from lagfsi.fluid.step import fluid_rates

    sim = _channel(density="summation")
    sim.run(steps=20)
    st = sim.state
    nf = st.n_fluid
    out = np.flatnonzero(st.zone[:nf] == 2)
    held = np.flatnonzero(st.zone[:nf])
    rho_held = st.rho[held].copy()
    assert out.size > 0 and np.array_equal(st.rho[out], np.full(out.size, 1000.0))
    fluid_rates(sim.model, st, sim.nlist)  # what the momentum equation is evaluated with
    assert np.array_equal(st.rho[held], rho_held)
    assert np.abs(st.p[out]).max() == 0.0
    # the domain's rows are summed: rho0 within the lattice's own sum in the interior
    dom = (st.zone[:nf] == 0) & (np.abs(st.x[:nf, 1] - 0.5 * H) < 0.2 * H)
    assert np.abs(st.rho[:nf][dom] / 1000.0 - 1.0).max() < 0.01


def test_a_sound_pulse_leaves_through_a_non_reflecting_outflow_and_returns_from_a_prescribed_pressure():
    # a plane pulse running +x (u' = A g(x - x0), p' = rho0 c0 u') in still water reaches the
    # outflow at t = 0.6 m / c0; by 2 x 0.6 m / c0 a prescribed pressure has sent it back
    # inverted (the reflection coefficient of a pressure-release end is -1), while the
    # non-reflecting one lets it out
    c0, amp, x0, width, lx = 20.0, 0.02, 0.4, 0.05, 1.0

    def g(X):
        return np.exp(-0.5 * ((X[:, 0] - x0) / width) ** 2)

    def initial(X):
        return np.stack([amp * g(X), np.zeros(len(X))], 1)

    def pressure(X):
        return 1000.0 * c0 * amp * g(X)

    peak = 1000.0 * c0 * amp
    seen = {}
    for quiet in (False, True):
        sim = _channel(u=0.0, velocity=[0.0, 0.0], quiet=quiet, lx=lx, c0=c0,
                       initial=initial, pressure=pressure)  # fmt: skip
        sim.run(t_end=2 * (lx - x0) / c0)
        st = sim.state
        dom = (st.zone == 0) & (st.x[: st.n_fluid, 0] < 0.8)  # the pulse's way back
        p = st.p[: st.n_fluid][dom]
        seen[quiet] = (p.min() / peak, np.abs(p).max() / peak)
    assert seen[False][0] < -0.6  # returned, inverted, most of it
    assert seen[True][1] < 0.1  # what comes back from the non-reflecting outflow


@pytest.mark.parametrize("quiet", [False, True])
def test_a_restart_continues_bit_for_bit_while_rows_come_and_go(quiet):
    whole = _channel(quiet=quiet)
    whole.run(steps=120)
    half = _channel(quiet=quiet)
    half.run(steps=60)
    data = {k: np.array(v, copy=True) for k, v in half.checkpoint().items()}
    resumed = _channel(quiet=quiet)
    resumed.restore(data)
    resumed.run(steps=60)
    assert whole.state.n_fluid != half.model.n_fluid or whole.state.next_id > half.model.n_fluid
    for key in ("x", "v", "rho", "p", "ids", "zone", "open_mass"):
        assert np.array_equal(getattr(whole.state, key), getattr(resumed.state, key)), key


@pytest.mark.parametrize(
    "lower, upper, direction, message",
    [
        ((-0.02, 0.0), (0.0, H), "+x", "at least 5 layers"),  # too shallow for 2h + skin/2
        ((-0.055, 0.0), (0.0, H), "+x", "whole number of layers"),
        ((-0.05, 0.0), (0.0, H), "x", "'+x', '-x'"),
        ((-0.05, 0.0), (0.0, H), "+z", "'+x', '-x'"),  # not an axis of a 2-D case
    ],
)
def test_a_bad_buffer_is_a_clear_input_error(lower, upper, direction, message):
    b = FluidBuilder(2, DX, Fluid(rho0=1000.0, c0=10.0))
    b.add_fluid(Box((0, 0), (LX, H)))
    b.add_inflow("in", lower, upper, direction, [U, 0.0])
    with pytest.raises(InputError, match="inflow\\[in\\]") as exc:
        b.build()
    assert message in str(exc.value)


def test_an_inflow_velocity_of_the_wrong_shape_or_a_reused_name_is_refused():
    b = FluidBuilder(2, DX, Fluid(rho0=1000.0, c0=10.0))
    with pytest.raises(InputError, match="inflow\\[in\\].velocity"):
        b.add_inflow("in", (-0.05, 0), (0, H), "+x", [1.0, 2.0, 3.0])
    b.add_outflow("in", (LX, 0), (LX + DEPTH, H), "+x")
    with pytest.raises(InputError, match="open_boundary.name"):
        b.add_inflow("in", (-0.05, 0), (0, H), "+x", [U, 0.0])
    b = FluidBuilder(2, DX, Fluid(rho0=1000.0, c0=10.0))
    b.add_fluid(Box((0, 0), (LX, H)))
    b.add_inflow("in", (-0.05, 0), (0, H), "+x", lambda X, t: np.zeros((len(X), 3)))
    with pytest.raises(InputError, match="finite velocities of shape"):
        b.build()


def test_a_non_reflecting_outflow_needs_an_inflow_and_an_inflow_cannot_be_one():
    b = FluidBuilder(2, DX, Fluid(rho0=1000.0, c0=10.0))
    b.add_fluid(Box((0, 0), (LX, H)))
    b.add_outflow("out", (LX, 0), (LX + DEPTH, H), "+x", non_reflecting=True)
    with pytest.raises(InputError, match="outflow\\[out\\].non_reflecting") as exc:
        b.build()
    assert "an inflow in the same fluid" in str(exc.value)
    from lagfsi.fluid.open_boundary import make_boundary

    with pytest.raises(InputError, match="inflow\\[in\\].non_reflecting"):
        make_boundary("in", True, (-DEPTH, 0), (0, H), "+x", DX, DEPTH, lambda X, t: X, 0.0, True)


def test_the_repulsive_coupling_refuses_open_boundaries():
    from lagfsi.fsi import CoupledSimulation, CouplingOptions
    from lagfsi.solid import STEEL, ModelBuilder

    fluid = _channel().model
    solid = ModelBuilder(2, DX).add_body("plate", Box((0.1, 0.02), (0.14, 0.06)), STEEL).build()
    with pytest.raises(InputError, match="fluid.open_boundaries"):
        CoupledSimulation(solid, fluid, CouplingOptions(method="repulsive"), log=None)


def test_the_case_file_builds_its_buffers_and_its_series_counts_the_mass(tmp_path):
    from lagfsi.run import run_case

    d = case_data("poiseuille_open")
    d["simulation"]["end_time"] = 0.05
    d["output"] = {"every_time": 0.05}
    case = Case.from_dict(d)
    m = case.build()
    assert [b.name for b in m.open_boundaries] == ["inlet", "outlet"]
    assert np.sum(m.zone_init == 1) == np.sum(m.zone_init == 2) == 5 * 20
    run_case(case, str(tmp_path), quiet=True)
    rows = (tmp_path / "series.csv").read_text().splitlines()
    assert rows[0].endswith("net_mass_in_inlet_kg,net_mass_in_outlet_kg")
    d["inflow"][0]["velocity"] = [0.1, 0.0]  # and velocity_field as well
    with pytest.raises(InputError, match="exactly one of velocity and velocity_field"):
        Case.from_dict(d)
    d["inflow"][0].pop("velocity")
    d["inflow"][0]["velocity_field"] = ["y*q", "0"]
    with pytest.raises(InputError, match="velocity_field"):
        Case.from_dict(d).build()


def test_a_coupled_run_takes_open_boundaries_and_the_flow_drags_a_clamped_post():
    from lagfsi.core import box_region
    from lagfsi.fsi import CoupledSimulation
    from lagfsi.solid import ElasticSolid, ModelBuilder
    from lagfsi.solid.conditions import fixed

    # a soft post (E = 1 MPa) standing on the floor of a channel, its base row clamped
    fl = Fluid(rho0=1000.0, c0=10.0, nu=1e-4)
    b = FluidBuilder(2, DX, fl)
    post = Box((0.1, 0.0), (0.12, 0.05))
    from lagfsi.core.geometry import Difference

    b.add_fluid(Difference(Box((0, 0), (LX, H)), [post]))
    b.add_inflow("in", (-DEPTH, 0), (0, H), "+x", [U, 0.0])
    b.add_outflow("out", (LX, 0), (LX + DEPTH, H), "+x")
    t = 3 * DX
    b.add_wall("bottom", Box((-DEPTH - t, -t), (LX + DEPTH + t, 0)))
    b.add_wall("top", Box((-DEPTH - t, H), (LX + DEPTH + t, H + t)))
    rubber = ElasticSolid(E=1e6, nu=0.3, rho=1000.0, name="rubber")
    sb = ModelBuilder(2, DX).add_body("post", post, rubber)
    sb.add(fixed(box_region("base", (0.1, 0.0), (0.12, DX)), 2))
    sim = CoupledSimulation(sb.build(), b.build(coupled=True), log=None)
    m0 = float(np.sum(sim.fstate.mass[: sim.fstate.n_fluid][sim.fstate.zone == 0]))
    sim.run(steps=150)
    fs = sim.fstate
    dom = fs.zone == 0
    m = float(np.sum(fs.mass[: fs.n_fluid][dom]))
    assert abs(m - m0 - fs.open_mass.sum()) < 1e-12 * m0
    assert fs.open_mass[0] > 0.0 and fs.open_mass[1] < 0.0  # water came in and went out
    tip = sim.solid.state.u[sim.solid.model.X[:, 1] > 0.04]
    assert tip[:, 0].mean() > 0.0  # the flow pushes the post downstream


def _tank(dx: float) -> FluidSimulation:
    d = case_data("hydrostatic")
    d["simulation"]["dx"] = dx
    d["fluid_bodies"][0]["hydrostatic_surface"] = 0.1
    d["fluid"]["wall_guard"] = False  # its push is not a wall term of the momentum equation
    return Case.from_dict(d).simulation(log=None)


def test_wall_forces_are_the_reaction_of_the_wall_terms_on_the_fluid():
    # Newton's third law at the state the rates were evaluated at: the walls' forces plus the
    # fluid's m a less its weight sum to zero (the fluid-fluid pairs cancel)
    sim = _tank(0.01)
    st, m = sim.state, sim.model
    nf = st.n_fluid
    total = sum(sim.wall_forces().values())
    inertia = np.sum(st.mass[:nf, None] * st.a, axis=0) - np.sum(st.mass[:nf]) * m.gravity
    assert np.abs(total + inertia).max() < 1e-9 * np.sum(st.mass[:nf]) * 9.81


def test_a_hydrostatic_column_presses_on_its_floor_and_sides_as_rho_g_h_says():
    rho, g, H, L = 1000.0, 9.81, 0.1, 0.1
    side_err, h = [], []
    for dx in (0.01, 0.005):
        sim = _tank(dx)
        f = sim.wall_forces()
        h.append(sim.model.h)
        assert f["bottom"][1] == pytest.approx(-rho * g * H * L, rel=0.01)  # the weight
        assert f["xmin"][0] == pytest.approx(-f["xmax"][0], rel=1e-12)
        side_err.append(abs(f["xmax"][0] / (0.5 * rho * g * H * H) - 1.0))
    # the side force's error is the free surface's cut kernel: first order in h / H (measured
    # 0.44 h / H at h = 1.5 dx and at 2 dx)
    assert side_err[1] < 0.65 * side_err[0] and side_err[1] < 0.5 * h[1] / H


def test_a_probe_reads_the_hydrostatic_pressure():
    sim = _tank(0.005)
    y = np.array([0.02, 0.05, 0.08])
    got = sim.probe(np.stack([np.full(3, 0.05), y], 1))
    assert got["p"] == pytest.approx(1000.0 * 9.81 * (0.1 - y), rel=0.01)
    assert np.isnan(sim.probe([[5.0, 5.0]])["p"][0])  # nothing within 2h
    with pytest.raises(InputError, match="probe.points"):
        sim.probe([[0.05]])
