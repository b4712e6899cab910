"""Dam break on an elastic gate (Antoci, Gallati & Sibilla 2007, Comput. Struct. 85:879;
docs/validation.md §8): water held behind a rubber gate clamped at the top pushes its free end
open; the observable is the gate tip's displacement against time, 0 <= t <= 0.4 s.

Set-up (2-D plane strain, SI units, x to the right, y up; the mirror image of SPHinXsys's
``test_2d_elastic_gate``, whose water is on the right):

- water (ρ0 = 1000 kg/m³, artificial sound speed c0, :data:`C0` = 20 m/s = 12 sqrt(2 g H))
  fills 0 <= x <= 0.1 m, 0 <= y <= H = 0.14 m, starting at rest with the hydrostatic pressure
  ρ0 g (H − y); a tank wall on the left, a floor that runs on 0.4 m to the right of the gate
  (dry), and a right end wall (the jet along the floor, 0.34 m out at t = 0.17 s, gets there
  at ~0.25 s, after the peak).
- the gate: 5 mm of rubber (ρ = 1100 kg/m³, E = 7.8 MPa, ν = 0.47: SPHinXsys's parameters,
  for which docs/validation.md §8 quotes the peak), left face at x = 0.1 m, from the floor up to
  the clamp. Every gate particle whose centre lies above y = 79 mm is fixed
  (:data:`CLAMP_ROWS` rows of them); at dx = 1.25 mm the free part is 63 rows, 78.75 mm long,
  4 particles thick. Above the clamped rows a fixed wall of the same width (the "holder")
  closes the gap up to 0.18 m, above the water; its lattice continues the gate's, so its
  particles sit exactly dx from the gate's top row (never within dx/2 of it).
- the free end rests on the floor: the gate's bottom row sits dx above the floor's top row
  (cubes touching, the same spacing as inside a body). There is no solid–wall contact, and
  none is needed: the tip swings to the right and up, away from the floor, and the gate
  hangs in tension from the clamp.
- gravity −9.81 m/s² on the water and on the gate (SPHinXsys loads only the water). The free
  part's weight, 4.3 N/m, stretches it by 4 µm and is 5 % of the horizontal water load.

Coupling: :class:`~lagfsi.fsi.CoupledSimulation` ("wall" method) with
wall_acceleration="none": the gate's rows enter the Adami pressure extrapolation with zero
acceleration, because for a structure as light as the water that explicit feedback runs away
(its loop gain is of order (ρ_f/ρ_s)(d/dx), about 1 for rubber; docs/design-notes.md).
Fluid options (:func:`gate_fluid_options`): clamped pressure (p >= 0, Hughes & Graham 2010,
J. Hydraul. Res. 48:61) and no-slip walls, which keep the thin jet under the tip and the
spray at its front out of the floor (the measurements are in docs/design-notes.md).

Reference (judged): SPHinXsys's peak horizontal tip displacement 45.8 mm with these E, ν
(docs/validation.md §8; in SPHinXsys's stored regression data for this case the x of an
observer at the gate's downstream bottom corner falls from 395.0 mm to 349.27 mm: 45.7 mm),
within 15 %. The model's tip is the bottom row's downstream corner particle (nearest
SPHinXsys's observer); the bottom row's mean is reported beside it. Informative: the peak's
time, the peak vertical displacement against SPHinXsys's 19.6 mm, and the gate alone under a
small uniform pressure against Timoshenko's cantilever (its bending stiffness at this
resolution). Antoci's experiment peaks at about 40–45 mm at t ≈ 0.15–0.25 s; no data file of
it is held here, so nothing is judged against it.
"""

from __future__ import annotations

import dataclasses
import math
import os
import time

import numpy as np

from ..core import Box, Region, face_region
from ..errors import InputError, SimulationError, check_positive
from ..fluid import WATER, FluidBuilder, FluidModel, FluidOptions
from ..fsi import CoupledSimulation, CouplingOptions
from ..solid import (
    BodyForce,
    ElasticSolid,
    Model,
    ModelBuilder,
    Simulation,
    SolidOptions,
    Traction,
    fixed,
)
from .report import CaseResult

