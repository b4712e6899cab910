"""The WCSPH water cases: hydrostatic tank and Poiseuille flow (docs/validation.md §7; the dam
break is :mod:`lagfsi.validation.dambreak`).

References, computed here:

- **Hydrostatic tank**: a column of height H0 at rest under gravity g. For the linear EOS
  (density rho = rho0 (1 + p/K)) dp/dy = -rho g integrates to the exact compressible answer
  p(y) = K [(1 + rho0 g H0 / K) exp(-rho0 g y / K) - 1], whose free surface sits at
  H' = (K / (rho0 g)) ln(1 + rho0 g H0 / K) (mass conservation); to first order in
  rho0 g H0 / K it is the textbook p = rho0 g (H0 - y), reported alongside.
- **Poiseuille flow**: Morris, Fox & Zhu 1997 (J. Comput. Phys. 136:214, eq. 25), plates at
  y = 0 and L, driven from rest by a body force F:
  u(y, t) = F/(2 nu) y (L - y)
            - sum_n 4 F L^2 / (nu pi^3 (2n+1)^3) sin((2n+1) pi y / L) exp(-(2n+1)^2 pi^2 nu t / L^2).
"""

from __future__ import annotations

import math
import os
import time

import numpy as np

from ..case import Case
from ..errors import SimulationError
from ..fluid import FluidOptions, FluidSimulation, leaked
from .cases import data as builtin_case_dict
from .report import CaseResult

G = 9.81  # m/s^2
RHO0 = 1000.0  # kg/m^3

#: Morris, Fox & Zhu 1997: plate gap, viscosity, body force; the reference times.
POISEUILLE_L = 1e-3  # m
POISEUILLE_NU = 1e-6  # m^2/s
POISEUILLE_F = 2e-4  # m/s^2
POISEUILLE_TIMES = (0.0225, 0.045, 0.1125, 0.225)  # s


# ---------------------------------------------------------------------------------------------
# Reference solutions


def hydrostatic_pressure(y, H0: float, K: float, rho0: float = RHO0, g: float = G):
    """Exact pressure [Pa] at height y [m] in a column of initial height H0 [m] (linear EOS)."""
    return K * ((1.0 + rho0 * g * H0 / K) * np.exp(-rho0 * g * np.asarray(y, float) / K) - 1.0)


def hydrostatic_height(H0: float, K: float, rho0: float = RHO0, g: float = G) -> float:
    """Free-surface height [m] of the compressed column (mass conservation)."""
    return K / (rho0 * g) * math.log1p(rho0 * g * H0 / K)


def poiseuille_velocity(y, t: float, L=POISEUILLE_L, nu=POISEUILLE_NU, F=POISEUILLE_F, terms=200):
    """Start-up Poiseuille velocity u(y, t) [m/s] (Morris et al. 1997 eq. 25)."""
    y = np.asarray(y, float)
    u = F / (2 * nu) * y * (L - y)
    for n in range(terms):
        k = 2 * n + 1
        u -= (
            4 * F * L**2 / (nu * math.pi**3 * k**3)
            * np.sin(k * math.pi * y / L)
            * math.exp(-(k**2) * math.pi**2 * nu * t / L**2)
        )  # fmt: skip
    return u


# ---------------------------------------------------------------------------------------------
# Hydrostatic tank


