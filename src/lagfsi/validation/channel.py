"""Flows through open boundaries (docs/validation.md §7): plane Poiseuille flow between an
inflow and an outflow (``cases/poiseuille_open.toml``).

Reference, computed here: between plates at y = 0 and H a steady, fully developed flow of
mean velocity U has the parabola u(y) = 6 U y (H - y) / H^2 everywhere and the pressure
gradient dp/dx = -12 rho nu U / H^2 (e.g. White, Viscous Fluid Flow, 3rd ed., §3-3.2); the
mass that leaves through the outflow equals what enters, rho U H per metre of depth and second,
and the domain's mass changes by exactly the net of the two.
"""

from __future__ import annotations

import os
import time

import numpy as np

from ..case import Case
from ..fluid import leaked
from .cases import data as builtin_case_dict
from .report import CaseResult

#: cases/poiseuille_open.toml: plate gap [m], mean velocity [m/s], the ramp's length [s],
#: channel length [m]; the window [s] the steady state is judged over.
OPEN_H, OPEN_U, OPEN_RAMP, OPEN_L = 0.1, 0.05, 2.0, 0.4
OPEN_WINDOW = (3.5, 5.0)
#: the mass rates are fitted from here [s] to the window's end: the domain's mass breathes
#: with the sound waves (+-0.6 % density), which a short fit would take for a flux
OPEN_FLUX_FROM = 2.5


def parabola(y, H: float = OPEN_H, U: float = OPEN_U):
    """Fully developed plane Poiseuille velocity [m/s] of mean U at heights y [m]."""
    return 6.0 * U * y * (H - y) / H**2


def poiseuille_open_run(frame_dt: float = 0.05, window=OPEN_WINDOW) -> dict:
    """Run the case to the end of ``window`` [s], sampling every ``frame_dt`` [s] inside it
    the velocities of the domain particles in the middle half of the channel and the pressure
    gradient along the centre rows, and from :data:`OPEN_FLUX_FROM` the mass in the domain
    and through each boundary."""
    d = builtin_case_dict("poiseuille_open")
    d["simulation"]["end_time"] = window[1]
    case = Case.from_dict(d)
    sim = case.simulation(log=None)
    rho0, nu = case.spec.liquid.rho0, case.spec.liquid.nu
    m0 = sim.fluid_mass()
    t0 = time.perf_counter()
    ys, us, grads, balance, times, flux = [], [], [], [], [], []
    sim.run(t_end=OPEN_FLUX_FROM)
    for t in np.arange(OPEN_FLUX_FROM, window[1] + 0.5 * frame_dt, frame_dt):
        sim.run(t_end=float(t))
        net = sim.state.open_mass.sum()
        balance.append(abs(sim.fluid_mass() - m0 - net) / m0)
        times.append(sim.t)
        flux.append(sim.state.open_mass.copy())
        if sim.t < window[0] - 1e-9:
            continue
        f = sim.fields()
        x, v, z, p = f["x"], f["v"], f["zone"], f["p"]
        mid = (z == 0) & (x[:, 0] > 0.25 * OPEN_L) & (x[:, 0] < 0.75 * OPEN_L)
        ys.append(x[mid, 1])
        us.append(v[mid, 0])
        core = (z == 0) & (np.abs(x[:, 1] - 0.5 * OPEN_H) < 0.2 * OPEN_H)
        core &= (x[:, 0] > 0.125 * OPEN_L) & (x[:, 0] < 0.875 * OPEN_L)
        grads.append(np.polyfit(x[core, 0], p[core], 1)[0])
    y, u = np.concatenate(ys), np.concatenate(us)
    leaks, _ = leaked(sim.model, sim.state)
    # [kg/s] net into the domain per boundary: the slope of a straight-line fit, since the
    # counts go up by whole particles, row by row, at each row's own rate
    through = np.polyfit(np.array(times), np.array(flux), 1)[0]
    u_max = 1.5 * OPEN_U
    return {
        "case": case,
        "y": y,
        "u": u,
        "profile_rms": float(np.sqrt(np.mean((u - parabola(y)) ** 2)) / u_max),
        "u_mean": float(np.mean(u)),
        "dpdx": float(np.mean(grads)),
        "dpdx_ref": -12.0 * rho0 * nu * OPEN_U / OPEN_H**2,
        "balance": float(max(balance)),
        "inflow_rate": float(through[0]),
        "outflow_rate": float(-through[1]),
        "flux_ref": rho0 * OPEN_U * OPEN_H,
        "times": np.array(times),
        "flux": np.array(flux),
        "leaks": int(leaks.size),
        "steps": sim.state.step,
        "wall_s": time.perf_counter() - t0,
        "n_fluid": sim.state.n_fluid,
    }


