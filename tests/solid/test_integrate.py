"""Time step, the stability limit, blow-up detection and the static solver."""

import numpy as np
import pytest

import lagfsi as lf
from lagfsi.solid.forces import ForceEvaluator
from lagfsi.solid.integrate import DEFAULT_SAFETY, MAX_COURANT
from lagfsi.solid.state import State
from tests.helpers import STEELISH, block


def _critical_courant(model, iters=300):
    """2 / omega_max in units of dx / c_P, omega_max^2 the top eigenvalue of M^-1 K (power
    iteration on finite differences of the force)."""
    fe = ForceEvaluator(model)
    s = State.at_rest(model.n, model.dim)
    rng = np.random.default_rng(0)
    v = rng.standard_normal(model.X.shape)
    eps = 1e-9
    lam = 0.0
    for _ in range(iters):
        v /= np.linalg.norm(v)
        s.u[:] = eps * v
        fe(s)
        w = -s.a / eps
        lam = float(np.sum(w * v))
        v = w
    c_p = model.materials[0].p_wave_speed(model.plane)
    return 2.0 / np.sqrt(lam) * c_p / model.dx


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize(
    "opts",
    [
        lf.SolidOptions(),
        lf.SolidOptions(model="pair_bond"),
        lf.SolidOptions(horizon_dx=2.5, hourglass=3.0),
    ],
    ids=["default", "pair", "wide"],
)
def test_accepted_courant_numbers_are_below_the_critical_one(dim, opts):
    crit = _critical_courant(block(dim, 6, options=opts))
    assert crit > 1.0
    assert DEFAULT_SAFETY < MAX_COURANT < crit


def test_stable_step_is_printed_and_uses_the_p_wave():
    lines = []
    m = block(3, 4)
    sim = lf.Simulation(m, log=lines.append)
    c_p = np.sqrt((STEELISH.lam + 2 * STEELISH.G) / STEELISH.rho)
    assert sim.dt == pytest.approx(DEFAULT_SAFETY * m.dx / c_p)
    assert any("stable dt" in line and f"{c_p:.1f}" in line for line in lines)


def test_blow_up_stops_with_a_message_and_keeps_the_last_good_state():
    m = block(2, 6)
    sim = lf.Simulation(m, log=None, check_every=10)
    sim.state.v[:] = 1e-3 * np.random.default_rng(0).standard_normal(sim.state.v.shape)
    sim.run(steps=20)
    good_t = sim.state.t
    sim.dt *= 20  # bypass the input check to force an instability
    with pytest.raises(lf.SimulationError, match=r"particle \d+ .*t = "):
        sim.run(steps=400)
    assert np.all(np.isfinite(sim.state.u)) and sim.state.t >= good_t


def test_static_solve_reports_iterations_and_stops_on_tolerance():
    b = lf.ModelBuilder(2, 0.01)
    b.add_box("b", (4, 8), STEELISH)
    b.add(lf.fixed(lf.face_region("base", 1, "min", 2, 0.01), 2))
    b.add(lf.Traction(lf.face_region("top", 1, "max", 1, 0.01), (1e5, 0.0)))
    sim = lf.Simulation(b.build(), log=None)
    loose = sim.solve_static(tol=1e-4)
    assert loose.converged and loose.residual <= 1e-4 and loose.iterations > 0
    sim2 = lf.Simulation(sim.model, log=None)
    tight = sim2.solve_static(tol=1e-10)
    assert tight.converged and tight.iterations > loose.iterations
    capped = lf.Simulation(sim.model, log=None).solve_static(tol=1e-10, max_iter=5)
    assert not capped.converged and capped.iterations == 5


def test_a_run_at_the_largest_accepted_courant_number_can_move():
    """safety = 0.8 is accepted as input; the running check holds the step to CHECK_COURANT at
    the current speeds, so the run moves (it used to stop at once: the check equalled the
    input limit) and the check stays below the measured critical value."""
    import copy

    from lagfsi.solid.integrate import CHECK_COURANT
    from lagfsi.validation import cases

    d = copy.deepcopy(cases.data("cantilever"))
    d["simulation"].update(safety=MAX_COURANT, steps=3000)
    sim = lf.Case.from_dict(d).simulation(log=None)
    sim.run(steps=3000)
    assert np.abs(sim.state.u).max() > 0 and np.all(np.isfinite(sim.state.u))
    assert (
        MAX_COURANT
        < CHECK_COURANT
        < min(
            _critical_courant(block(dim, 6, options=o))
            for dim in (2, 3)
            for o in (lf.SolidOptions(), lf.SolidOptions(model="pair_bond"))
        )
    )
