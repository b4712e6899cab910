"""Sneddon's pressurised crack, loaded by SPH water (docs/validation.md §13): the case file
``cases/sneddon.toml``, run to equilibrium with its drag, then

- the opening at the middle: the displacement between the slot's face particles (rows
  +-2, half a particle inside the material) at the two central columns, against Sneddon's
  w = 4 (1 - nu^2) p / E sqrt(a^2 - x^2) (judged, 5 %) and against a finite-element solution
  of the same finite plate and slot (:mod:`.slot_fe`, judged, 5 %), with p the water's mean
  pressure at equilibrium;
- the pressure at which the crack grows: the model is linear until a bond breaks, so its
  growth pressure is p s0 / s_max (s_max the most stretched bond at equilibrium, s0 the
  critical stretch that G_c gives), against Irwin's p_c = sqrt(E' G_c / (pi a)) with
  Feddersen's width factor 1 / sqrt(sec(pi a / W)) (judged, 10 %);
- the pressure at which the crack grows as water is pumped in: a second run of the case,
  with the same drag and a pump (:func:`lagfsi.fluid.step.pump`) that raises the
  pressure slowly against the drag's decay (GROWTH_RATE), to the first broken bond: the mean
  water pressure at the last record before it, against the same p_c (judged, 10 %);
- the load the water puts on the slot's faces over p times their length (info: 1 for a
  continuum; SPH water one particle thick gives 0.84, hence the slot of three).

By superposition, pressure p on the faces of a crack opens it as a remote tension p does, so
Irwin's and Feddersen's formulas for the latter hold. SI units.
"""

from __future__ import annotations

import copy
import math
import os
import time

import numpy as np

from ..case import Case
from ..solid import bond_stretches
from .cases import data as builtin_case_dict
from .report import CaseResult
from .slot_fe import slot_opening

Array = np.ndarray

#: Fluid steps per convergence check, the relative change of the opening that ends the run.
BLOCK, TOL = 250, 2e-4
#: The pumped run (the case itself, with a pump): the rate the pump raises the pressure
#: [Pa/s] (~300 Pa a fluid step at 10 particles per a, slow against the drag's decay time of
#: ~400 steps), and fluid steps per record.
GROWTH_RATE, GROWTH_BLOCK = 1.2e9, 50


def sneddon_case(per_a: int | None = None, width_a: float | None = None) -> tuple[Case, dict]:
    """The built-in case, or with ``per_a`` particles per half-crack and a plate ``width_a``
    half-cracks wide (and as tall; the slot and water scaled with dx, the slot three particles
    high). Returns (case, geometry: a, b, W, H [m], dx [m], E [Pa], nu, G_c [J/m^2], drag
    [1/s])."""
    d = builtin_case_dict("sneddon")
    body = d["bodies"][0]["shape"]
    slot = body["minus"][0]
    a = slot["upper"][0]
    dx = d["simulation"]["dx"]
    if per_a is not None or width_a is not None:  # an odd number of rows (one at y = 0)
        per_a = per_a or round(a / dx)
        width_a = width_a or 2 * body["base"]["upper"][0] / a
        n_w = round(width_a * per_a)
        dx = a / per_a
        width, height = n_w * dx, (n_w + 1) * dx
        body["base"].update(lower=[-width / 2, -height / 2], upper=[width / 2, height / 2])
        for box in (slot, d["fluid_bodies"][0]["shape"]):
            box.update(lower=[-a, -1.5 * dx], upper=[a, 1.5 * dx])
        d["simulation"]["dx"] = dx
    mat = d["materials"]["glass"]
    geo = {"a": a, "b": slot["upper"][1], "W": 2 * body["base"]["upper"][0],
           "H": 2 * body["base"]["upper"][1], "dx": dx, "E": mat["E"], "nu": mat["nu"],
           "G_c": mat["fracture_energy"], "drag": d["simulation"]["damping"]}  # fmt: skip
    d["output"] = {"vtk": False}
    return Case.from_dict(d), geo


def opening_profile(sim, geo: dict) -> tuple[Array, Array]:
    """(x of each column over the slot (n,) [m], the opening u_y(+2 dx) - u_y(-2 dx) there
    [m]): between the particles that face the slot (the slot's faces are at +-1.5 dx)."""
    m, u, dx = sim.solid.model, sim.solid.state.u, geo["dx"]
    X = m.X
    col = np.round(X[:, 0] / dx - 0.5).astype(int)
    row = np.round(X[:, 1] / dx).astype(int)
    n = round(geo["a"] / dx)
    xs, w = [], []
    for c in range(-n, n):
        top = np.flatnonzero((col == c) & (row == 2))[0]
        bottom = np.flatnonzero((col == c) & (row == -2))[0]
        xs.append(X[top, 0])
        w.append(u[top, 1] - u[bottom, 1])
    return np.array(xs), np.array(w)