Array = np.ndarray
G = 9.81  # m/s^2
RHO0 = 1000.0  # kg/m^3
WATER_WIDTH = 0.1  # m
WATER_HEIGHT = 0.14  # m
GATE_X = 0.1  # m, the gate's left (wet) face
GATE_THICKNESS = 0.005  # m
CLAMP_Y = 0.079  # m: gate particles with their centre above are fixed
CLAMP_ROWS = 4  # fixed rows under the holder
WALL_TOP = 0.18  # m: the tank walls and the holder reach this height
DOWNSTREAM = 0.4  # m of dry floor to the right of the gate
#: SPHinXsys's rubber (docs/validation.md §8).
RUBBER = ElasticSolid(E=7.8e6, nu=0.47, rho=1100.0, name="rubber")
C0 = 20.0  # m/s, 12 x sqrt(2 g H) = 1.657 m/s
FULL_DX = 1.25e-3  # m: 4 particles across the gate
TEST_DX = 2.5e-3  # m: 2 across (the test tier; its gate is too stiff in bending, see below)
T_END = 0.4  # s
#: SPHinXsys's peak tip displacement with RUBBER [m] (docs/validation.md §8).
SPHINXSYS_PEAK_DX = 0.0458
SPHINXSYS_PEAK_DY = 0.0196
TOLERANCE = 0.15  # the target on the peak horizontal displacement
#: Kelvin–Voigt damping of the gate (SolidOptions.viscosity): without it the gate particles
#: pick up a growing high-frequency jitter about the velocity the water sees (RMS 0.035 m/s at
#: t = 0.06 s, dx = 2.5 mm; |a| up to 4e3 m/s^2); with 0.1 it is 0.005 m/s and the tip moves
#: the same to 0.05 mm there; at dx = 1.25 mm the peak goes from 43.27 to 43.06 mm. The
#: damping ratio of the gate's first bending mode is ~1e-5. It shrinks the solid step by 0.9.
GATE_DAMPING = 0.1
#: The gate's solid: order 2 (a gate 4 particles thick bends within 2 % of Timoshenko's
#: cantilever; order 1 is 18 % too soft there: docs/validation.md §8, §10), with that damping.
GATE_SOLID = SolidOptions(order=2, horizon_dx=2.01, viscosity=GATE_DAMPING)
#: Target on the gate alone against Timoshenko (the cantilever's at 4 particles across).
STATIC_TOLERANCE = 0.03


def gate_fluid_options() -> FluidOptions:
    """The WCSPH options of this case (module docstring): the defaults with the pressure
    clamped at p >= 0 and no-slip walls."""
    return FluidOptions(clamp_pressure=True, wall_viscosity="no_slip")


def _count(name: str, length: float, dx: float) -> int:
    n = length / dx
    if abs(n - round(n)) > 1e-6 * n or round(n) < 1:
        raise InputError("dx", dx, f"a spacing that divides the {name} {length} m evenly")
    return int(round(n))


def gate_rows(dx: float) -> tuple[int, int]:
    """(free rows, all rows) of the gate at spacing ``dx`` [m]: rows with their centre at or
    below CLAMP_Y are free, then CLAMP_ROWS fixed ones."""
    free = int(math.floor(CLAMP_Y / dx + 0.5 - 1e-9))  # centres (k + 1/2) dx <= CLAMP_Y
    return free, free + CLAMP_ROWS


def gate_solid(dx: float = FULL_DX, gravity: bool = True) -> ModelBuilder:
    """The gate's solid builder: a box GATE_THICKNESS x (all rows) dx of RUBBER with its lower
    left corner at (GATE_X, 0), plane strain, the CLAMP_ROWS rows above CLAMP_Y fixed at
    their face (region "clamp", ``at = "face"``: the free part's length is from y = CLAMP_Y
    down), and gravity on it if ``gravity``."""
    n_thick = _count("gate thickness", GATE_THICKNESS, dx)
    if n_thick < 2:
        raise InputError("dx", dx, "a spacing with at least 2 particles across the 5 mm gate")
    _, rows = gate_rows(dx)
    sb = ModelBuilder(2, dx, "strain")
    sb.add_box("gate", (n_thick, rows), RUBBER, origin=(GATE_X, 0.0))
    sb.add(fixed(face_region("clamp", 1, "max", CLAMP_ROWS, dx), 2, at="face"))
    if gravity:
        sb.add(BodyForce((0.0, -G)))
    return sb


