"""The implicit static solver (lagfsi.solid.implicit): its tangent is the force's derivative,
it reaches the same equilibrium as dynamic relaxation in a few iterations, it follows large
rotations with load steps, and it refuses what it cannot do."""

from __future__ import annotations

import numpy as np
import pytest

import lagfsi as lf
from lagfsi.solid.tangent import Tangent
from tests.helpers import STEELISH, block


def cantilever(n: int, load: float = 1e3, plane: str = "stress", length: int = 10):
    """A steel cantilever H = 20 mm deep, n particles across, ``length`` H free, clamped over
    two layers, a tip load ``load`` [N per unit thickness]."""
    H = 0.02
    dx = H / n
    b = lf.ModelBuilder(2, dx, plane=plane)
    b.add_box("beam", (length * n + 2, n), STEELISH, origin=(-2 * dx, 0.0))
    b.add(lf.fixed(lf.face_region("clamp", 0, "min", 2, dx), 2))
    b.add(lf.Traction(lf.face_region("tip", 0, "max", 1, dx), (0.0, -load / H), total_area=H))
    return b.build()


@pytest.mark.parametrize(
    "dim, options",
    [(2, lf.SolidOptions()), (3, lf.SolidOptions()), (2, lf.SolidOptions(model="pair_bond")),
     (2, lf.SolidOptions(strain="linear", horizon_dx=2.5)),
     (2, lf.SolidOptions(order=2, horizon_dx=2.01)),
     pytest.param(3, lf.SolidOptions(order=2, horizon_dx=2.01), marks=pytest.mark.slow)],
    ids=["2d", "3d", "pair_bond", "wide-linear", "order2-2d", "order2-3d"],
)  # fmt: skip
def test_the_tangent_is_the_derivative_of_the_force(dim, options):
    """K v against an independent central difference of the force along a random v, at a
    deformed state (the finite-strain terms matter)."""
    model = block(dim, 5, options=options)
    sim = lf.Simulation(model, log=None)
    rng = np.random.default_rng(1)
    sim.state.u[:] = 1e-3 * model.dx * rng.standard_normal(sim.state.u.shape)
    free = np.ones((model.n, dim))
    k = Tangent(model, sim.state, sim.forces, free).assemble(None)
    v = rng.standard_normal(model.n * dim)
    h = 1e-6 * model.dx
    u0 = sim.state.u.copy()
    sim.state.u[:] = u0 + h * v.reshape(u0.shape)
    sim.forces(sim.state)
    fp = sim.state.force.copy()
    sim.state.u[:] = u0 - h * v.reshape(u0.shape)
    sim.forces(sim.state)
    fm = sim.state.force.copy()
    ref = -(fp - fm).ravel() / (2 * h)
    assert np.linalg.norm(k @ v - ref) <= 1e-5 * np.linalg.norm(ref)
    assert abs(k - k.T).max() <= 1e-5 * abs(k).max()  # conservative forces: symmetric


def test_newton_reaches_the_equilibrium_of_dynamic_relaxation():
    model = cantilever(4, length=4)
    a = lf.Simulation(model, log=None)
    info = a.solve_static(tol=1e-9, solver="newton")
    assert info.converged and info.solver == "newton" and info.iterations <= 8
    b = lf.Simulation(model, log=None)
    ref = b.solve_static(tol=1e-9, solver="relaxation", max_iter=10**6)
    assert ref.converged and ref.iterations > 100 * info.iterations
    assert np.abs(a.state.u - b.state.u).max() <= 1e-6 * np.abs(b.state.u).max()


def test_newton_passes_the_patch_test():
    from lagfsi.validation.patch import patch_run

    out = patch_run("3d", 0.3, "svk", solver="newton")
    assert out["solver"] == "newton" and out["error"] < 1e-10


