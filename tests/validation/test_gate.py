"""Dam break on an elastic gate (docs/validation.md §8): set-up, t = 0 load, a short coarse run.

References: the hydrostatic resultant on the gate's wetted span, F = rho0 g (H y_top -
y_top^2 / 2) per metre of depth; the inextensible cantilever's kinematics, a tip that swings
out by u_x rises by u_y = c u_x^2 / L (c = (1/2) int_0^1 phi'(s)^2 ds for the deflected shape
phi with phi(1) = 1: 0.571 under a uniform load, 0.600 under a tip load, 0.688 for the first
vibration mode); Timoshenko's cantilever for the gate alone; SPHinXsys's peak for the full case
(``lagfsi validate gate``, slow).
"""

from __future__ import annotations

import functools

import numpy as np
import pytest

from lagfsi.errors import InputError, SimulationError
from lagfsi.fsi.simulation import CoupledSimulation
from lagfsi.validation.gate import (
    CLAMP_Y,
    FULL_DX,
    GATE_THICKNESS,
    GATE_X,
    RHO0,
    SPHINXSYS_PEAK_DX,
    TEST_DX,
    WALL_TOP,
    WATER_HEIGHT,
    G,
    build_gate,
    gate,
    gate_models,
    gate_rows,
    plot_gate,
    run_gate,
    static_bending,
    tip_particles,
    write_series_csv,
)


def test_set_up_at_the_validation_resolution():
    sim = build_gate(FULL_DX)
    m, fm = sim.solid.model, sim.fluid
    X = m.X
    # 4 particles across the 5 mm gate, 63 free rows (centres up to 78.125 mm), 4 clamped
    assert sorted(set(np.round((X[:, 0] - GATE_X) / FULL_DX - 0.5).astype(int))) == [0, 1, 2, 3]
    free, rows = gate_rows(FULL_DX)
    assert (free, rows) == (63, 67)
    clamp = m.region("clamp")
    assert clamp.size == 4 * 4 and np.all(X[clamp, 1] > CLAMP_Y)
    assert np.all(X[np.setdiff1d(np.arange(m.n), clamp), 1] < CLAMP_Y)
    # no fixed wall particle within dx/2 of a gate particle: the holder and the floor continue
    # the gate's lattice, exactly dx away
    fixed = fm.wall_x[: fm.n_wall - m.n]
    d = np.sqrt(np.min(np.sum((fixed[:, None, :] - X[None, :, :]) ** 2, axis=2)))
    assert d == pytest.approx(FULL_DX, rel=1e-9)
    # the free end rests on the floor: its row sits dx above the floor's top row
    row, corner = tip_particles(m)
    floor_top = fixed[fixed[:, 1] < 0.0, 1].max()
    assert X[row, 1] - floor_top == pytest.approx(np.full(4, FULL_DX), rel=1e-9)
    assert X[corner, 0] == pytest.approx(GATE_X + GATE_THICKNESS - FULL_DX / 2)
    # the holder closes the tank above the gate to above the water
    holder = fixed[
        (fixed[:, 0] > GATE_X) & (fixed[:, 0] < GATE_X + GATE_THICKNESS) & (fixed[:, 1] > 0)
    ]
    assert holder[:, 1].min() == pytest.approx(rows * FULL_DX + FULL_DX / 2)
    assert holder[:, 1].max() > WATER_HEIGHT and WALL_TOP > WATER_HEIGHT


@pytest.mark.parametrize("dx", [TEST_DX, FULL_DX])
def test_initial_load_is_the_hydrostatic_resultant(dx):
    # at t = 0 the water's hydrostatic pressure pushes the gate's wetted span 0..y_top with
    # rho0 g (H y_top - y_top^2/2). The SPH sums at the span's two ends (the floor corner, the
    # junction with the holder) miss part of a kernel width of load, an O(h / y_top) error:
    # measured -1.6 % at dx = 2.5 mm and -1.1 % at 1.25 mm
    sim = build_gate(dx)
    y_top = gate_rows(dx)[1] * dx
    ref = RHO0 * G * (WATER_HEIGHT * y_top - y_top**2 / 2)
    fx, fy = sim.f_solid.sum(axis=0)
    assert fx == pytest.approx(ref, rel=0.02)
    assert abs(fy) < 0.01 * ref