def poiseuille_open(out_dir: str | None = None) -> CaseResult:
    """Poiseuille flow between an inflow and an outflow (module docstring); with ``out_dir``
    the sampled velocities against the parabola (poiseuille_open_profile.png)."""
    t0 = time.perf_counter()
    res = CaseResult("poiseuille_open")
    r = poiseuille_open_run()
    spec = r["case"].spec
    res.parameters = {
        "H": OPEN_H, "L": OPEN_L, "U_mean": OPEN_U, "nu": spec.liquid.nu, "c0": spec.liquid.c0,
        "dx": spec.simulation.dx, "ramp_s": OPEN_RAMP, "window_s": list(OPEN_WINDOW),
        "steps": r["steps"], "fluid_rows_at_end": r["n_fluid"], "run_s": r["wall_s"],
    }  # fmt: skip
    w = f"over t = {OPEN_WINDOW[0]:g}-{OPEN_WINDOW[1]:g} s"
    res.add("profile_rms/u_max", r["profile_rms"], 0.0, 0.01,
            f"RMS of u - 6 U y (H - y) / H^2 over the domain particles of the middle half, {w}")  # fmt: skip
    res.add("u_mean", r["u_mean"], OPEN_U, 0.01, f"mean u of those particles, {w}")
    res.add("dp/dx", r["dpdx"], r["dpdx_ref"], 0.05,
            f"pressure gradient along the centre rows [Pa/m], -12 rho nu U / H^2, mean {w}")  # fmt: skip
    res.add("outflow/inflow", r["outflow_rate"] / r["inflow_rate"], 1.0, 0.01,
            f"mass rate out through the outflow / in through the inflow (slopes of the "
            f"counts over t = {OPEN_FLUX_FROM:g}-{OPEN_WINDOW[1]:g} s)")  # fmt: skip
    res.add("inflow_rate", r["inflow_rate"], r["flux_ref"], None,
            "mass rate in [kg/s per m] over the same, against rho U H (prescribed)")  # fmt: skip
    res.add("mass_balance", r["balance"], 0.0, 1e-12,
            "max |M(t) - M(0) - net mass in| / M(0) over the samples (exact bookkeeping)")  # fmt: skip
    res.add("leaks", r["leaks"], 0.0, 0.0, "fluid particles more than dx/2 inside a wall")
    if out_dir is not None:
        from .plots import plt, save_figure

        fig, (ax, bx) = plt.subplots(1, 2, figsize=(9.0, 3.8))
        yy = np.linspace(0, OPEN_H, 101)
        ax.plot(r["u"] / (1.5 * OPEN_U), r["y"] / OPEN_H, ".", ms=1.5, alpha=0.4,
                label="particles (samples)")  # fmt: skip
        ax.plot(parabola(yy) / (1.5 * OPEN_U), yy / OPEN_H, "k-", lw=1, label="6 U y (H - y) / H^2")
        ax.set_xlabel("u / u_max")
        ax.set_ylabel("y / H")
        ax.legend(fontsize=8)
        ax.set_title(f"profile, middle half of the channel, {w}", fontsize=9)
        tt = r["times"] - r["times"][0]
        fx = r["flux"] - r["flux"][0]
        bx.plot(tt, fx[:, 0], label="in through the inflow")
        bx.plot(tt, -fx[:, 1], "--", label="out through the outflow")
        bx.plot(tt, r["flux_ref"] * tt, "k:", lw=1, label="rho U H t")
        bx.set_xlabel(f"t - {OPEN_WINDOW[0]:g} s")
        bx.set_ylabel("mass [kg per m]")
        bx.legend(fontsize=8)
        bx.set_title("mass through the open boundaries", fontsize=9)
        res.figures.append(save_figure(fig, os.path.join(out_dir, "poiseuille_open_profile.png")))
    res.wall_time_s = time.perf_counter() - t0
    return res