def test_large_rotation_with_load_steps():
    """A tip load that bends the cantilever to a tip rotation of ~30 degrees: Newton in load
    steps reaches dynamic relaxation's equilibrium."""
    model = cantilever(2, load=1.5e6 / 0.4**2, length=4)  # rotation ~ P L^2: the same
    a = lf.Simulation(model, log=None)
    info = a.solve_static(tol=1e-9, solver="newton", load_steps=8)
    assert info.converged
    tip = model.regions["tip"]
    assert -a.state.u[tip, 1].mean() > 0.15 * 0.08  # a large deflection: over 15 % of L
    b = lf.Simulation(model, log=None)
    assert b.solve_static(tol=1e-9, solver="relaxation", max_iter=10**7).converged
    assert np.abs(a.state.u - b.state.u).max() <= 1e-5 * np.abs(b.state.u).max()


def test_newton_holds_a_partly_held_body_and_refuses_friction():
    # roller grips: the bar may translate sideways; its rigid modes carry no force
    d = lf.Case.from_dict(__import__("lagfsi.validation.cases", fromlist=["data"]).data("tension"))
    sim = d.simulation(log=None)
    assert sim.solve_static(tol=1e-10, solver="newton").converged
    ref = d.simulation(log=None)
    ref.solve_static(tol=1e-10, solver="relaxation")
    # the same deformation, and the free sideways translation at rest in both
    assert np.abs(sim.state.u - ref.state.u).max() <= 1e-6 * np.abs(ref.state.u).max()
    # friction: an evaluation changes the stick springs, so Newton is refused, auto relaxes
    b = lf.ModelBuilder(2, 0.01)
    b.add_box("b", (4, 4), STEELISH)
    b.add(lf.fixed(lf.face_region("base", 1, "min", 1, 0.01), 2))
    b.add_rigid("punch", lf.HalfSpace((0.0, 0.04), (0.0, -1.0)),
                lf.Prescribed(displacement=(0.0, -1e-7)), lf.RigidContact(friction=0.3))  # fmt: skip
    fsim = lf.Simulation(b.build(), log=None)
    with pytest.raises(lf.InputError, match="relaxation"):
        fsim.solve_static(solver="newton")
    assert fsim.choose_solver() == "relaxation"
    with pytest.raises(lf.InputError, match="solver"):
        fsim.solve_static(solver="implicit")


def test_an_interrupt_inside_the_tangent_leaves_the_state_whole():
    """A runner's Ctrl-C raises from the callback, which Newton calls between colours of the
    tangent: the displacement is the iterate's, the forces are its own, and a solve again
    from there converges. Each Newton iteration counts as a step."""
    model = cantilever(4, length=4)
    sim = lf.Simulation(model, log=None)
    calls = []

    def interrupt(_sim):
        calls.append(1)
        if len(calls) == 5:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        sim.solve_static(tol=1e-9, solver="newton", callback=interrupt)
    u = sim.state.u.copy()
    force = sim.state.force.copy()
    sim.forces(sim.state)
    assert np.array_equal(sim.state.force, force) and np.array_equal(sim.state.u, u)
    info = sim.solve_static(tol=1e-9, solver="newton")
    assert info.converged and sim.state.step == info.iterations


def free_plate(load: float) -> lf.Model:
    """A 2-D plate held nowhere, pulled by equal and opposite tractions (``load`` [N/m] on
    each end: balanced) or by one traction on one end only (``load`` < 0: unbalanced)."""
    dx = 0.002
    b = lf.ModelBuilder(2, dx)
    b.add_box("plate", (12, 5), STEELISH)
    b.add(lf.Traction(lf.face_region("right", 0, "max", 1, dx), (abs(load) / (5 * dx), 0.0)))
    if load > 0:
        b.add(lf.Traction(lf.face_region("left", 0, "min", 1, dx), (-load / (5 * dx), 0.0)))
    return b.build()