def gate_solid_options(dx: float) -> SolidOptions:
    """GATE_SOLID, or order 1 with the same damping where the gate is under 3 particles
    thick (too thin for the quadratic fit: order 2 would fall back to order 1 everywhere)."""
    if round(GATE_THICKNESS / dx) >= 3:
        return GATE_SOLID
    return SolidOptions(viscosity=GATE_DAMPING)


def gate_models(
    dx: float = FULL_DX,
    c0: float = C0,
    gate_gravity: bool = True,
    fluid_options: FluidOptions | None = None,
) -> tuple[Model, FluidModel]:
    """(the gate's solid model, the water's fluid model with its tank and holder) at particle
    spacing ``dx`` [m] (the same for both) and artificial sound speed ``c0`` [m/s]
    (>= 10 sqrt(2 g H), the fastest flow speed)."""
    dx = check_positive("dx", dx)
    u_max = math.sqrt(2 * G * WATER_HEIGHT)
    if not (math.isfinite(c0) and c0 >= 10 * u_max):
        raise InputError("c0", c0, f"a sound speed >= 10 sqrt(2 g H) = {10 * u_max:.4g} m/s")
    _count("water width", WATER_WIDTH, dx)
    _count("water height", WATER_HEIGHT, dx)
    solid = gate_solid(dx, gate_gravity).build(gate_solid_options(dx))
    y_top = gate_rows(dx)[1] * dx
    fb = FluidBuilder(2, dx, WATER.with_sound_speed(c0), gravity=(0.0, -G))
    fb.add_fluid(
        Box((0.0, 0.0), (WATER_WIDTH, WATER_HEIGHT)),
        pressure=lambda x: RHO0 * G * (WATER_HEIGHT - x[:, 1]),
    )
    fb.add_tank((0.0, 0.0), (GATE_X + GATE_THICKNESS + DOWNSTREAM, WALL_TOP))
    fb.add_wall("holder", Box((GATE_X, y_top), (GATE_X + GATE_THICKNESS, WALL_TOP)))
    return solid, fb.build(fluid_options or gate_fluid_options(), coupled=True)


def build_gate(dx: float = FULL_DX, c0: float = C0, log=None, **models) -> CoupledSimulation:
    """The coupled case (module docstring); ``models``: the other :func:`gate_models` options."""
    solid, fluid = gate_models(dx, c0, **models)
    options = CouplingOptions(method="wall", wall_acceleration="none")
    return CoupledSimulation(solid, fluid, options, log=log)


def tip_particles(model: Model) -> tuple[Array, int]:
    """(the bottom row's indices, the downstream bottom corner's index) of the gate."""
    X = model.X
    row = np.flatnonzero(X[:, 1] < X[:, 1].min() + 0.5 * model.dx)
    return row, int(row[np.argmax(X[row, 0])])


def run_gate(
    dx: float = FULL_DX,
    c0: float = C0,
    t_end: float = T_END,
    record_every: float = 1e-3,
    log=None,
    **build,
) -> dict:
    """Run the case to ``t_end`` [s], recording every ~``record_every`` s the tip's displacement:
    ``series`` (k, 5): t [s], bottom-row mean u_x, u_y, corner u_x, u_y [m]. A SimulationError
    (a leak, a blow-up) ends the run early: its message is in ``error``, the series so far kept.
    Also the particle counts, steps, sub-steps, the fluid step [s] and the wall time [s]."""
    sim = build_gate(dx, c0, log=log, **build)
    row, corner = tip_particles(sim.solid.model)
    rows: list[list[float]] = []

    def record(s: CoupledSimulation) -> None:
        u = s.solid.state.u
        rows.append([s.t, *u[row].mean(axis=0), *u[corner]])

    record(sim)
    every = max(1, int(round(record_every / sim.dt)))
    error = None
    t0 = time.perf_counter()
    try:
        sim.run(t_end=t_end, callback=record, every=every)
    except SimulationError as exc:
        error = str(exc)
    wall_s = time.perf_counter() - t0
    if rows[-1][0] < sim.t:
        record(sim)
    fm = sim.fluid
    return {
        "series": np.asarray(rows),
        "error": error,
        "n_fluid": fm.n_fluid,
        "n_wall": fm.n_wall - sim.solid.model.n,
        "n_solid": sim.solid.model.n,
        "steps": sim.fstate.step,
        "substeps": sim.substeps,
        "dt": sim.dt,
        "wall_s": wall_s,
        "dx": dx,
        "c0": c0,
        "free_length": gate_rows(dx)[0] * dx,
    }