def hydrostatic_run(
    n: int = 40,
    wall: str = "adami",
    height: float = 0.1,
    settle_transits: float = 20.0,
    free_transits: float = 40.0,
    options: FluidOptions | None = None,
) -> dict:
    """Settle a square column (n x n particles, ``height`` [m]) from rest at uniform density.

    Artificial sound speed c0 = 10 sqrt(2 g H); a drag equal to the first acoustic mode's
    angular frequency pi c0 / (2 H) for ``settle_transits`` acoustic transits H / c0, then
    ``free_transits`` without it. Returns the measured quantities.
    """
    H = height
    dx = H / n
    c0 = 10.0 * math.sqrt(2 * G * H)
    d = builtin_case_dict("hydrostatic")  # cases/hydrostatic.toml with these changes
    d["simulation"]["dx"] = dx
    d["liquid"]["c0"] = c0
    d["fluid_bodies"][0]["shape"].update(lower=[0.0, 0.0], upper=[H, H])
    d["tank"].update(lower=[0.0, 0.0], upper=[H, 1.25 * H])
    d["fluid"] = dict(vars(options)) if options is not None else {**d["fluid"], "wall": wall}
    model = Case.from_dict(d).build()
    fluid = model.fluid
    sim = FluidSimulation(model, log=None)
    m0 = sim.fluid_mass()
    transit = H / c0
    ke: list[tuple[float, float]] = []

    def record(s: FluidSimulation) -> None:
        ke.append((s.state.t, s.kinetic_energy()))

    t0 = time.perf_counter()
    sim.run(t_end=settle_transits * transit, damping=math.pi * c0 / (2 * H), callback=record)
    ke_release = sim.kinetic_energy()
    sim.run(t_end=(settle_transits + free_transits) * transit, callback=record)
    wall_s = time.perf_counter() - t0
    f = sim.fields()
    y = f["x"][:, 1]
    below = y < H - 2 * model.h
    p_ref = hydrostatic_pressure(y, H, fluid.K)
    p_lin = RHO0 * G * (H - y)

    def l2(ref):
        return float(np.sqrt(np.sum((f["p"][below] - ref[below]) ** 2) / np.sum(ref[below] ** 2)))

    ke_arr = np.array(ke)
    free = ke_arr[:, 0] > settle_transits * transit
    leaks, _ = leaked(model, sim.state)
    return {
        "model": model,
        "steps": sim.state.step,
        "wall_s": wall_s,
        "p_L2": l2(p_ref),
        "p_L2_linear": l2(p_lin),
        "mass": sim.fluid_mass(),
        "mass0": m0,
        "leaks": int(leaks.size),
        "ke_peak": float(ke_arr[:, 1].max()),
        "ke_release": ke_release,
        "ke_free_max": float(ke_arr[free, 1].max()),
        "ke_end": float(ke_arr[-1, 1]),
        "surface": float(y.max() + 0.5 * dx),
        "surface_ref": hydrostatic_height(H, fluid.K),
        "c0": c0,
        "dx": dx,
        "profile": (y, f["p"]),
    }


