"""The wall guard of Adami walls (lagfsi.walls, FluidOptions.wall_guard): its formula against a
NumPy oracle, what it guards and what it leaves alone, and why it is there."""

import dataclasses
import math

import numpy as np
import pytest

from lagfsi.core.geometry import Box
from lagfsi.errors import InputError
from lagfsi.fluid.builder import FluidBuilder
from lagfsi.fluid.liquid import Fluid
from lagfsi.fluid.model import FluidState
from lagfsi.fluid.options import FluidOptions
from lagfsi.fluid.simulation import FluidSimulation
from lagfsi.fluid.step import VerletList, fluid_rates

G = 9.81
WATER20 = Fluid(rho0=1000.0, c0=20.0, name="water, c0 = 20 m/s")


def _rates(model, i, point, velocity=None):
    """The state at the model's start with fluid row ``i`` moved to ``point`` (and given
    ``velocity``), every rate evaluated; returns the state and row i's current index."""
    s = FluidState.initial(model)
    s.x[i] = point
    if velocity is not None:
        s.v[i] = velocity
    nl = VerletList(model)
    nl.update(s, force=True)
    fluid_rates(model, s, nl)
    return s, int(np.flatnonzero(s.ids == i)[0])


def _oracle(x_i, v_i, x_w, v_w, dx, dim, c0, h):
    """sum over wall particles closer than r_g of [w^2 (r_g - r) + w max(0, approach)] n."""
    r_g = 0.5 * math.sqrt(dim) * dx
    omega = c0 / h
    d = x_i - x_w
    r = np.linalg.norm(d, axis=1)
    near = r < r_g
    n = d[near] / r[near, None]
    approach = np.maximum(-np.einsum("ij,ij->i", v_i - v_w[near], n), 0.0)
    mag = omega**2 * (r_g - r[near]) + omega * approach
    return (mag[:, None] * n).sum(axis=0), int(near.sum())


@pytest.mark.parametrize("dim", [2, 3])
def test_guard_is_its_formula(dim):
    """The guard's part of a particle's acceleration (guard on minus guard off, all else equal)
    is the module docstring's sum, for a particle past the floor's face in a lattice gap and
    moving into it: 2 (2-D) or 4 (3-D) wall particles in range."""
    dx = 0.01
    b = FluidBuilder(dim, dx, WATER20, gravity=(0.0,) * (dim - 1) + (-G,))
    b.add_fluid(Box((0.0,) * dim, (4 * dx,) * dim))
    b.add_wall("floor", Box((-3 * dx,) * (dim - 1) + (-4 * dx,), (7 * dx,) * (dim - 1) + (0.0,)))
    point = np.array([2.0 * dx] * (dim - 1) + [-0.2 * dx])  # a gap's centre, 0.2 dx deep
    velocity = np.array([0.3] + [0.0] * (dim - 2) + [-1.5])
    acc = {}
    for guard in (True, False):
        model = b.build(FluidOptions(wall_guard=guard))
        s, j = _rates(model, 0, point, velocity)
        acc[guard] = s.a[j].copy()
    nf = model.n_fluid
    expect, contacts = _oracle(point, velocity, s.x[nf:], s.v[nf:], dx, dim, 20.0, model.h)
    assert contacts == 2 ** (dim - 1)
    assert np.allclose(acc[True] - acc[False], expect, rtol=1e-10, atol=1e-9)
    assert expect[-1] > 1e3  # it pushes up, hard


def test_guard_leaves_a_sound_run_alone():
    """No particle of a settling tank comes within r_g of a wall particle: a run with the guard
    is bit-for-bit the run without it."""
    dx = 0.01
    b = FluidBuilder(2, dx, WATER20, gravity=(0.0, -G))
    b.add_fluid(Box((0.0, 0.0), (0.1, 0.15)), pressure=lambda x: 1000 * G * (0.15 - x[:, 1]))
    b.add_tank((0.0, 0.0), (0.1, 0.2))
    x = {}
    for guard in (True, False):
        sim = FluidSimulation(b.build(FluidOptions(wall_guard=guard)), log=None)
        sim.run(t_end=0.05)
        x[guard] = sim.fields()["x"]
    assert np.array_equal(x[True], x[False])


def test_guard_skips_the_rows_of_an_fsi_solid():
    """Wall rows counted in n_solid_wall (an FSI solid's particles, last) are not guarded: the
    solid gets the fluid's reaction only through the coupling, and a guard force there would
    have none."""
    dx = 0.01
    b = FluidBuilder(2, dx, WATER20)
    b.add_fluid(Box((0.0, 0.0), (0.04, 0.04)))
    b.add_wall("floor", Box((-0.03, -0.04), (0.07, 0.0)))
    point = (0.02, -0.2 * dx)
    on = b.build(FluidOptions())
    as_solid = dataclasses.replace(on, n_solid_wall=on.n_wall)
    off = b.build(FluidOptions(wall_guard=False))
    a = [_rates(m, 0, point)[0] for m in (on, as_solid, off)]
    j = [int(np.flatnonzero(s.ids == 0)[0]) for s in a]
    assert a[0].a[j[0], 1] - a[2].a[j[2], 1] > 1e3
    assert np.array_equal(a[1].a[j[1]], a[2].a[j[2]])


def test_why_adami_walls_need_the_guard():
    """A bottom-row particle of a 7 cm pool (the elastic gate's, dx = 1.25 mm, c0 = 20 m/s)
    pushed down past the floor's face: the extrapolated wall pressure holds it back with at
    most ~200 m/s^2, a push that peaks near 0.3 dx past the face and falls as the particle
    sinks further (the nearest wall particles' pushes turn sideways). The guard takes over
    at the face: over 60 times that push 0.1-0.4 dx past it, in a gap or above a wall
    particle. In a gap its own two pushes also turn sideways as the particle nears the first
    wall row's level (8 times the wall's push at 0.49 dx), but a particle has to get through
    the stiff part to be there."""
    dx, H = 0.00125, 0.07
    b = FluidBuilder(2, dx, WATER20, gravity=(0.0, -G))
    b.add_fluid(Box((0.0, 0.0), (40 * dx, H)), pressure=lambda x: 1000 * G * (H - x[:, 1]))
    b.add_wall("floor", Box((-10 * dx, -4 * dx), (50 * dx, 0.0)))
    depths = (0.0, -0.1, -0.2, -0.3, -0.4, -0.49)
    push = {}
    for guard in (False, True):
        model = b.build(FluidOptions(wall_guard=guard, clamp_pressure=True))
        x0 = FluidState.initial(model).x
        i = int(np.argmin(np.hypot(x0[: model.n_fluid, 0] - 20.5 * dx, x0[: model.n_fluid, 1])))
        for where, x_off in (("above", 0.0), ("gap", 0.5)):
            ay = []
            for y in depths:
                s, j = _rates(model, i, ((20.5 + x_off) * dx, y * dx))
                ay.append(s.a[j, 1])
            push[guard, where] = np.array(ay)
    for where in ("above", "gap"):
        adami = push[False, where]
        assert adami.max() < 250.0
        assert adami[-1] < adami.max()  # the push falls past its peak
        assert np.all(push[True, where][1:-1] > 60 * adami.max())
        assert push[True, where][-1] > 5 * adami.max()


def test_wall_guard_must_be_a_bool():
    with pytest.raises(InputError, match="fluid_options.wall_guard"):
        FluidOptions(wall_guard="yes")