def test_a_body_held_nowhere_stays_at_rest_under_balanced_loads():
    """No constraint at all: K has three zero modes (two translations, a rotation). Newton
    keeps them at rest (zero momentum and angular momentum, as dynamic relaxation does) and
    reaches relaxation's equilibrium."""
    model = free_plate(2e5)
    sim = lf.Simulation(model, log=None)
    assert sim.solve_static(tol=1e-9, solver="newton").converged
    m, u, X = model.mass, sim.state.u, model.X - model.X.mean(axis=0)
    scale = np.abs(u).max()
    assert np.abs(m @ u).max() / m.sum() <= 1e-12 * scale
    assert abs(np.sum(m * (X[:, 0] * u[:, 1] - X[:, 1] * u[:, 0]))) <= 1e-12 * scale * np.sum(
        m * np.linalg.norm(X, axis=1)
    )
    ref = lf.Simulation(model, log=None)
    assert ref.solve_static(tol=1e-9, solver="relaxation", max_iter=10**6).converged
    assert np.abs(u - ref.state.u).max() <= 1e-6 * scale


def test_an_unbalanced_free_body_is_not_converged():
    """A body held nowhere under a net force has no equilibrium: Newton says so (not
    converged), it does not invent one."""
    sim = lf.Simulation(free_plate(-2e5), log=None)
    info = sim.solve_static(tol=1e-9, solver="newton")
    assert not info.converged and info.residual > 0.1
    assert np.all(np.isfinite(sim.state.u))


def pulled_block(n: int = 6) -> lf.Model:
    """A 3-D steel block n particles a side, its base held, its top pulled up and sideways."""
    dx = 0.01
    b = lf.ModelBuilder(3, dx)
    b.add_box("block", (n, n, n), STEELISH)
    b.add(lf.fixed(lf.face_region("base", 2, "min", 1, dx), 3))
    b.add(lf.Traction(lf.face_region("top", 2, "max", 1, dx), (2e7, 0.0, 5e7)))
    return b.build()


def test_the_multigrid_solve_reaches_the_direct_solves_equilibrium(monkeypatch):
    """Large 3-D models take multigrid-preconditioned CG for the step; forced onto a small
    one, it gives the equilibrium of the direct solve."""
    from lagfsi.solid import linear_solve

    model = pulled_block()
    a = lf.Simulation(model, log=None)
    assert a.solve_static(tol=1e-10, solver="newton").converged
    monkeypatch.setattr(linear_solve, "DIRECT_MAX_DOFS", 0)
    b = lf.Simulation(model, log=None)
    assert b.solve_static(tol=1e-10, solver="newton").converged
    assert np.abs(a.state.u - b.state.u).max() <= 1e-7 * np.abs(a.state.u).max()
    assert (
        linear_solve.method_for(3, 10) == "multigrid"
        and linear_solve.method_for(2, 10**7) == "direct"
    )


def test_a_multigrid_solve_that_misses_is_an_error_that_names_relaxation(monkeypatch):
    from lagfsi.solid import linear_solve

    monkeypatch.setattr(linear_solve, "DIRECT_MAX_DOFS", 0)
    monkeypatch.setattr(linear_solve, "MULTIGRID_MAX_ITER", 1)
    sim = lf.Simulation(pulled_block(), log=None)
    with pytest.raises(lf.SimulationError, match="multigrid.*relaxation"):
        sim.solve_static(tol=1e-10, solver="newton")
    assert np.all(sim.state.u == 0.0)  # rolled back to the last good state: the start


def test_a_tangent_that_does_not_fit_in_memory_is_an_error_not_a_crash(monkeypatch):
    from lagfsi.solid.tangent import Tangent

    def too_big(self, *args, **kwargs):
        raise MemoryError

    monkeypatch.setattr(Tangent, "assemble", too_big)
    sim = lf.Simulation(cantilever(4, length=4), log=None)
    with pytest.raises(lf.SimulationError, match="memory.*relaxation"):
        sim.solve_static(tol=1e-9, solver="newton")
