"""The order-2 solid (lagfsi.solid.quadratic): exact for quadratic fields at free surfaces,
forces that are the energy's gradient, conservation, the cube's bending energy, fallback."""

import numpy as np
import pytest

import lagfsi as lf
from lagfsi.errors import InputError
from lagfsi.solid.results import displacement_gradients, strain_energy
from lagfsi.validation.bending import (
    ORDER1,
    ORDER2,
    cantilever_run,
    quadratic_patch_run,
    timoshenko_tip,
)
from tests.helpers import STEELISH, block, energy_drift, forces_at, rotation


def _quadratic(X, rng):
    dim = X.shape[1]
    A = 1e-3 * rng.standard_normal((dim, dim))
    B = 1e-2 * rng.standard_normal((dim, dim, dim))
    B = B + B.transpose(0, 2, 1)  # B[k, a, b] = u_k,ab, symmetric in a, b
    u = X @ A.T + 0.5 * np.einsum("kab,na,nb->nk", B, X, X)
    return u, A[None] + np.einsum("kab,nb->nka", B, X)


@pytest.mark.parametrize("dim", [2, 3])
def test_the_gradient_is_exact_for_a_quadratic_field_everywhere(dim):
    """Every particle, corners and faces included, against the analytical gradient."""
    model = block(dim, 6, options=ORDER2)
    assert np.all(model.fit_order == 2)
    u, grad = _quadratic(model.X, np.random.default_rng(0))
    state = lf.Simulation(model, log=None).state
    state.u[:] = u
    H = displacement_gradients(model, state)
    assert np.abs(H - grad).max() <= 1e-12 * np.abs(grad).max()
    # order 1 is not: its surface particles see a one-sided family
    m1 = block(dim, 6)
    s1 = lf.Simulation(m1, log=None).state
    s1.u[:] = u
    assert np.abs(displacement_gradients(m1, s1) - grad).max() > 1e-3 * np.abs(grad).max()


@pytest.mark.parametrize("dim, strain", [(2, "svk"), (2, "linear"), (3, "svk")])
def test_the_force_is_minus_the_gradient_of_the_energy(dim, strain):
    """A central difference of the stored energy (cube correction and hourglass included)
    along a random direction, at a random finite deformation."""
    opts = lf.SolidOptions(order=2, horizon_dx=2.01, strain=strain)
    model = block(dim, 5, options=opts)
    rng = np.random.default_rng(2)
    u = 1e-3 * model.dx * rng.standard_normal((model.n, dim))
    f, state = forces_at(model, u)
    v = rng.standard_normal(u.shape)
    h = 1e-6 * model.dx

    def energy(x):
        state.u[:] = x
        return strain_energy(model, state)

    dW = (energy(u + h * v) - energy(u - h * v)) / (2 * h)
    assert abs(dW + np.sum(f * v)) <= 1e-6 * abs(dW)


@pytest.mark.parametrize("viscous", [False, True])
@pytest.mark.parametrize("svk", [True, False])
@pytest.mark.parametrize("dim", [2, 3])
def test_the_scalar_stress_kernels_match_the_generic_one(dim, svk, viscous):
    """The kernels written in scalars (lagfsi.solid.quadratic_stress) against the generic one
    with the small matrices in arrays, at finite strain, with a ghost row (Eh = 0)."""
    from lagfsi.solid.quadratic import _stress_kernels

    rng = np.random.default_rng(dim + 2 * svk + 4 * viscous)
    n, nq = 50, 5 if dim == 2 else 9
    D = 0.05 * rng.standard_normal((n, dim, nq))
    D[:, :, dim:] *= 20.0  # second gradients [1/m] of a member a few cm thick
    Minv = rng.standard_normal((n, nq, nq))
    lam, G = rng.uniform(1e9, 1e11, n), rng.uniform(1e9, 1e11, n)
    size, Eh = rng.uniform(1e-3, 1e-2, n), rng.uniform(1e10, 2e11, n)
    Eh[7] = 0.0
    Pextra = 1e8 * rng.standard_normal((n, dim, dim)) if viscous else np.zeros((0, dim, dim))
    Z = {}
    for scalar in (True, False):
        Z[scalar] = np.full((n, dim, nq), np.nan)
        _stress_kernels(dim, svk, scalar)[0](D, Minv, lam, G, size, 0.5, Eh, Pextra, Z[scalar])
    assert np.all(Z[True][7] == 0.0)
    assert np.abs(Z[True] - Z[False]).max() <= 1e-13 * np.abs(Z[False]).max()


@pytest.mark.parametrize("dim", [2, 3])
def test_momentum_is_conserved_and_rotations_store_no_energy(dim):
    model = block(dim, 5, options=ORDER2)
    rng = np.random.default_rng(3)
    u = 1e-3 * model.dx * rng.standard_normal((model.n, dim))
    f, state = forces_at(model, u)
    x = model.X + u
    scale = np.abs(f).max()
    assert np.abs(f.sum(axis=0)).max() <= 1e-12 * scale * model.n
    torque = np.cross(x, f) if dim == 3 else x[:, 0] * f[:, 1] - x[:, 1] * f[:, 0]
    assert np.abs(np.sum(torque, axis=0)).max() <= 1e-12 * scale * model.dx * model.n
    e0 = strain_energy(model, state)
    R = rotation(dim, 0.7)
    state.u[:] = (model.X + u) @ R.T - model.X  # the same deformation, rotated
    assert abs(strain_energy(model, state) / e0 - 1) <= 1e-9
    state.u[:] = model.X @ R.T - model.X  # a rigid rotation
    assert strain_energy(model, state) <= 1e-12 * e0


