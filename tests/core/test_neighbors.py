"""Cell-linked list against the brute-force oracle."""

import numba
import numpy as np
import pytest

from lagfsi.core.geometry import Box, fill
from lagfsi.core.neighbors import brute_force_csr, neighbor_csr
from lagfsi.errors import InputError, SimulationError


def _same(a, b):
    return np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("radius", [0.03, 0.1, 0.37, 2.0])
def test_random_points_match_brute_force(dim, radius):
    x = np.random.default_rng(dim).random((700, dim))
    assert _same(neighbor_csr(x, radius), brute_force_csr(x, radius))


@pytest.mark.parametrize("dim", [2, 3])
def test_lattice_match_brute_force_and_counts(dim):
    dx = 0.1
    x = fill(Box.from_counts((6,) * dim, dx), dx)
    got = neighbor_csr(x, 1.99 * dx)
    assert _same(got, brute_force_csr(x, 1.99 * dx))
    counts = np.diff(got[0])
    assert counts.max() == 3**dim - 1  # interior: the touching cubes
    assert counts.min() == 2**dim - 1  # corner


def test_rows_sorted_no_self_and_symmetric():
    x = np.random.default_rng(1).random((400, 3))
    off, idx = neighbor_csr(x, 0.2)
    pairs = set()
    for i in range(x.shape[0]):
        row = idx[off[i] : off[i + 1]]
        assert np.all(np.diff(row) > 0) and i not in row
        pairs.update((i, int(j)) for j in row)
    assert all((j, i) in pairs for i, j in pairs)


def test_thread_count_does_not_change_result():
    x = np.random.default_rng(2).random((3000, 2))
    n0 = numba.get_num_threads()
    n_many = numba.config.NUMBA_NUM_THREADS  # all numba may use (the session runs one)
    try:
        numba.set_num_threads(1)
        one = neighbor_csr(x, 0.05)
        numba.set_num_threads(n_many)
        many = neighbor_csr(x, 0.05)
    finally:
        numba.set_num_threads(n0)
    assert _same(one, many)


def test_degenerate_inputs():
    off, idx = neighbor_csr(np.zeros((0, 2)), 1.0)
    assert off.tolist() == [0] and idx.size == 0
    off, idx = neighbor_csr(np.zeros((1, 3)), 1.0)
    assert off.tolist() == [0, 0]
    with pytest.raises(InputError, match="radius"):
        neighbor_csr(np.zeros((3, 2)), -1.0)
    with pytest.raises(InputError, match="positions"):
        neighbor_csr(np.zeros((3, 4)), 1.0)
    bad = np.zeros((3, 2))
    bad[1, 0] = np.nan
    with pytest.raises(SimulationError, match="particle 1"):
        neighbor_csr(bad, 1.0)
    far = np.array([[0.0, 0.0], [1e9, 0.0]])
    with pytest.raises(SimulationError, match="left the domain"):
        neighbor_csr(far, 1e-3)


def test_a_large_thin_ring_is_sparse_not_a_flown_particle():
    """A ring of radius 300 dx, 3 layers thick (5.6k particles in ~360k cells of dx, 64 per
    particle being the flown-away threshold), is searched, matching the brute force; the same
    ring with one particle 1000 radii away is refused, naming that particle."""
    dx = 0.01
    rings = []
    for k in range(3):
        r = (300 + k) * dx
        t = np.linspace(0, 2 * np.pi, round(2 * np.pi * r / dx), endpoint=False)
        rings.append(np.stack([r * np.cos(t), r * np.sin(t)], 1))
    x = np.concatenate(rings)
    assert _same(neighbor_csr(x, 1.5 * dx), brute_force_csr(x, 1.5 * dx))
    far = x.copy()
    far[17] = [1000 * 3.0, 0.0]
    with pytest.raises(SimulationError, match="particle 17 .*left the domain"):
        neighbor_csr(far, 1.5 * dx)


def test_max_move2_is_the_largest_squared_displacement():
    from lagfsi.core.neighbors import max_move2

    rng = np.random.default_rng(11)
    x0 = rng.random((500, 3))
    x = x0 + rng.normal(0, 1e-3, x0.shape)
    assert max_move2(x, x0) == np.max(np.sum((x - x0) ** 2, axis=1))
    # only the rows of x_built count (the fluid rows of a fluid + wall array)
    x[-1] += 1.0
    assert max_move2(x, x0[:-1]) < 1e-4


def test_a_particle_flung_far_away_is_a_simulation_error_not_an_overflow():
    """Finite but huge positions (a run gone unstable) overflow no integer in the grid: the
    search says which particle left the domain."""
    import pytest

    from lagfsi.core import neighbor_csr, neighbor_csr_periodic
    from lagfsi.errors import SimulationError

    x = np.random.default_rng(0).random((50, 2))
    x[7] = [1e300, 0.5]
    with pytest.raises(SimulationError, match="particle 7"):
        neighbor_csr(x, 0.1)
    with pytest.raises(SimulationError, match="particle 7"):
        neighbor_csr_periodic(x, 0.1, lower=[0.0, 0.0], period=[0.0, 1.0])