def static_bending(dx: float = FULL_DX, q: float = 10.0, tol: float = 1e-6) -> dict:
    """The gate alone, its free part loaded by a uniform pressure ``q`` [Pa] on the wet face
    (q dx per particle of the left column), solved statically; its tip (bottom-row mean) u_x [m]
    against Timoshenko's cantilever (plane strain E' = E/(1 - nu^2), I = t^3/12, shear factor
    5/6): w = q L^4 / (8 E' I) + q L^2 / (2 (5/6) G t), L the free length. Small q: linear."""
    sb = gate_solid(dx, gravity=False)
    wet = Region("wet", lambda X: (X[:, 0] < GATE_X + dx) & (X[:, 1] < CLAMP_Y))
    sb.add(Traction(wet, (q, 0.0)))
    model = sb.build(dataclasses.replace(gate_solid_options(dx), viscosity=0.0))
    sim = Simulation(model, log=None)
    info = sim.solve_static(tol=tol, solver="newton")
    row, _ = tip_particles(model)
    L = gate_rows(dx)[0] * dx
    t, mat = GATE_THICKNESS, RUBBER
    bending = q * L**4 / (8 * mat.E / (1 - mat.nu**2) * t**3 / 12)
    shear = q * L**2 / (2 * (5 / 6) * mat.G * t)
    return {
        "tip": float(sim.state.u[row, 0].mean()),
        "reference": bending + shear,
        "bending_only": bending,
        "converged": info.converged,
        "wall_s": info.wall_time_s,
    }


def peak(series: Array, col: int) -> tuple[float, float]:
    """(largest value of column ``col`` of a run's series, its time [s])."""
    k = int(np.argmax(series[:, col]))
    return float(series[k, col]), float(series[k, 0])


def write_series_csv(run: dict, path: str) -> str:
    """The tip series as CSV: t_s, row_ux_m, row_uy_m, corner_ux_m, corner_uy_m."""
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    header = "t_s,row_ux_m,row_uy_m,corner_ux_m,corner_uy_m"
    np.savetxt(path, run["series"], delimiter=",", header=header, comments="", fmt="%.6e")
    return path


def plot_gate(run: dict, path: str) -> str:
    """Tip u_x and u_y [mm] against t, the published peaks marked (dashed: SPHinXsys's peak
    values; shaded: the time window of Antoci's experimental peak, as quoted)."""
    from .plots import plt, save_figure

    s = run["series"]
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    t = s[:, 0]
    ax.plot(t, s[:, 3] * 1e3, "C0-", label="corner u_x")
    ax.plot(t, s[:, 4] * 1e3, "C1-", label="corner u_y")
    ax.plot(t, s[:, 1] * 1e3, "C0:", lw=1, label="bottom-row mean u_x")
    ax.plot(t, s[:, 2] * 1e3, "C1:", lw=1, label="bottom-row mean u_y")
    ax.axhline(SPHINXSYS_PEAK_DX * 1e3, color="C0", ls="--", lw=1, label="SPHinXsys peak u_x")
    ax.axhline(SPHINXSYS_PEAK_DY * 1e3, color="C1", ls="--", lw=1, label="SPHinXsys peak u_y")
    ax.axvspan(0.15, 0.25, color="0.9", zorder=0, label="Antoci exp. peak time (quoted)")
    for col, c in ((3, "C0"), (4, "C1")):
        v, tp = peak(s, col)
        ax.plot([tp], [v * 1e3], "o", color=c, mfc="none")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("tip displacement [mm]")
    title = f"elastic gate, dx = {run['dx'] * 1e3:g} mm, c0 = {run['c0']:g} m/s"
    ax.set_title(title + (" (run stopped early)" if run["error"] else ""), fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="lower right")
    return save_figure(fig, path, dpi=120)