@pytest.mark.parametrize("n", [2, 4])
def test_the_cube_integral_gives_the_exact_bending_energy(n):
    """Pure bending (u_x = -k x y, u_y = k (x^2 + nu y^2)/2, plane stress) of a beam n
    particles thick stores E k^2 I L / 2, I = H^3/12, at any n (order 1's particle-centre
    sum misses 1/n^2 of it); n = 2 is too thin for a quadratic fit and says so."""
    dx, nu, k = 0.01, STEELISH.nu, 1e-2
    b = lf.ModelBuilder(2, dx, plane="stress")
    b.add_box("beam", (12, n), STEELISH, origin=(-6 * dx, -0.5 * n * dx))
    for opts in (ORDER2, ORDER1):
        model = b.build(lf.SolidOptions(**{**vars(opts), "strain": "linear"}))
        state = lf.Simulation(model, log=None).state
        x, y = model.X[:, 0], model.X[:, 1]
        state.u[:, 0], state.u[:, 1] = -k * x * y, 0.5 * k * (x**2 + nu * y**2)
        H, L = n * dx, 12 * dx
        exact = 0.5 * STEELISH.E * k**2 * H**3 / 12 * L
        if opts is ORDER1 or n == 2:
            # the particle-centre sum on a symmetric family, plus the hourglass of the cut
            # families: not exact
            assert abs(strain_energy(model, state) / exact - 1) > 1e-3
        else:
            assert np.all(model.fit_order == 2)
            assert strain_energy(model, state) == pytest.approx(exact, rel=1e-12)
    thin = b.build(ORDER2)
    assert n != 2 or np.all(thin.fit_order == 1) and "fall back" in thin.describe()


@pytest.mark.parametrize("plane", ["3d", "strain", "stress"])
def test_the_quadratic_patch_test_with_free_surfaces(plane):
    assert quadratic_patch_run(plane, 0.3, free_surfaces=True)["error"] <= 1e-8
    assert quadratic_patch_run(plane, 0.45)["error"] <= 1e-8
    assert quadratic_patch_run(plane, 0.3, ORDER1, free_surfaces=True)["error"] > 1e-2


@pytest.mark.parametrize("n, tol", [(4, 0.03), (8, 0.01), (16, 0.005)])
def test_the_cantilever_bends_as_timoshenko_says(n, tol):
    r = cantilever_run(n)
    assert r["converged"] and abs(r["error"]) <= tol
    assert r["reference"] == pytest.approx(timoshenko_tip(10 * 0.02 - 0.01 / n, 0.02))


def test_a_vibrating_cantilever_keeps_its_energy():
    n, depth = 4, 0.02
    dx, length = depth / n, 10 * depth
    b = lf.ModelBuilder(2, dx)
    b.add_box("beam", (10 * n + 2, n), STEELISH, origin=(-2 * dx, 0.0))
    b.add(lf.fixed(lf.face_region("clamp", 0, "min", 2, dx), 2, at="face"))
    sim = lf.Simulation(b.build(ORDER2), log=None)
    sim.state.v[:, 1] = (np.clip(sim.model.X[:, 0], 0, None) / length) ** 2
    assert energy_drift(sim, length, depth, periods=3) <= 1e-4


def test_damping_takes_energy_and_spares_a_rigid_spin():
    model = block(2, 6, options=lf.SolidOptions(order=2, horizon_dx=2.01, viscosity=0.1))
    sim = lf.Simulation(model, log=None)
    sim.state.v[:, 0] = -(model.X[:, 1] - model.X[:, 1].mean())  # a rigid spin, 1 rad/s
    sim.state.v[:, 1] = model.X[:, 0] - model.X[:, 0].mean()
    sim.forces(sim.state)
    assert np.abs(sim.state.f_int).max() <= 1e-9 * model.mass.max() * model.dx
    rng = np.random.default_rng(4)
    sim.state.v[:] = rng.standard_normal(sim.state.v.shape)
    sim.forces(sim.state)
    assert np.sum(sim.state.f_int * sim.state.v) < 0  # the viscous force does negative work


def test_order_2_refuses_a_short_horizon_and_pair_bonds():
    with pytest.raises(InputError, match="solid.horizon_dx"):
        lf.SolidOptions(order=2)
    with pytest.raises(InputError, match="solid.order"):
        lf.SolidOptions(order=2, horizon_dx=2.01, model="pair_bond")
    with pytest.raises(InputError, match="solid.order"):
        lf.SolidOptions(order=3)


def test_the_size_estimate_counts_the_order_2_arrays():
    from lagfsi.case import Case
    from lagfsi.run.estimate import ORDER2_BYTES, case_size
    from lagfsi.validation.cases import data

    d = data("gate")  # an order-2 case file
    assert d["solid"]["order"] == 2
    big = case_size(Case.from_dict(d))
    d["solid"].update(order=1, horizon_dx=1.99)
    small = case_size(Case.from_dict(d))
    assert big.bytes - small.bytes == big.counts["solid"] * ORDER2_BYTES[2]
