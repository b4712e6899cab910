"""Internal forces of the bonded solid: conservation, objectivity, hourglass control."""

import numpy as np
import pytest

from lagfsi.solid.model import SolidOptions
from lagfsi.solid.results import stress
from tests.helpers import block, forces_at, rotation

MODELS = [
    SolidOptions(),
    SolidOptions(strain="linear"),
    SolidOptions(model="pair_bond"),
    SolidOptions(horizon_dx=2.5, hourglass=3.0),
]


def _torque(x, f):
    if x.shape[1] == 2:
        return np.sum(x[:, 0] * f[:, 1] - x[:, 1] * f[:, 0])
    return np.sum(np.cross(x, f), axis=0)


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("opts", MODELS, ids=lambda o: f"{o.model}-{o.strain}-{o.horizon_dx}")
def test_linear_momentum_conserved_to_roundoff(dim, opts):
    m = block(dim, 6, options=opts)
    u = 1e-4 * np.random.default_rng(0).standard_normal(m.X.shape)
    f, _ = forces_at(m, u)
    scale = np.abs(f).max()
    assert scale > 0
    assert np.all(np.abs(f.sum(axis=0)) < 1e-12 * scale * m.n)


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize(
    "opts", [SolidOptions(), SolidOptions(model="pair_bond")], ids=["svk", "pair"]
)
def test_angular_momentum_conserved_under_large_rotation(dim, opts):
    """Random strain on top of a 40 degree rotation: the torque of internal forces vanishes."""
    m = block(dim, 6, options=opts)
    R = rotation(dim, np.deg2rad(40))
    rng = np.random.default_rng(1)
    x = (m.X + 1e-4 * rng.standard_normal(m.X.shape)) @ R.T
    f, _ = forces_at(m, x - m.X)
    lever = np.abs(x).max()
    assert np.all(np.abs(_torque(x, f)) < 1e-11 * np.abs(f).max() * lever * m.n)


@pytest.mark.parametrize("opts", MODELS, ids=lambda o: f"{o.model}-{o.strain}-{o.horizon_dx}")
def test_forces_are_deterministic(opts):
    """Gather kernels: the same input gives bit-identical forces on every call."""
    m = block(2, 5, options=opts)
    u = 1e-3 * np.random.default_rng(3).standard_normal(m.X.shape)
    f1, _ = forces_at(m, u)
    f2, _ = forces_at(m, u)
    assert np.array_equal(f1, f2)  # deterministic


@pytest.mark.parametrize("dim", [2, 3])
def test_rigid_motion_gives_no_force_and_no_stress(dim):
    m = block(dim, 5)
    R = rotation(dim, np.deg2rad(70))
    x = m.X @ R.T + 0.3
    f, s = forces_at(m, x - m.X)
    E = m.materials[0].E
    assert np.abs(f).max() < 1e-9 * E * m.dx ** (dim - 1)
    assert np.abs(stress(m, s)).max() < 1e-8 * E


@pytest.mark.parametrize("dim", [2, 3])
def test_affine_motion_has_no_hourglass_force_inside(dim):
    """Uniform stretch: interior forces vanish with and without hourglass control, and the
    hourglass term changes nothing anywhere (it acts only on non-affine motion)."""
    grad = 1e-4 * np.arange(1, dim * dim + 1).reshape(dim, dim)
    m0 = block(dim, 8, options=SolidOptions(hourglass=0.0))
    m1 = block(dim, 8, options=SolidOptions(hourglass=5.0))
    f0, _ = forces_at(m0, m0.X @ grad.T)
    f1, _ = forces_at(m1, m1.X @ grad.T)
    assert np.allclose(f0, f1, rtol=0, atol=1e-9 * np.abs(f0).max())


def _checkerboard_frequency(dim, alpha):
    m = block(dim, 12 if dim == 3 else 20, options=SolidOptions(hourglass=alpha))
    idx = np.round(m.X / m.dx - 0.5).astype(int)
    n = idx.max() + 1
    inner = np.all((idx >= 4) & (idx < n - 4), axis=1)
    u = np.zeros_like(m.X)
    u[:, 0] = 1e-9 * (-1.0) ** idx.sum(axis=1) * inner
    f, _ = forces_at(m, u)
    rayleigh = -np.sum(f * u) / np.sum(m.mass[:, None] * u * u)
    c_p = m.materials[0].p_wave_speed(m.plane)
    return np.sqrt(max(rayleigh, 0.0)) * m.dx / c_p


@pytest.mark.parametrize("dim", [2, 3])
def test_hourglass_control_stiffens_the_checkerboard_mode(dim):
    """The checkerboard is a zero-energy mode of the kernel-corrected gradient (F = I for it);
    only its window edges cost energy without control. The default control makes it as stiff
    as an ordinary short wave."""
    free = _checkerboard_frequency(dim, 0.0)
    controlled = _checkerboard_frequency(dim, SolidOptions().hourglass)
    assert free < 0.2
    assert controlled > 2.5 * free and controlled > 0.4


@pytest.mark.parametrize("layout", ["lattice", "polar"])
def test_weight_classes_reproduce_every_bond_weight_exactly(layout):
    """The model keeps the bond weights as a table of distinct values and a small class per
    bond (1 byte on a lattice instead of 8): table[class] must be bond_weights bit for bit."""
    from lagfsi.solid.correspondence import bond_weights
    from lagfsi.validation.lame import ring_builder

    model = block(3) if layout == "lattice" else ring_builder(layout="polar").build()
    ref = bond_weights(model.X, model.bond_offsets, model.bond_indices, model.h)
    got = model.weight_table[model.weight_class]
    assert np.array_equal(got, ref)
    assert np.all(np.diff(model.weight_table) > 0)  # distinct and sorted
    if layout == "lattice":
        # 3 bond lengths, each in a few rounding variants of X_j - X_i
        assert model.weight_class.dtype == np.uint8 and 3 <= model.weight_table.size <= 256
