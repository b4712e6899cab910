"""Conditions at the face (issue 17, item 2): a displacement condition with at = "face" acts on
the plane between its region's layers and the rest of the body, not at its particles' centres
(lagfsi.solid.conditions). Judged against closed forms: a bar stretched between two faces, and
a cantilever against Timoshenko's beam."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import least_squares

import lagfsi as lf
from lagfsi.solid.tangent import Tangent
from tests.helpers import STEELISH, energy_drift

E, NU, H, P = STEELISH.E, STEELISH.nu, 0.02, 1e3


def stretched_bar(at: str, n: int = 6, delta: float = 1e-6) -> lf.Model:
    """A 2-D plane-stress bar, n wide and 3n long, on a roller at its bottom two layers
    (u_y = 0) and pulled by delta [m] at its top two layers (u_y = delta), sides free."""
    dx = 0.01
    b = lf.ModelBuilder(2, dx, plane="stress")
    b.add_box("bar", (n, 3 * n), STEELISH)
    b.add(lf.roller(lf.face_region("base", 1, "min", 2, dx), 1, 2, at=at))
    b.add(lf.roller(lf.face_region("grip", 1, "max", 2, dx), 1, 2, delta, at=at))
    return b.build(lf.SolidOptions(strain="linear"))  # Hooke's law exactly


def test_a_bar_is_stretched_over_the_length_between_its_grips_faces():
    """Uniaxial stress sigma = E delta / L with L = 14 dx, between the faces (18 rows less two
    grips of two layers). Held at the particles' centres instead, the bar is softer (the grips
    act about a layer further out) and not uniform."""
    delta = 1e-6
    expected = E * delta / (14 * 0.01)
    for at in ("face", "particles"):
        model = stretched_bar(at, delta=delta)
        sim = lf.Simulation(model, log=None)
        assert sim.solve_static(tol=1e-12, solver="newton").converged
        sigma = lf.stress(model, sim.state)
        inner = (sim.free[:, 1] > 0) & (np.abs(model.X[:, 1] - model.X[:, 1].mean()) < 0.03)
        if at == "face":
            assert np.abs(sigma[inner, 1, 1] / expected - 1).max() < 1e-8
            assert np.abs(sigma[inner, 0, 0]).max() < 1e-8 * expected  # the sides are free
            grip = model.regions["grip"]
            assert np.all(sim.state.u[grip, 1] == delta)  # ghosts show the grip's own u
            # the supports carry the load: the base's reaction balances the grip's
            r = lf.reaction(model, sim.state, "base")[1] + lf.reaction(model, sim.state, "grip")[1]
            assert abs(r) < 1e-8 * abs(lf.reaction(model, sim.state, "grip")[1])
            assert lf.reaction(model, sim.state, "grip")[1] == pytest.approx(
                expected * 6 * 0.01, rel=1e-8
            )  # sigma times the bar's width (unit thickness)
        else:
            assert sigma[inner, 1, 1].mean() < 0.95 * expected


def cantilever(n: int, at: str) -> lf.Model:
    """A plane-stress steel cantilever H deep, n across, 10 H free beyond a two-layer clamp, a
    tip load P [N per m of thickness] on its last column."""
    dx = H / n
    b = lf.ModelBuilder(2, dx, plane="stress")
    b.add_box("beam", (10 * n + 2, n), STEELISH, origin=(-2 * dx, 0.0))
    b.add(lf.fixed(lf.face_region("clamp", 0, "min", 2, dx), 2, at=at))
    b.add(lf.Traction(lf.face_region("tip", 0, "max", 1, dx), (0.0, -P / H), total_area=H))
    return b.build()


def timoshenko(x, scale: float, shift: float, length: float):
    """Timoshenko's cantilever deflection [m] under a tip load P at ``length`` from a clamp at
    x = -shift, its bending compliance times ``scale`` (shear factor 5/6, unit thickness)."""
    xp, lp = x + shift, length + shift
    bending = scale * P / (E * H**3 / 12) * (lp * xp**2 / 2 - xp**3 / 6)
    return bending + P * xp / (5 / 6 * E / (2 * (1 + NU)) * H)


def clamp_shift(n: int, at: str) -> float:
    """How far behind the clamp's face the beam acts as clamped, in dx: the centreline's fit
    to Timoshenko with a free bending compliance and a free clamp position."""
    model = cantilever(n, at)
    sim = lf.Simulation(model, log=None)
    assert sim.solve_static(tol=1e-10, solver="newton").converged
    dx = H / n
    xs = (np.arange(10 * n) + 0.5) * dx
    col = np.round(model.X[:, 0] / dx - 0.5).astype(int)
    w = np.array([-sim.state.u[col == k, 1].mean() for k in range(10 * n)])
    length = xs[-1]  # the load acts on the last column
    ref = timoshenko(length, 1.0, 0.0, length)
    fit = least_squares(lambda q: (timoshenko(xs, q[0], q[1] * dx, length) - w) / ref, [1, 0.5])
    return float(fit.x[1])


@pytest.mark.parametrize("n", [4, 8])
def test_a_cantilever_clamped_at_the_face_has_its_length_from_the_face(n):
    """Held particles act as a clamp about 0.7 dx behind the face (the beam too long); a clamp
    at the face acts within a tenth of dx of it."""
    assert abs(clamp_shift(n, "face")) < 0.1
    assert clamp_shift(n, "particles") > 0.6


def test_a_face_clamp_needs_only_a_familys_reach_of_layers():
    """The ghosts store no energy and their own gradients are never read: one layer (the
    family's reach at the default horizon) clamps as two do."""
    dx = H / 4
    out = []
    for layers in (1, 2):
        b = lf.ModelBuilder(2, dx, plane="stress")
        b.add_box("beam", (40 + layers, 4), STEELISH, origin=(-layers * dx, 0.0))
        b.add(lf.fixed(lf.face_region("clamp", 0, "min", layers, dx), 2, at="face"))
        b.add(lf.Traction(lf.face_region("tip", 0, "max", 1, dx), (0.0, -P / H), total_area=H))
        model = b.build()
        sim = lf.Simulation(model, log=None)
        assert sim.solve_static(tol=1e-12, solver="newton").converged
        out.append(sim.state.u[model.X[:, 0] > 0])
    assert np.abs(out[0] - out[1]).max() <= 1e-9 * np.abs(out[1]).max()


def test_the_tangent_of_a_face_clamp_is_the_derivative_and_symmetric():
    """The ghosts follow their mirrors inside the force, so the coloured tangent must see the
    mirrors as neighbours; the forces derive from an energy of the free particles (the ghosts
    store none), so K is symmetric."""
    model = lf.ModelBuilder(2, 0.01)
    model.add_box("b", (8, 4), STEELISH)
    model.add(lf.fixed(lf.face_region("clamp", 0, "min", 2, 0.01), 2, at="face"))
    model = model.build(lf.SolidOptions(strain="linear"))
    sim = lf.Simulation(model, log=None)
    rng = np.random.default_rng(3)
    free = sim.free
    sim.state.u[:] = 1e-4 * model.dx * rng.standard_normal(sim.state.u.shape) * free
    k = Tangent(model, sim.state, sim.forces, free).assemble(None)
    dofs = free.ravel() > 0
    v = np.zeros(model.n * 2)
    v[dofs] = rng.standard_normal(int(dofs.sum()))
    h, u0 = 1e-6 * model.dx, sim.state.u.copy()
    fs = []
    for sign in (1, -1):
        sim.state.u[:] = u0 + sign * h * v.reshape(u0.shape)
        sim.forces(sim.state)
        fs.append(sim.state.force.ravel()[dofs].copy())
    ref = -(fs[0] - fs[1]) / (2 * h)
    assert np.linalg.norm(k @ v[dofs] - ref) <= 1e-5 * np.linalg.norm(ref)
    assert abs(k - k.T).max() <= 1e-6 * abs(k).max()


def test_newton_and_relaxation_agree_on_a_face_clamp():
    model = cantilever(2, "face")
    a = lf.Simulation(model, log=None)
    assert a.solve_static(tol=1e-9, solver="newton").converged
    b = lf.Simulation(model, log=None)
    assert b.solve_static(tol=1e-9, solver="relaxation", max_iter=10**6).converged
    assert np.abs(a.state.u - b.state.u).max() <= 1e-6 * np.abs(b.state.u).max()


def test_a_face_condition_needs_a_face_and_a_mirror_for_every_ghost():
    dx = 0.01
    b = lf.ModelBuilder(2, dx)
    b.add_box("b", (6, 3), STEELISH)
    b.add(lf.fixed(lf.box_region("corner", (0.0, 0.0), (0.02, 0.03)), 2, at="face"))
    with pytest.raises(lf.InputError, match="face region"):
        b.build()
    b = lf.ModelBuilder(2, dx)
    b.add_box("b", (3, 3), STEELISH)  # two layers held, one beyond: no mirror for the outer
    b.add(lf.fixed(lf.face_region("clamp", 0, "min", 2, dx), 2, at="face"))
    with pytest.raises(lf.InputError, match="mirror point"):
        b.build()
    b = lf.ModelBuilder(2, dx)
    b.add_box("b", (6, 3), STEELISH)
    b.add(lf.Displacement(lf.face_region("clamp", 0, "min", 2, dx), (0.0, 0.0), at="edge"))
    with pytest.raises(lf.InputError, match='"particles" or "face"'):
        b.build()
    b = lf.ModelBuilder(2, dx)
    b.add_box("b", (6, 3), STEELISH)
    b.add(lf.fixed(lf.face_region("clamp", 0, "min", 2, dx), 2, at="face"))
    with pytest.raises(lf.InputError, match="correspondence"):
        b.build(lf.SolidOptions(model="pair_bond"))


def test_a_case_file_takes_the_face_option():
    case = lf.Case.from_dict(
        __import__("lagfsi.validation.cases", fromlist=["data"]).data("cantilever")
    )
    data = case.data
    for c in data["conditions"]:
        if c["type"] == "fixed":
            c["at"] = "face"
    model = lf.Case.from_dict(data).build()
    assert model.ghosts is not None and model.ghosts.idx.size > 0
    for c in data["conditions"]:
        if c["type"] == "fixed":
            c["at"] = "middle"
    with pytest.raises(lf.InputError, match="at"):
        lf.Case.from_dict(data).build()


def test_the_forces_with_face_conditions_are_minus_the_gradient_of_the_energy():
    """The energy of the free particles, the ghosts following their mirrors: its central
    difference along each free component against the force (svk, finite strain)."""
    dx = 0.01
    b = lf.ModelBuilder(2, dx)
    b.add_box("b", (8, 4), STEELISH)
    b.add(lf.fixed(lf.face_region("clamp", 0, "min", 2, dx), 2, at="face"))
    b.add(lf.roller(lf.face_region("end", 0, "max", 2, dx), 0, 2, 1e-5, at="face"))
    model = b.build()
    sim = lf.Simulation(model, log=None)
    s = sim.state
    rng = np.random.default_rng(5)
    s.u[:] = 2e-3 * dx * rng.standard_normal(s.u.shape) * sim.free
    sim.forces(s)
    f = s.force.copy()
    h = 1e-7 * dx
    for i, a in zip(*np.nonzero(sim.free > 0), strict=True):
        s.u[i, a] += h
        ep = lf.strain_energy(model, s)
        s.u[i, a] -= 2 * h
        em = lf.strain_energy(model, s)
        s.u[i, a] += h
        assert -(ep - em) / (2 * h) == pytest.approx(f[i, a], rel=1e-5, abs=1e-6 * np.abs(f).max())


def test_an_undamped_cantilever_clamped_at_the_face_keeps_its_energy():
    """The clamp at the face is conservative: total energy (the free particles' kinetic and
    strain energy) within 0.5 % over 20 periods of the first bending mode."""
    dx = 0.01
    b = lf.ModelBuilder(2, dx)
    b.add_box("beam", (18, 4), lf.STEEL, origin=(-2 * dx, 0.0))
    b.add(lf.fixed(lf.face_region("clamp", 0, "min", 2, dx), 2, at="face"))
    sim = lf.Simulation(b.build(), log=None)
    m, s = sim.model, sim.state
    L, Hb = 16 * dx, 4 * dx
    s.v[:, 1] = 0.5 * (np.clip(m.X[:, 0], 0, None) / L) ** 2 * sim.free[:, 1]
    assert energy_drift(sim, L, Hb) < 0.005
    assert np.abs(s.u[:, 1]).max() > 1e-6  # it did vibrate