def solve(case: Case, geo: dict, max_steps: int = 12_000, tol: float = TOL) -> dict:
    """Run the case to equilibrium (its drag): blocks of BLOCK fluid steps until the central
    opening changes by less than ``tol`` over each of two blocks in a row. Returns the simulation, the steps, the
    wall time and whether it converged."""
    sim = case.build(log=None)
    t0 = time.perf_counter()
    last, calm, converged = None, 0, False
    while sim.step < max_steps:
        sim.run(steps=BLOCK, damping=geo["drag"])
        x, w = opening_profile(sim, geo)
        mid = float(np.mean(w[np.argsort(np.abs(x))[:2]]))
        # two blocks in a row: a swing's turning point is not mistaken for the rest state
        calm = calm + 1 if last is not None and abs(mid - last) <= tol * abs(mid) else 0
        last = mid
        if calm == 2:
            converged = True
            break
    return {"sim": sim, "steps": sim.step, "wall_time_s": time.perf_counter() - t0,
            "converged": converged}  # fmt: skip


def references(geo: dict, p: float, x: Array) -> dict:
    """Sneddon's and the finite-element openings [m] at ``x`` (the face particles' columns)
    under the water pressure ``p`` [Pa], and Irwin's growth pressure [Pa] with Feddersen's
    width factor."""
    a, b, dx, E, nu = geo["a"], geo["b"], geo["dx"], geo["E"], geo["nu"]
    sneddon = 4 * (1 - nu**2) * p / E * np.sqrt(a * a - x * x)
    fe = slot_opening(x, b + 0.5 * dx, geo["W"] / 2, geo["H"] / 2, a, b, p, E, nu, dx / 4)
    e_prime = E / (1 - nu**2)
    irwin = math.sqrt(e_prime * geo["G_c"] / (math.pi * a))
    feddersen = irwin / math.sqrt(1 / math.cos(math.pi * a / geo["W"]))
    return {"sneddon": sneddon, "fe": fe, "irwin": irwin, "p_c": feddersen}


def growth_run(case: Case, geo: dict, max_steps: int = 20_000) -> dict:
    """The pumped run (module docstring) of ``case``: its water pumped at the mass rate that raises a slot of water (its volume 2a x 3dx, bulk modulus K, Sneddon's
    volume 2 pi (1 - nu^2) a^2 p / E) by GROWTH_RATE, with the case's drag, until the first
    bond breaks. Returns the pressure [Pa] at the last record before it, the time [s] and step
    of the break, the records (t [s], p [Pa]) and the wall time [s]."""
    d = copy.deepcopy(case.data)
    a, dx, E, nu = geo["a"], geo["dx"], geo["E"], geo["nu"]
    body = d["fluid_bodies"][0]
    liquid = d["liquid"]
    compliance = 2 * a * 3 * dx / liquid["K"] + 2 * math.pi * (1 - nu**2) * a * a / E  # m^2/Pa
    body["mass_rate"] = GROWTH_RATE * liquid["rho0"] * compliance  # kg/(m s)
    sim = Case.from_dict(d).build(log=None)
    t0 = time.perf_counter()
    nf = sim.fstate.n_fluid
    broken_t = sim.solid.state.bond_broken_t
    rows: list[tuple[float, float]] = []
    while sim.step < max_steps:
        sim.run(steps=GROWTH_BLOCK, damping=geo["drag"])
        if np.isfinite(broken_t).any():
            break
        rows.append((sim.t, float(np.mean(sim.fstate.p[:nf]))))
    broke = bool(np.isfinite(broken_t).any())
    return {"p": rows[-1][1] if broke and rows else math.nan,
            "t_break": float(np.min(broken_t)) if broke else math.nan, "step": sim.step,
            "records": np.array(rows), "wall_time_s": time.perf_counter() - t0}  # fmt: skip


def face_load(sim) -> float:
    """The force [N/m] the water puts on the slot's upper half, in +y."""
    upper = sim.solid.model.X[:, 1] > 0
    return float(np.sum(sim.f_solid[upper, 1]))