def hydrostatic(
    n: int = 40, walls: tuple[str, ...] = ("adami", "lennard_jones"), out_dir: str | None = None
) -> CaseResult:
    """The tank at rest, with each wall type (docs/validation.md §7); with ``out_dir`` a plot of the
    particle pressures against the reference (hydrostatic_pressure.png)."""
    t0 = time.perf_counter()
    res = CaseResult("hydrostatic")
    res.parameters = {"n": n, "height_m": 0.1, "g": G, "rho0": RHO0, "walls": list(walls)}
    profiles = {}
    for wall in walls:
        try:
            r = hydrostatic_run(n, wall)
        except SimulationError as exc:
            res.add(f"{wall}.p_L2", math.nan, 0.0, 0.01, f"run failed: {exc}")
            continue
        profiles[wall] = r["profile"]
        res.parameters[wall] = {
            "options": vars(r["model"].options),
            "c0": r["c0"],
            "dx": r["dx"],
            "steps": r["steps"],
            "run_s": r["wall_s"],
        }
        # the paper's Lennard-Jones wall is shown beside the default (Adami) wall: its accuracy
        # rows are info, as for the paper's other approaches (pair springs, lattice vessel,
        # Hertz set-up); mass and leaks are judged for both
        paper = wall == "lennard_jones"
        shown = "the paper's eq. 7 wall, shown beside the default (info): " if paper else ""
        res.add(
            f"{wall}.p_L2",
            r["p_L2"],
            0.0,
            None if paper else 0.01,
            shown + "L2 error of p against the exact compressible hydrostatic pressure, below "
            "the top 2h",
        )
        res.add(
            f"{wall}.p_L2_vs_rho0_g_(H-y)",
            r["p_L2_linear"],
            0.0,
            None,
            "the same against the incompressible rho0 g (H - y)",
        )
        res.add(f"{wall}.mass", r["mass"], r["mass0"], 1e-12, "fluid mass at the end vs start")
        res.add(
            f"{wall}.leaks",
            r["leaks"],
            0.0,
            0.0,
            "fluid particles more than dx/2 inside a wall at the end",
        )
        res.add(
            f"{wall}.ke_end_over_peak",
            r["ke_end"] / r["ke_peak"],
            0.0,
            None if paper else 0.05,
            shown + f"kinetic energy at the end / its peak during settling ({r['ke_peak']:.3g} "
            "J/m)",
        )
        res.add(
            f"{wall}.ke_free_max_over_peak",
            r["ke_free_max"] / r["ke_peak"],
            0.0,
            None,
            "largest kinetic energy after the drag is released / the settling peak: the "
            "particles leave their Cartesian lattice",
        )
        res.add(
            f"{wall}.surface_height",
            r["surface"],
            r["surface_ref"],
            None,
            "top particle + dx/2 vs the compressed column's free surface",
        )
    if out_dir is not None and profiles:
        from .plots import plt, save_figure

        fig, axes = plt.subplots(1, len(profiles), figsize=(4.5 * len(profiles), 4.0), sharey=True)
        axes = np.atleast_1d(axes)
        H = res.parameters["height_m"]
        yy = np.linspace(0, H, 50)
        for k, (ax, (wall, (y, p))) in enumerate(zip(axes, profiles.items(), strict=True)):
            ax.plot(p, y, ".", ms=3, color=f"C{k}", label="particles")
            ax.plot(RHO0 * G * (H - yy), yy, "k-", lw=1, label="rho0 g (H - y)")
            ax.set_xlabel("p [Pa]")
            ax.set_title(f"{wall} walls, {n} x {n} particles", fontsize=9)
            ax.grid(alpha=0.3)
            ax.legend(fontsize=8)
        axes[0].set_ylabel("y [m]")
        res.figures.append(save_figure(fig, os.path.join(out_dir, "hydrostatic_pressure.png")))
    res.wall_time_s = time.perf_counter() - t0
    return res


# ---------------------------------------------------------------------------------------------
# Poiseuille flow


