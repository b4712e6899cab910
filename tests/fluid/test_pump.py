"""The pump (FluidBuilder.add_fluid mass_rate, lagfsi.fluid.step.pump): water fed into a closed
box at a mass rate Q.

Reference: mass balance, M(t) = M0 + Q min(t, t_pump); water at rest in a rigid box of fixed
volume then holds rho = rho0 M(t) / M0 everywhere, so the linear EOS gives
p = K (M(t) / M0 - 1) at every particle.
"""

from __future__ import annotations

import numpy as np
import pytest

from lagfsi.case import Case
from lagfsi.core import Box
from lagfsi.errors import InputError
from lagfsi.fluid import Fluid, FluidBuilder, FluidOptions, FluidSimulation

FLUID = Fluid(rho0=1000.0, c0=20.0)  # K = 4e5 Pa: a large step
DX, N = 0.01, 10


def _box(mass_rate: float, pump_until: float = np.inf):
    b = FluidBuilder(2, DX, FLUID)
    b.add_fluid(Box((0.0, 0.0), (N * DX, N * DX)), mass_rate=mass_rate, pump_until=pump_until)
    b.add_tank((0.0, 0.0), (N * DX, N * DX), top=True)
    return FluidSimulation(b.build(FluidOptions()), log=None)


def test_a_pump_raises_the_pressure_of_water_in_a_closed_box_by_the_mass_it_adds():
    sim = _box(0.0)
    m0 = float(sim.state.mass[: sim.state.n_fluid].sum())
    q = 0.02 * m0 / 0.05  # kg/(m s): 2 % more water in 0.05 s
    sim = _box(q)
    sim.run(steps=200)
    s, nf = sim.state, sim.state.n_fluid
    total = float(s.mass[:nf].sum())
    assert total == pytest.approx(m0 + q * s.t, rel=1e-13)
    p_ref = FLUID.K * (total / m0 - 1.0)
    assert p_ref > 1000.0  # the pressure did rise (4e5 Pa x ~2 %)
    assert np.allclose(s.p[:nf], p_ref, rtol=1e-6)
    assert np.max(np.abs(s.v[:nf])) < 1e-6 * FLUID.c0  # uniform: nothing moves


def test_the_pump_stops_at_its_time_and_the_water_keeps_what_it_got():
    m0 = float(_box(0.0).state.mass[: N * N].sum())
    q, t_p = 0.01 * m0 / 0.02, 0.02
    sim = _box(q, pump_until=t_p)
    sim.run(steps=300)
    assert sim.state.t > 2 * t_p
    total = float(sim.state.mass[: sim.state.n_fluid].sum())
    assert total == pytest.approx(m0 + q * t_p, rel=1e-13)
    assert np.allclose(sim.state.p[: N * N], FLUID.K * (total / m0 - 1.0), rtol=1e-6)


def test_a_pump_is_refused_with_a_bad_rate_or_with_open_boundaries():
    b = FluidBuilder(2, DX, FLUID)
    with pytest.raises(InputError, match="mass_rate"):
        b.add_fluid(Box((0.0, 0.0), (N * DX, N * DX)), mass_rate=-1.0)
    with pytest.raises(InputError, match="pump_until"):
        b.add_fluid(Box((0.0, 0.0), (N * DX, N * DX)), mass_rate=1.0, pump_until=0.0)
    b.add_fluid(Box((0.0, 0.0), (N * DX, N * DX)), mass_rate=1.0)
    b.add_inflow("in", (-0.06, 0.0), (0.0, N * DX), "+x", (0.1, 0.0))
    with pytest.raises(InputError, match="mass_rate.*open boundaries"):
        b.build(FluidOptions())


def test_a_case_file_pumps_its_body():
    d = {
        "simulation": {"physics": "fluid", "dim": 2, "dx": DX, "steps": 50},
        "liquid": {"rho0": 1000.0, "c0": 20.0},
        "tank": {"lower": [0.0, 0.0], "upper": [N * DX, N * DX], "top": True},
        "fluid_bodies": [{"shape": {"type": "box", "lower": [0.0, 0.0],
                                    "upper": [N * DX, N * DX]},
                          "mass_rate": 40.0, "pump_until": 1e-3}],
    }  # fmt: skip
    sim = Case.from_dict(d).simulation(log=None)
    sim.run(steps=50)
    m0 = 1000.0 * DX * DX * N * N
    assert float(sim.state.mass[: N * N].sum()) == pytest.approx(m0 + 40.0 * 1e-3, rel=1e-12)
    d["fluid_bodies"][0]["mass_rate"] = -2.0
    with pytest.raises(InputError, match=r"fluid_bodies\[0\]\.mass_rate"):
        Case.from_dict(d)