def gate(
    out_dir: str | None = None,
    dx: float = FULL_DX,
    c0: float = C0,
    t_end: float = T_END,
    static_check: bool = True,
) -> CaseResult:
    """The case (module docstring). With ``out_dir``: gate_tip.png and gate_tip.csv there."""
    start = time.perf_counter()
    res = CaseResult("gate")
    run = run_gate(dx, c0, t_end)
    s = run["series"]
    particle_steps = (run["n_fluid"] + run["n_wall"] + run["n_solid"]) * run["steps"]
    res.parameters = {
        "dx_m": dx, "c0_m_per_s": c0, "t_end_s": t_end, "gravity": -G,
        "gravity_on": "water and gate", "gate": vars(RUBBER) | {"plane": "strain"},
        "gate_free_length_m": run["free_length"], "fluid_options": vars(gate_fluid_options()),
        "coupling": "wall (Adami), gate rows at zero wall acceleration (wall_acceleration none)",
        "n_fluid": run["n_fluid"], "n_fixed_wall": run["n_wall"], "n_gate": run["n_solid"],
        "steps": run["steps"], "substeps": run["substeps"], "fluid_dt_s": run["dt"],
        "run_s": run["wall_s"], "particle_steps_per_s": particle_steps / run["wall_s"],
        "error": run["error"],
        "tip_series": {"t_s": s[::2, 0].tolist(), "corner_ux_m": s[::2, 3].tolist(),
                       "corner_uy_m": s[::2, 4].tolist()},
    }  # fmt: skip
    done = run["error"] is None
    why = "" if done else f"; the run stopped at t = {s[-1, 0]:.4g} s: {run['error']}"
    dx_peak, t_peak = peak(s, 3)
    res.add("peak_tip_dx", dx_peak if done else math.nan, SPHINXSYS_PEAK_DX, TOLERANCE,
            "largest horizontal displacement of the gate's downstream bottom corner particle vs "
            f"SPHinXsys (E = 7.8 MPa, nu = 0.47; docs/validation.md §8), at t = {t_peak:.3f} s "
            f"(Antoci's experiment peaks at about 0.15-0.25 s: quoted, no data stored){why}")  # fmt: skip
    res.parameters["peak_tip_dx_time_s"] = t_peak
    dy_peak, t_dy = peak(s, 4)
    res.add("peak_tip_dy", dy_peak, SPHINXSYS_PEAK_DY, None,
            f"largest vertical displacement of the corner particle (at t = {t_dy:.3f} s) vs "
            "SPHinXsys")  # fmt: skip
    res.add("peak_row_dx", peak(s, 1)[0], SPHINXSYS_PEAK_DX, None,
            "the bottom row's mean (the beam's axis) vs SPHinXsys's corner")  # fmt: skip
    res.add("peak_row_dy", peak(s, 2)[0], SPHINXSYS_PEAK_DY, None,
            "the bottom row's mean vertical peak vs SPHinXsys's corner")  # fmt: skip
    if static_check:
        b = static_bending(dx)
        res.add("static_bending_tip", b["tip"], b["reference"], STATIC_TOLERANCE,
                "the gate alone under 10 Pa on its wet face vs Timoshenko's cantilever (plane "
                f"strain): the solid's bending stiffness at {round(GATE_THICKNESS / dx)} "
                f"particles across (Newton: {'converged' if b['converged'] else 'NOT converged'}"
                f", {b['wall_s']:.1f} s)")  # fmt: skip
    if out_dir is not None:
        res.figures.append(plot_gate(run, os.path.join(out_dir, "gate_tip.png")))
        write_series_csv(run, os.path.join(out_dir, "gate_tip.csv"))
    res.wall_time_s = time.perf_counter() - start
    return res