def poiseuille_run(n: int = 40, t_end: float = 1.0, options: FluidOptions | None = None) -> dict:
    """Start-up plane Poiseuille flow, n particles across the gap, periodic in x.

    Sound speed as Morris et al. (1997, §5) choose it for a 1 % density variation:
    c0^2 = max(U^2, nu U / L, F L) / 0.01 with U the steady peak velocity.
    """
    L, nu, F = POISEUILLE_L, POISEUILLE_NU, POISEUILLE_F
    dx = L / n
    u_max = F * L * L / (8 * nu)
    c0 = math.sqrt(max(u_max**2, nu * u_max / L, F * L) / 0.01)
    d = builtin_case_dict("poiseuille")  # cases/poiseuille.toml with these changes
    if options is not None:
        d["fluid"] = dict(vars(options))
    opts = FluidOptions(**d["fluid"])
    # the periodic length holds at least 3 search radii (neighbor_csr_periodic)
    nx = max(n // 2, int(math.ceil(3 * (2 * opts.h_ratio(2) * (1 + 0.5 * opts.skin)) + 1)))
    Lx = nx * dx
    d["simulation"].update(dx=dx, gravity=[F, 0.0])
    d["liquid"].update(c0=c0, nu=nu)
    d["periodic"]["x"] = [0.0, Lx]
    d["fluid_bodies"][0]["shape"].update(lower=[0.0, 0.0], upper=[Lx, L])
    d["tank"].update(lower=[0.0, 0.0], upper=[Lx, L])
    model = Case.from_dict(d).build()
    sim = FluidSimulation(model, log=None)
    t0 = time.perf_counter()
    centre, profiles = [], []
    for t in POISEUILLE_TIMES:
        sim.run(t_end=t)
        f = sim.fields()
        y, u = f["x"][:, 1], f["v"][:, 0]
        profiles.append((t, y, u))
        mid = np.abs(y - 0.5 * L) < dx
        centre.append(
            (float(u[mid].mean() / u_max), float(poiseuille_velocity(y[mid], t).mean() / u_max))
        )
    sim.run(t_end=t_end)
    f = sim.fields()
    y, u = f["x"][:, 1], f["v"][:, 0]
    u_ref = poiseuille_velocity(y, t_end)
    profiles.append((t_end, y, u))
    leaks, _ = leaked(model, sim.state)
    return {
        "model": model,
        "centre": centre,
        "profile_L2": float(np.sqrt(np.sum((u - u_ref) ** 2) / np.sum(u_ref**2))),
        "u_max": float(u.max()),
        "u_max_ref": u_max,
        "v_max": float(np.abs(f["v"][:, 1]).max()),
        "steps": sim.state.step,
        "wall_s": time.perf_counter() - t0,
        "leaks": int(leaks.size),
        "c0": c0,
        "dx": dx,
        "Lx": Lx,
        "profiles": profiles,
    }


def poiseuille(n: int = 40, t_end: float = 1.0, out_dir: str | None = None) -> CaseResult:
    """Morris, Fox & Zhu's start-up Poiseuille flow (docs/validation.md §7); with ``out_dir`` a
    plot of the particle velocities against the series (poiseuille_profiles.png)."""
    t0 = time.perf_counter()
    res = CaseResult("poiseuille")
    r = poiseuille_run(n, t_end)
    res.parameters = {
        "L": POISEUILLE_L,
        "nu": POISEUILLE_NU,
        "F": POISEUILLE_F,
        "n_across": n,
        "dx": r["dx"],
        "Lx": r["Lx"],
        "c0": r["c0"],
        "t_end": t_end,
        "options": vars(r["model"].options),
        "steps": r["steps"],
        "run_s": r["wall_s"],
    }
    for t, (model_c, ref_c) in zip(POISEUILLE_TIMES, r["centre"], strict=True):
        res.add(
            f"u_centre/u_max(t={t})",
            model_c,
            ref_c,
            0.02,
            "mean u of the two central particle rows / u_max, against the series at the same y",
        )
    res.add(
        f"profile_L2(t={t_end})",
        r["profile_L2"],
        0.0,
        0.01,
        "L2 error of u over all fluid particles against the series (steady by then)",
    )
    res.add("u_max", r["u_max"], r["u_max_ref"], None, "largest particle u vs F L^2 / (8 nu)")
    res.add(
        "leaks", r["leaks"], 0.0, 0.0, "fluid particles more than dx/2 inside a wall at the end"
    )
    if out_dir is not None:
        from .plots import plt, save_figure

        fig, ax = plt.subplots(figsize=(5.5, 4.0))
        L = POISEUILLE_L
        yy = np.linspace(0, L, 101)
        for k, (t, y, u) in enumerate(r["profiles"]):
            ax.plot(y / L, u / r["u_max_ref"], ".", ms=3, color=f"C{k}", label=f"t = {t} s")
            ax.plot(yy / L, poiseuille_velocity(yy, t) / r["u_max_ref"], "-", lw=1, color=f"C{k}")
        ax.set_xlabel("y / L")
        ax.set_ylabel("u / u_max")
        ax.set_title(f"Poiseuille start-up, {n} particles across (lines: series)", fontsize=9)
        ax.legend(fontsize=8)
        res.figures.append(save_figure(fig, os.path.join(out_dir, "poiseuille_profiles.png")))
    res.wall_time_s = time.perf_counter() - t0
    return res
