"""Conservation: the internal forces are the exact gradient of the stored energy (elastic plus
hourglass), and an undamped elastic vibration keeps its total energy."""

import numpy as np
import pytest

import lagfsi as lf
from lagfsi.solid.results import strain_energy
from tests.helpers import block, energy_drift, forces_at


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("strain", ["svk", "linear"])
def test_forces_are_minus_the_energy_gradient(dim, strain):
    m = block(dim, 5, options=lf.SolidOptions(strain=strain, hourglass=2.0))
    rng = np.random.default_rng(4)
    u = 1e-4 * rng.standard_normal(m.X.shape)
    f, s = forces_at(m, u)
    h = 1e-9
    for k in rng.choice(u.size, 10, replace=False):
        s.u[:] = u
        s.u.flat[k] += h
        ep = strain_energy(m, s)
        s.u.flat[k] -= 2 * h
        em = strain_energy(m, s)
        assert -(ep - em) / (2 * h) == pytest.approx(
            f.flat[k], rel=1e-5, abs=1e-6 * np.abs(f).max()
        )


def test_undamped_cantilever_keeps_its_energy_over_20_periods():
    """A clamped steel cantilever (16 x 4 particles, plane strain) released with a bending
    velocity: total energy within 0.5 % over 20 periods of its first bending mode."""
    dx = 0.01
    b = lf.ModelBuilder(2, dx)
    b.add_box("beam", (16, 4), lf.STEEL)
    b.add(lf.fixed(lf.face_region("clamp", 0, "min", 2, dx), 2))
    sim = lf.Simulation(b.build(), log=None)
    m, s = sim.model, sim.state
    L, H = 16 * dx, 4 * dx
    s.v[:, 1] = 0.5 * (m.X[:, 0] / L) ** 2 * sim.free[:, 1]
    assert energy_drift(sim, L, H) < 0.005
    assert max(np.abs(s.u[:, 1])) > 1e-6  # it did vibrate
