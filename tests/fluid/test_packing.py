"""Particle packing (lagfsi.packing): the kernel-gradient moment against a brute-force sum, a
lattice already at rest, the paper vessel's polar water packed against its ring, and the
packed water at rest under the fluid's own momentum equation."""

import math

import numba
import numpy as np
import pytest

from lagfsi.core.kernels import KERNELS, kernel_dwdr
from lagfsi.errors import InputError
from lagfsi.fluid.packing import gradient_moment, pack_fluid_points
from lagfsi.validation.lame import PAPER_DX, PAPER_N_INNER, vessel_points
from lagfsi.validation.vessel import ATM, build_vessel

DX = PAPER_DX
A = PAPER_N_INNER * DX


def brute_moment(x, vol, n_moving, h, kernel):
    g = np.zeros((n_moving, x.shape[1]))
    for i in range(n_moving):
        for j in range(x.shape[0]):
            d = x[i] - x[j]
            r = np.linalg.norm(d)
            if 0 < r < 2 * h:
                g[i] += vol[j] * kernel_dwdr(KERNELS[kernel], r, h, x.shape[1]) / r * d
    return g


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("kernel", ["wendland_c2", "cubic_spline"])
def test_moment_matches_a_brute_force_sum(dim, kernel):
    rng = np.random.default_rng(3)
    x = rng.uniform(0, 6 * 0.01, (300, dim))
    vol = rng.uniform(0.5, 1.5, 300) * 0.01**dim
    g = gradient_moment(x, vol, 200, 0.015, kernel)
    ref = brute_moment(x, vol, 200, 0.015, kernel)
    assert np.allclose(g, ref, rtol=1e-12, atol=1e-12 * np.abs(ref).max())


def test_a_full_lattice_is_already_packed():
    """A block of lattice fluid inside three lattice layers of wall: g = 0 by symmetry, so the
    packing moves nothing."""
    ij = np.stack(np.meshgrid(np.arange(-5, 15), np.arange(-5, 15), indexing="ij"), -1)
    pts = (ij.reshape(-1, 2) + 0.5) * DX
    inside = np.all((pts > 0) & (pts < 10 * DX), axis=1)
    vol = np.full(inside.sum(), DX * DX)
    out = pack_fluid_points(pts[inside], vol, DX, pts[~inside], np.full((~inside).sum(), DX * DX))
    assert out.iterations == 0 and out.converged and out.residual < 1e-12
    assert np.array_equal(out.points, pts[inside])


@pytest.fixture(scope="module")
def packed_vessel_water():
    pts = vessel_points("polar")
    vol = np.full(pts["water_x"].shape[0], math.pi * A * A / pts["water_x"].shape[0])
    args = (pts["water_x"], vol, DX, pts["ring_x"], pts["ring_volume"])
    return pts, vol, args, pack_fluid_points(*args)


def test_polar_vessel_water_packs_against_its_ring(packed_vessel_water):
    pts, vol, _, out = packed_vessel_water
    before = np.linalg.norm(gradient_moment(
        np.vstack([pts["water_x"], pts["ring_x"]]), np.concatenate([vol, pts["ring_volume"]]),
        vol.size, 1.5 * DX), axis=1).max() * 1.5 * DX  # fmt: skip
    assert before > 0.03  # the circles are far from a rest state
    assert out.converged and out.residual <= 2e-4
    r = np.hypot(out.points[:, 0], out.points[:, 1])
    assert r.max() < A - 0.3 * DX  # nobody pushed into the ring's cells
    assert 0.05 * DX < out.max_moved < 0.6 * DX  # a rearrangement, not a new layout
    gaps = np.linalg.norm(out.points[:, None] - out.points[None], axis=2)
    assert gaps[np.triu_indices(len(r), 1)].min() > 0.85 * DX


def test_packing_is_the_same_on_one_and_two_threads(packed_vessel_water):
    *_, args, out = packed_vessel_water
    n0 = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        one = pack_fluid_points(*args, max_iter=50)
        numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)  # all numba may use
        two = pack_fluid_points(*args, max_iter=50)
    finally:
        numba.set_num_threads(n0)
    assert np.array_equal(one.points, two.points)


def test_packed_water_is_at_rest_under_the_momentum_equation():
    """After one step the vessel's water sits at a uniform 1 atm: away from the ring (which
    starts to move under the suddenly applied pressure, a real acceleration felt within 2h of
    it) what accelerates the water is the layout's residual. Packed, it is ~300x smaller than
    on circles (measured 1.2 against 424 m/s^2)."""
    accel = {}
    for pack in (False, True):
        sim = build_vessel("strain", ATM, layout="polar", pack=pack)
        sim.run(steps=1)
        r = np.hypot(*sim.fstate.x[: sim.fluid.n_fluid].T)
        interior = r < A - 4 * DX
        accel[pack] = float(np.linalg.norm(sim.fstate.a[interior], axis=1).max())
    assert accel[True] < 0.01 * accel[False]


def test_bad_packing_input_is_refused_with_the_field_named():
    pts = np.zeros((3, 2)) + np.arange(3)[:, None] * DX
    vol = np.full(3, DX * DX)
    for kwargs, field in (
        ({"points": np.zeros((3, 4))}, "packing.points"),
        ({"volume": np.zeros(3)}, "packing.volume"),
        ({"volume": np.ones(2)}, "packing.volume"),
        ({"wall_points": np.zeros((2, 3)), "wall_volume": np.ones(2)}, "packing.wall_points"),
        ({"wall_points": np.zeros((2, 2)), "wall_volume": -np.ones(2)}, "packing.wall_volume"),
        ({"dx": 0.0}, "packing.dx"),
        ({"beta": 0.9}, "packing.beta"),
        ({"tol": -1.0}, "packing.tol"),
        ({"kernel": "gauss"}, "packing.kernel"),
        ({"max_iter": -1}, "packing.max_iter"),
        ({"points": np.full((3, 2), np.nan)}, "packing.points"),
    ):
        args = {"points": pts, "volume": vol, "dx": DX} | kwargs
        with pytest.raises(InputError, match=field.replace(".", r"\.")):
            pack_fluid_points(**args)
