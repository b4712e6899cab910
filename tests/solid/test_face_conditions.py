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
from tests.helpers import STEELISH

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


@pytest.mark.parametrize("at, length", [("face", 14), ("particles", 16)])
def test_a_bar_is_stretched_over_the_length_between_where_its_grips_act(at, length):
    """Uniaxial stress sigma = E delta / L, L in dx: at the faces 14 (18 rows less two grips of
    two layers), at the particles 16 (between the centres of the grips' outer layers)."""
    delta = 1e-6
    model = stretched_bar(at, delta=delta)
    sim = lf.Simulation(model, log=None)
    assert sim.solve_static(tol=1e-12, solver="newton").converged
    sigma = lf.stress(model, sim.state)
    inner = (sim.free[:, 1] > 0) & (np.abs(model.X[:, 1] - model.X[:, 1].mean()) < 0.03)
    expected = E * delta / (length * model.dx)
    assert np.abs(sigma[inner, 1, 1] / expected - 1).max() < 1e-8
    assert np.abs(sigma[inner, 0, 0]).max() < 1e-8 * expected  # the sides are free
    if at == "face":  # the ghosts show the grips' own displacement
        grip = model.regions["grip"]
        assert np.all(sim.state.u[grip, 1] == delta)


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
    at the face acts within a quarter dx of it."""
    assert abs(clamp_shift(n, "face")) < 0.25
    assert clamp_shift(n, "particles") > 0.6


def test_the_tangent_of_a_face_clamp_is_the_derivative_and_symmetric():
    """The ghosts follow their mirrors inside the force, so the coloured tangent must see the
    mirrors as neighbours; for a linear material the mirrored body keeps K symmetric."""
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