def sneddon(
    out_dir: str | None = None, per_a: int | None = None, width_a: float | None = None,
    tol: float = TOL, growth: bool = True,
) -> CaseResult:  # fmt: skip
    """The case (module docstring); ``per_a``, ``width_a``: another resolution and plate
    (:func:`sneddon_case`), ``tol`` the convergence test (the tests' coarse run); ``growth``:
    the pumped run too."""
    start = time.perf_counter()
    case, geo = sneddon_case(per_a, width_a)
    res = CaseResult("sneddon")
    out = solve(case, geo, tol=tol)
    sim = out["sim"]
    nf = sim.fstate.n_fluid
    p = float(np.mean(sim.fstate.p[:nf]))
    x, w = opening_profile(sim, geo)
    ref = references(geo, p, x)
    mid = np.argsort(np.abs(x))[:2]
    m = sim.solid.model
    s0 = float(np.min(m.critical_stretch))
    s_max = float(np.max(bond_stretches(m, sim.solid.state.u)))
    broken = int(np.isfinite(sim.solid.state.bond_broken_t).sum() // 2)
    res.parameters = {"per_a": round(geo["a"] / geo["dx"]), "a_m": geo["a"], "W_m": geo["W"],
                      "slot_height_m": 2 * geo["b"], "dx_m": geo["dx"],
                      "solid_particles": m.n, "water_particles": nf, "water_p_Pa": p,
                      "steps": out["steps"], "converged": out["converged"],
                      "run_wall_s": out["wall_time_s"], "bonds_broken": broken}  # fmt: skip
    state = f"{'converged' if out['converged'] else 'NOT converged'} in {out['steps']} steps"
    res.add("opening_mid.sneddon", float(np.mean(w[mid])), float(np.mean(ref["sneddon"][mid])),
            0.05, f"u_y(+2dx) - u_y(-2dx) at x = +-dx/2 against Sneddon's slit in an infinite "
            f"plate, p = {p:.4g} Pa the water's mean pressure; {state}")  # fmt: skip
    res.add(
        "opening_mid.fe",
        float(np.mean(w[mid])),
        float(np.mean(ref["fe"][mid])),
        0.05,
        "the same against finite elements of the same finite plate and slot (slot_fe.py)",
    )
    res.add("opening_profile_rms", float(np.sqrt(np.mean((w - ref["fe"]) ** 2))
            / np.max(ref["fe"])), 0.0, None, "RMS of the whole profile against the finite "
            "elements, over its largest value")  # fmt: skip
    p_c = p * s0 / s_max
    res.add("growth_pressure", p_c, ref["p_c"], 0.10,
            f"p s0 / s_max (s0 = {s0:.4g}, s_max = {s_max:.4g}: the model is linear until a bond "
            f"breaks) against sqrt(E' G_c / (pi a)) = {ref['irwin']:.4g} Pa over Feddersen's "
            f"sqrt(sec(pi a / W)); {broken} bonds broke in the run")  # fmt: skip
    if growth:
        run = growth_run(case, geo)
        res.parameters["pumped"] = {"rate_Pa_per_s": GROWTH_RATE, "break_step": run["step"],
                                    "break_t_s": run["t_break"], "wall_s": run["wall_time_s"]}  # fmt: skip
        res.add("growth_pressure.pumped", run["p"], ref["p_c"], 0.10,
                f"the mean water pressure at the last record before the first bond broke (step "
                f"{run['step']}; records every {GROWTH_BLOCK} steps) while a pump raised it by "
                f"{GROWTH_RATE:.3g} Pa/s with the drag on, against the same p_c")  # fmt: skip
    load = face_load(sim) / (2 * geo["a"])
    res.add("face_load_over_p", load / p, 1.0, None, "the water's force on the slot's upper "
            "face over p times its length 2a")  # fmt: skip
    if out_dir is not None:
        res.figures.append(plot_sneddon(x, w, ref, p, geo, os.path.join(out_dir, "sneddon.png")))
    res.wall_time_s = time.perf_counter() - start
    return res


def plot_sneddon(x: Array, w: Array, ref: dict, p: float, geo: dict, path: str) -> str:
    """The opening profile of the particles, Sneddon's and the finite elements'."""
    import matplotlib.pyplot as plt

    a = geo["a"]
    fig, ax = plt.subplots(figsize=(7, 4.2))
    xs = np.linspace(-a, a, 401)
    nu, E = geo["nu"], geo["E"]
    ax.plot(xs / a, 4 * (1 - nu**2) * p / E * np.sqrt(a * a - xs * xs) * 1e6, "k-",
            label="Sneddon (slit, infinite plate)")  # fmt: skip
    ax.plot(x / a, ref["fe"] * 1e6, "b--", label="finite elements, same plate and slot")
    ax.plot(x / a, w * 1e6, "ro", ms=4, label="lagfsi (SPH water in the slot)")
    ax.set_xlabel("x / a")
    ax.set_ylabel("opening w [µm]")
    ax.set_title(
        f"Pressurised crack, p = {p / 1e6:.3g} MPa, {round(a / geo['dx'])} particles per a"
    )
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
