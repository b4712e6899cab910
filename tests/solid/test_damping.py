"""Kelvin–Voigt damping of the solid (SolidOptions.viscosity): it removes energy at the
modal rate beta omega dx/(2 c_P), leaves rigid motion alone at any rotation, conserves
momentum, and does not change static answers."""

from __future__ import annotations

import numpy as np
import pytest

import lagfsi as lf
from lagfsi.errors import InputError
from lagfsi.solid.results import strain_energy


def _block(beta, n=(8, 8), dim=2):
    dx = 0.01
    b = lf.ModelBuilder(dim, dx)
    b.add_box("block", n if dim == 2 else (4, 4, 4), lf.STEEL)
    return lf.Simulation(b.build(lf.SolidOptions(viscosity=beta)), log=None)


def _energy(sim):
    m, s = sim.model, sim.state
    return strain_energy(m, s) + 0.5 * np.sum(m.mass[:, None] * s.v**2)


def test_damping_removes_high_frequency_energy():
    # a free block started with a random velocity field: most of its energy sits in short
    # waves (damping ratio ~beta there, e-folding in ~1/(beta omega) ~ 8 steps of 0.3 dx/c_P at
    # beta = 0.1); the undamped run keeps its energy to Verlet's O((omega dt)^2) fluctuation
    rng = np.random.default_rng(3)
    v0 = rng.normal(size=(64, 2)) * 1e-3
    out = {}
    for beta in (0.0, 0.1):
        sim = _block(beta)
        sim.state.v[:] = v0 - v0.mean(axis=0)
        sim.forces(sim.state)
        e0 = _energy(sim)
        sim.run(steps=400)
        out[beta] = _energy(sim) / e0
    assert abs(out[0.0] - 1) < 0.02
    assert out[0.1] < 0.5


@pytest.mark.parametrize("dim", [2, 3])
def test_rigid_rotation_is_not_damped(dim):
    # the block rotated by 40 degrees and spinning: the viscous stress of a rigid motion is
    # zero (l = Fdot F^-1 is skew), so the damped and undamped forces agree
    forces = {}
    for beta in (0.0, 0.2):
        sim = _block(beta, dim=dim)
        m, s = sim.model, sim.state
        c = m.X.mean(axis=0)
        th, w = np.deg2rad(40.0), 3.0
        R = np.eye(dim)
        R[:2, :2] = [[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]]
        Wm = np.zeros((dim, dim))
        Wm[:2, :2] = [[0.0, -w], [w, 0.0]]
        x = (m.X - c) @ R.T + c
        s.u[:] = x - m.X
        s.v[:] = (x - c) @ Wm.T
        sim.forces(s)
        forces[beta] = s.f_int.copy()
    scale = np.abs(forces[0.0]).max() + 1e-30
    assert np.allclose(forces[0.2], forces[0.0], atol=1e-9 * max(scale, 1.0))


def test_damped_forces_conserve_momentum():
    rng = np.random.default_rng(4)
    sim = _block(0.2)
    sim.state.v[:] = rng.normal(size=sim.state.v.shape)
    sim.state.u[:] = 1e-6 * rng.normal(size=sim.state.u.shape)
    sim.forces(sim.state)
    f = sim.state.f_int
    assert np.all(np.abs(f.sum(axis=0)) < 1e-10 * np.abs(f).sum())


def test_static_answer_is_unchanged_and_the_step_shrinks():
    res = {}
    for beta in (0.0, 0.2):
        dx = 0.01
        b = lf.ModelBuilder(2, dx)
        b.add_box("bar", (4, 10), lf.STEEL)
        b.add(lf.fixed(lf.face_region("base", 1, "min", 2, dx), 2))
        b.add(lf.Traction(lf.face_region("top", 1, "max", 1, dx), (0.0, 1e6)))
        sim = lf.Simulation(b.build(lf.SolidOptions(viscosity=beta)), log=None)
        assert sim.solve_static(tol=1e-10).converged
        res[beta] = (sim.state.u.copy(), sim.dt)
    assert np.allclose(res[0.2][0], res[0.0][0], rtol=0, atol=1e-9 * np.abs(res[0.0][0]).max())
    assert res[0.2][1] == pytest.approx(res[0.0][1] * (np.sqrt(1.04) - 0.2))


def test_bad_viscosity_is_refused():
    with pytest.raises(InputError, match="solid.viscosity"):
        lf.SolidOptions(viscosity=0.5)
    with pytest.raises(InputError, match="solid.viscosity"):
        lf.SolidOptions(model="pair_bond", viscosity=0.1)