def test_initial_load_error_falls_with_dx():
    err = {}
    for dx in (TEST_DX, FULL_DX):
        y_top = gate_rows(dx)[1] * dx
        ref = RHO0 * G * (WATER_HEIGHT * y_top - y_top**2 / 2)
        err[dx] = abs(build_gate(dx).f_solid[:, 0].sum() / ref - 1)
    assert err[FULL_DX] < 0.8 * err[TEST_DX]


def test_solid_wall_acceleration_is_unstable_for_the_rubber_gate():
    # the reason the gate runs with wall_acceleration="none" (lagfsi.coupling): with the solid's
    # own acceleration in the Adami extrapolation the light gate's feedback runs away
    # (measured: 24 steps undamped; with the gate's Kelvin–Voigt damping, a leak at step 264).
    # If the coupling learns to take it stably, this fails
    solid, fluid = gate_models(TEST_DX)
    sim = CoupledSimulation(solid, fluid, log=None)  # the default: the solid's acceleration
    with pytest.raises(SimulationError):
        sim.run(steps=600)


@functools.cache
def _coarse_run():
    return run_gate(TEST_DX, t_end=0.05, record_every=5e-4)


def test_coarse_run_opens_the_gate_without_leaks():
    r = _coarse_run()
    assert r["error"] is None
    s = r["series"]
    assert s[-1, 0] >= 0.05 and np.all(np.isfinite(s))
    # the tip swings downstream and, past a few mm, lifts off the floor
    assert s[-1, 1] > 0.005 and s[-1, 2] > 0.0
    assert np.all(np.diff(s[s[:, 0] > 0.01, 1]) > 0)  # still opening at 0.05 s


def test_coarse_tip_follows_the_inextensible_cantilever():
    # u_y = c u_x^2 / L with c between the static uniform-load (0.571) and first-mode (0.688)
    # shapes, while u_x / L is small enough (< 1/4) for the second-order kinematics
    r = _coarse_run()
    s = r["series"]
    L = r["free_length"]
    sel = (s[:, 1] > 0.08 * L) & (s[:, 1] < 0.25 * L)
    assert sel.sum() >= 5
    c = s[sel, 2] * L / s[sel, 1] ** 2
    assert np.all((c > 0.571 * 0.9) & (c < 0.688 * 1.1)), c


def test_series_file_and_plot(tmp_path):
    r = _coarse_run()
    csv = write_series_csv(r, str(tmp_path / "tip.csv"))
    data = np.loadtxt(csv, delimiter=",", skiprows=1)
    assert data.shape == r["series"].shape and np.allclose(data, r["series"], rtol=1e-6)
    with open(csv) as fh:
        assert fh.readline().strip() == "t_s,row_ux_m,row_uy_m,corner_ux_m,corner_uy_m"
    png = plot_gate(r, str(tmp_path / "tip.png"))
    with open(png, "rb") as fh:
        assert fh.read(8) == b"\x89PNG\r\n\x1a\n"


def test_bad_input_is_refused_with_the_field_named():
    with pytest.raises(InputError, match="dx"):
        build_gate(0.003)  # 5 mm / 3 mm is not a whole number of particles
    with pytest.raises(InputError, match="dx"):
        build_gate(0.005)  # one particle across
    with pytest.raises(InputError, match="c0"):
        build_gate(TEST_DX, c0=10.0)  # below 10 sqrt(2 g H) = 16.6 m/s
    assert build_gate(TEST_DX).options.wall_acceleration == "none"


@pytest.mark.parametrize("dx", [FULL_DX, FULL_DX / 2], ids=["4 across", "8 across"])
def test_gate_alone_bends_like_a_cantilever(dx):
    """The order-2 gate within 3 % of Timoshenko (order 1 was 18 % too soft at 4 across)."""
    b = static_bending(dx)
    assert b["converged"]
    assert b["tip"] == pytest.approx(b["reference"], rel=0.03)


@pytest.mark.slow
def test_full_case_peak_against_sphinxsys():
    res = gate(static_check=False)
    q = res.quantities["peak_tip_dx"]
    assert q.reference == SPHINXSYS_PEAK_DX
    assert q.passed, (q.value, q.note)
    assert 0.0 < res.parameters["peak_tip_dx_time_s"] <= 0.4
