"""Boundary conditions by region, checked against equilibrium and kinematics."""

import numpy as np
import pytest

import lagfsi as lf
from tests.helpers import STEELISH

DX = 0.01


def _column(dim, counts):
    b = lf.ModelBuilder(dim, DX)
    b.add_box("col", counts, STEELISH)
    return b


def test_traction_on_top_balances_reaction_and_gives_uniaxial_stress():
    b = _column(3, (4, 12, 4))
    b.add(lf.roller(lf.face_region("base", 1, "min", 2, DX), 1, 3))
    t = -5e6  # Pa, compressive
    b.add(lf.Traction(lf.face_region("top", 1, "max", 1, DX), (0.0, t, 0.0)))
    m = b.build()
    sim = lf.Simulation(m, log=None)
    assert sim.solve_static(tol=1e-9).converged
    area = (4 * DX) ** 2
    R = lf.reaction(m, sim.state, "base")
    assert R[1] == pytest.approx(-t * area, rel=1e-7)  # equilibrium, exact
    sig = lf.stress(m, sim.state)
    mid = lf.section_average(m, sig, 1, 6 * DX)
    assert mid[1, 1] == pytest.approx(t, rel=0.01)
    assert abs(mid[0, 0]) < 0.01 * abs(t)


def test_pressure_with_given_normal_equals_traction():
    b = _column(2, (4, 8))
    top = lf.face_region("top", 1, "max", 1, DX)
    b.add(lf.Pressure(top, 2e6, normal=(0.0, 1.0)))
    m = b.build()
    total = sum(load.force.sum(axis=0) for load in m.loads)
    assert total == pytest.approx([0.0, -2e6 * 4 * DX * 1.0])


def test_pressure_uses_outward_normals_on_a_ring():
    b = lf.ModelBuilder(2, DX)
    b.add_body("ring", lf.Annulus((0.0, 0.0), 0.1, 0.14), STEELISH)
    inner = lf.Region("inner", lambda X: np.hypot(X[:, 0], X[:, 1]) < 0.1 + DX)
    b.add(lf.Pressure(inner, 1e6))
    m = b.build()
    load = m.loads[0]
    x = m.X[load.idx]
    radial = np.sum(load.force * x, axis=1) / np.linalg.norm(x, axis=1)
    assert np.all(radial > 0)  # pressure inside a ring pushes outward
    assert np.allclose(load.force.sum(axis=0), 0.0, atol=1e-6 * np.abs(load.force).sum())


@pytest.mark.parametrize("dim", [2, 3])
def test_body_force_reaction_is_the_weight(dim):
    counts = (4, 10) if dim == 2 else (3, 8, 3)
    b = _column(dim, counts)
    g = [0.0] * dim
    g[1] = -9.81
    b.add(lf.fixed(lf.face_region("base", 1, "min", 2, DX), dim)).add(lf.BodyForce(g))
    m = b.build()
    sim = lf.Simulation(m, log=None)
    assert sim.solve_static(tol=1e-9).converged
    weight = m.mass.sum() * 9.81
    assert lf.reaction(m, sim.state, "base")[1] == pytest.approx(weight, rel=1e-7)


def test_ramped_displacement_and_prescribed_velocity_follow_their_histories():
    b = _column(2, (4, 8))
    T = 2e-5
    b.add(lf.Displacement(lf.face_region("top", 1, "max", 1, DX), (None, 1e-6), ramp_time=T))
    b.add(
        lf.Velocity(
            lf.face_region(
                "left",
                0,
                "min",
                1,
                DX,
            ),
            (0.02, None),
        )
    )
    m = b.build()
    sim = lf.Simulation(m, log=None)
    sim.run(t_end=0.5 * T)
    top = m.region("top")
    expected = 1e-6 * 0.5 * (1 - np.cos(np.pi * sim.state.t / T))  # the half-cosine ramp
    assert 0.4e-6 < expected < 0.6e-6
    assert sim.state.u[top, 1] == pytest.approx(np.full(top.size, expected), rel=1e-9)
    assert sim.state.u[top, 0].std() > 0  # the free component moved on its own
    left = m.region("left")
    assert sim.state.u[left, 0] == pytest.approx(np.full(left.size, 0.02 * sim.state.t), rel=1e-9)
    sim.run(t_end=1.5 * T)
    assert sim.state.u[top, 1] == pytest.approx(np.full(top.size, 1e-6), rel=1e-12)
